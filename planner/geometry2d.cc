#include "planner/geometry2d.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace nook::planner {

double SignedArea(const Polygon2& polygon) {
  double area = 0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
    area += a.x() * b.y() - b.x() * a.y();
  }
  return area / 2;
}

bool PointInPolygon(const Eigen::Vector2d& point, const Polygon2& polygon) {
  bool inside = false;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > point.y()) != (b.y() > point.y())) {
      const double x = a.x() + (point.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (point.x() < x) inside = !inside;
    }
  }
  return inside;
}

namespace {
double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}
}  // namespace

double DistanceToBoundary(const Eigen::Vector2d& point, const Polygon2& polygon) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d ab = polygon[i] - polygon[j];
    const double t = std::clamp((point - polygon[j]).dot(ab) / std::max(1e-18, ab.squaredNorm()), 0.0, 1.0);
    best = std::min(best, (polygon[j] + t * ab - point).norm());
  }
  return best;
}

Polygon2 ConvexHull(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  Polygon2 hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, lower = k + 1; i > 0; --i) {
    while (k >= lower && Cross(hull[k - 2], hull[k - 1], points[i - 1]) <= 0) --k;
    hull[k++] = points[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

OrientedRectangle MinimumAreaRectangle(const Polygon2& polygon) {
  OrientedRectangle best;
  if (polygon.empty()) return best;
  double best_area = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < polygon.size(); ++i) {
    Eigen::Vector2d edge = polygon[(i + 1) % polygon.size()] - polygon[i];
    if (edge.norm() < 1e-12) continue;
    edge.normalize();
    const Eigen::Vector2d normal(-edge.y(), edge.x());
    double min_u = std::numeric_limits<double>::infinity(), max_u = -min_u;
    double min_v = min_u, max_v = -min_u;
    for (const Eigen::Vector2d& p : polygon) {
      min_u = std::min(min_u, p.dot(edge));
      max_u = std::max(max_u, p.dot(edge));
      min_v = std::min(min_v, p.dot(normal));
      max_v = std::max(max_v, p.dot(normal));
    }
    const double area = (max_u - min_u) * (max_v - min_v);
    if (area < best_area - 1e-9) {
      best_area = area;
      const double du = max_u - min_u, dv = max_v - min_v;
      best.center = edge * (min_u + max_u) / 2 + normal * (min_v + max_v) / 2;
      if (du >= dv) {
        best.long_axis = edge;
        best.length_m = du;
        best.width_m = dv;
      } else {
        best.long_axis = normal;
        best.length_m = dv;
        best.width_m = du;
      }
    }
  }
  if (polygon.size() == 1) best.center = polygon[0];
  // A canonical sign keeps strip directions stable: long axis pointing into x >= 0.
  if (best.long_axis.x() < -1e-12 || (std::abs(best.long_axis.x()) <= 1e-12 && best.long_axis.y() < 0)) {
    best.long_axis = -best.long_axis;
  }
  return best;
}

namespace {
double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double length2 = ab.squaredNorm();
  if (length2 <= 0) return (p - a).norm();
  const double t = std::clamp((p - a).dot(ab) / length2, 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

void Simplify(const std::vector<Eigen::Vector2d>& points, int first, int last, double tolerance,
              std::vector<int>* kept) {
  // Iterative stack: deep recursion on long contours is avoided.
  std::vector<std::pair<int, int>> stack = {{first, last}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    double worst = -1;
    int worst_index = -1;
    for (int i = a + 1; i < b; ++i) {
      const double distance = SegmentDistance(points[i], points[a], points[b]);
      if (distance > worst) {
        worst = distance;
        worst_index = i;
      }
    }
    if (worst_index >= 0 && worst > tolerance) {
      kept->push_back(worst_index);
      stack.push_back({worst_index, b});
      stack.push_back({a, worst_index});
    }
  }
}
}  // namespace

std::vector<int> DouglasPeucker(const std::vector<Eigen::Vector2d>& polyline, double tolerance_m) {
  const int n = static_cast<int>(polyline.size());
  if (n <= 2) {
    std::vector<int> all(n);
    for (int i = 0; i < n; ++i) all[i] = i;
    return all;
  }
  std::vector<int> kept = {0, n - 1};
  Simplify(polyline, 0, n - 1, tolerance_m, &kept);
  std::sort(kept.begin(), kept.end());
  return kept;
}

std::vector<int> DouglasPeuckerClosed(const std::vector<Eigen::Vector2d>& ring, double tolerance_m) {
  const int n = static_cast<int>(ring.size());
  if (n <= 3) {
    std::vector<int> all(n);
    for (int i = 0; i < n; ++i) all[i] = i;
    return all;
  }
  // Split at point 0 and the point farthest from it; simplify both halves.
  int far = 1;
  for (int i = 1; i < n; ++i) {
    if ((ring[i] - ring[0]).squaredNorm() > (ring[far] - ring[0]).squaredNorm()) far = i;
  }
  std::vector<Eigen::Vector2d> extended(ring);
  extended.push_back(ring[0]);
  std::vector<int> kept = {0, far};
  Simplify(extended, 0, far, tolerance_m, &kept);
  Simplify(extended, far, n, tolerance_m, &kept);
  std::sort(kept.begin(), kept.end());
  kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
  if (!kept.empty() && kept.back() == n) kept.pop_back();
  return kept;
}

bool BandExtent(const Polygon2& polygon, const Eigen::Vector2d& axis, const Eigen::Vector2d& across,
                double lo, double hi, double* min_along, double* max_along) {
  // Every polygon edge clipped to the band contributes its along-range.
  double min_a = std::numeric_limits<double>::infinity(), max_a = -min_a;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& p = polygon[i];
    const Eigen::Vector2d& q = polygon[(i + 1) % polygon.size()];
    const double bp = p.dot(across), bq = q.dot(across);
    double t0 = 0, t1 = 1;
    if (std::abs(bq - bp) < 1e-12) {
      if (bp < lo || bp > hi) continue;
    } else {
      double ta = (lo - bp) / (bq - bp), tb = (hi - bp) / (bq - bp);
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(0.0, ta);
      t1 = std::min(1.0, tb);
      if (t0 > t1) continue;
    }
    for (double t : {t0, t1}) {
      const double a = (p + t * (q - p)).dot(axis);
      min_a = std::min(min_a, a);
      max_a = std::max(max_a, a);
    }
  }
  if (!(min_a <= max_a)) return false;
  *min_along = min_a;
  *max_along = max_a;
  return true;
}

}  // namespace nook::planner
