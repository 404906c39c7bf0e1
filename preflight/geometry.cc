#include "preflight/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace nook::preflight {
namespace {

// Unit directions: z = 0.83, 0.55, 0.27, -0.05, -0.31, -0.58, -0.86 (three up, four down), azimuths
// 0.37 rad + k x the golden angle. Fixed, so the test is deterministic.
constexpr double kDirections[kInsideRays][3] = {
    {0.520018, 0.201696, 0.830000},   {-0.778154, 0.303277, 0.550000},   {0.425334, -0.863823, 0.270000},
    {0.279935, 0.958716, -0.050000},  {-0.812964, -0.492940, -0.310000}, {0.798931, -0.159088, -0.580000},
    {-0.301713, 0.411545, -0.860000},
};

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Distance from p to the segment [a, b] in the plane.
double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Smallest s in [s0, s1] where p + s d meets the closed segment [e0, e1]; nullopt when never.
std::optional<double> SegmentHitsEdge(const Eigen::Vector2d& p, const Eigen::Vector2d& d, double s0, double s1,
                                      const Eigen::Vector2d& e0, const Eigen::Vector2d& e1) {
  const Eigen::Vector2d e = e1 - e0;
  const double denom = Cross(d, e);
  const double scale = std::max(d.norm() * e.norm(), 1e-300);
  if (std::abs(denom) > 1e-12 * scale) {
    const Eigen::Vector2d w = e0 - p;
    const double s = Cross(w, e) / denom;  // along d
    const double u = Cross(w, d) / denom;  // along e
    constexpr double kSlack = 1e-12;
    if (s >= s0 - kSlack && s <= s1 + kSlack && u >= -kSlack && u <= 1 + kSlack) return std::clamp(s, s0, s1);
    return std::nullopt;
  }
  // Parallel: only a collinear overlap counts.
  if (std::abs(Cross(e0 - p, d)) > 1e-9 * std::max(d.norm(), 1.0)) return std::nullopt;
  const double d2 = d.squaredNorm();
  if (d2 == 0) return std::nullopt;
  double a = (e0 - p).dot(d) / d2, b = (e1 - p).dot(d) / d2;
  if (a > b) std::swap(a, b);
  const double lo = std::max(a, s0), hi = std::min(b, s1);
  if (lo > hi) return std::nullopt;
  return lo;
}

}  // namespace

InsideResult InsideByRayParity(const RayCaster& caster, const Eigen::Vector3d& point_m) {
  InsideResult result;
  for (const auto& direction : kDirections) {
    Ray ray;
    ray.origin_m = point_m;
    ray.direction = Eigen::Vector3d(direction[0], direction[1], direction[2]).normalized();
    int crossings = 0;
    bool first_is_back = false, last_is_back = false;
    int last_triangle = -1;
    double last_t = -1.0;
    for (int k = 0; k < kMaxCrossingsPerRay; ++k) {
      const RayHit hit = caster.Intersect(ray);
      ++result.casts;
      if (!hit.hit) break;
      // The BVH is float: far from the mesh origin the step may land on the same triangle again.
      const bool repeat = hit.triangle == last_triangle && hit.t - last_t < 1e-3;
      last_triangle = hit.triangle;
      last_t = hit.t;
      ray.t_near = hit.t + std::max(kCrossingStepM, 1e-6 * hit.t);
      if (repeat) continue;
      last_is_back = hit.normal.dot(ray.direction) > 0;
      if (crossings == 0) first_is_back = last_is_back;
      ++crossings;
    }
    // A ray to infinity leaves the last closed solid through a back face; a last hit on a front
    // face entered an open sheet (terrain) and is not counted.
    const int closed_crossings = crossings - (crossings > 0 && !last_is_back ? 1 : 0);
    if (first_is_back && closed_crossings % 2 == 1) ++result.votes;
  }
  result.inside = 2 * result.votes > kInsideRays;
  return result;
}

bool PointInPolygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& point) {
  const size_t n = polygon.size();
  if (n < 3) return false;
  bool inside = false;
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if (DistanceToSegment(point, a, b) <= 1e-9) return true;  // on the boundary
    if ((a.y() > point.y()) != (b.y() > point.y())) {
      const double x = a.x() + (point.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (point.x() < x) inside = !inside;
    }
  }
  return inside;
}

bool PointInPrism(const NoFlyVolume& volume, const Eigen::Vector3d& point_m) {
  return point_m.z() >= volume.z_min_m && point_m.z() <= volume.z_max_m &&
         PointInPolygon(volume.polygon_m, point_m.head<2>());
}

std::optional<double> SegmentPrismEntry(const NoFlyVolume& volume, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  if (volume.polygon_m.size() < 3) return std::nullopt;
  const Eigen::Vector3d d = b - a;
  // The part of [0, 1] within the prism's heights.
  double t0 = 0.0, t1 = 1.0;
  if (std::abs(d.z()) < 1e-12) {
    if (a.z() < volume.z_min_m || a.z() > volume.z_max_m) return std::nullopt;
  } else {
    double lo = (volume.z_min_m - a.z()) / d.z(), hi = (volume.z_max_m - a.z()) / d.z();
    if (lo > hi) std::swap(lo, hi);
    t0 = std::max(t0, lo);
    t1 = std::min(t1, hi);
    if (t0 > t1) return std::nullopt;
  }
  const Eigen::Vector2d p = a.head<2>();
  const Eigen::Vector2d dxy = d.head<2>();
  if (PointInPolygon(volume.polygon_m, p + t0 * dxy)) return t0;
  if (dxy.squaredNorm() == 0) return std::nullopt;
  std::optional<double> best;
  const size_t n = volume.polygon_m.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const std::optional<double> s = SegmentHitsEdge(p, dxy, t0, t1, volume.polygon_m[j], volume.polygon_m[i]);
    if (s && (!best || *s < *best)) best = s;
  }
  return best;
}

}  // namespace nook::preflight
