#include "planner/roof_planes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>

#include "core/union_find.h"
#include "planner/photographic_objects.h"

namespace nook::planner {
namespace {

constexpr double kPi = 3.14159265358979323846;
double Cos(double deg) { return std::cos(deg * kPi / 180.0); }

}  // namespace

std::vector<RoofPlane> FindRoofPlanes(const Mesh& mesh, const Polygon2& footprint, double z_min_m, double z_max_m,
                                      double margin_m, const StripGeometry& geometry, const PlannerOptions& options) {
  const double min_area_m2 = options.min_roof_plane_fraction * geometry.footprint_width_m * geometry.footprint_height_m;
  const int n = mesh.NumTriangles();
  const double max_nz = Cos(options.min_roof_slope_deg);
  const double min_nz = Cos(90.0 - options.max_facade_tilt_deg);
  const double min_cos = Cos(options.roof_plane_max_angle_deg);
  std::vector<uint8_t> candidate(n, 0);
  for (int t = 0; t < n; ++t) {
    const Eigen::Vector3d normal = mesh.FaceNormal(t);
    if (normal.isZero() || normal.z() <= min_nz || normal.z() >= max_nz) continue;
    const Eigen::Vector3d c = mesh.TriangleCentroid(t);
    if (c.z() <= z_min_m || c.z() > z_max_m + margin_m) continue;
    if (!PointInPolygon(c.head<2>(), footprint) && DistanceToBoundary(c.head<2>(), footprint) > margin_m) continue;
    candidate[t] = 1;
  }
  // Edges by their welded corners (1 mm), so unwelded exports join too.
  auto key = [&](int vertex) {
    const Eigen::Vector3d p = mesh.Vertex(vertex);
    return std::array<int64_t, 3>{std::llround(p.x() * 1000), std::llround(p.y() * 1000), std::llround(p.z() * 1000)};
  };
  std::map<std::pair<std::array<int64_t, 3>, std::array<int64_t, 3>>, int> first_of_edge;
  UnionFind pieces(n);
  for (int t = 0; t < n; ++t) {
    if (!candidate[t]) continue;
    for (int k = 0; k < 3; ++k) {
      auto a = key(mesh.triangles[t][k]), b = key(mesh.triangles[t][(k + 1) % 3]);
      if (b < a) std::swap(a, b);
      const auto [it, inserted] = first_of_edge.try_emplace({a, b}, t);
      if (!inserted && mesh.FaceNormal(it->second).dot(mesh.FaceNormal(t)) >= min_cos) pieces.Unite(it->second, t);
    }
  }
  std::map<int, RoofPlane> by_root;
  for (int t = 0; t < n; ++t) {
    if (!candidate[t]) continue;
    RoofPlane& plane = by_root[pieces.Find(t)];
    plane.triangles.push_back(t);
    plane.area_m2 += mesh.TriangleArea(t);
  }
  std::vector<RoofPlane> planes;
  for (auto& [root, plane] : by_root) {
    if (plane.area_m2 < min_area_m2) continue;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero(), centroid = Eigen::Vector3d::Zero();
    for (int t : plane.triangles) {
      normal += mesh.FaceNormal(t) * mesh.TriangleArea(t);
      centroid += mesh.TriangleCentroid(t) * mesh.TriangleArea(t);
    }
    normal.normalize();
    centroid /= plane.area_m2;
    const bool planar = std::all_of(plane.triangles.begin(), plane.triangles.end(),
                                    [&](int t) { return mesh.FaceNormal(t).dot(normal) >= min_cos; });
    if (!planar) continue;
    // The outline: the convex hull of the piece's corners in the plane (u along the slope's
    // horizontal, v up the slope).
    const Eigen::Vector3d u = Eigen::Vector3d::UnitZ().cross(normal).normalized();
    const Eigen::Vector3d v = normal.cross(u);
    std::vector<Eigen::Vector2d> points;
    for (int t : plane.triangles) {
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d p = mesh.Vertex(mesh.triangles[t][k]) - centroid;
        points.emplace_back(p.dot(u), p.dot(v));
      }
    }
    for (const Eigen::Vector2d& p : ConvexHull(points)) plane.polygon.push_back(centroid + u * p.x() + v * p.y());
    if (plane.polygon.size() < 3) continue;
    plane.normal = normal;
    plane.slope_deg = std::acos(std::clamp(normal.z(), -1.0, 1.0)) * 180.0 / kPi;
    planes.push_back(std::move(plane));
  }
  std::stable_sort(planes.begin(), planes.end(),
                   [](const RoofPlane& a, const RoofPlane& b) { return a.area_m2 > b.area_m2; });
  return planes;
}

RoofStrips MakeRoofStrips(int object, const Mesh& mesh, const Polygon2& footprint, double z_min_m, double z_max_m,
                          const StripGeometry& geometry, const PlannerOptions& options) {
  RoofStrips result;
  // Eaves overhang the walls' footprint.
  constexpr double kEaveMarginM = 2.0;
  const std::vector<RoofPlane> planes = FindRoofPlanes(mesh, footprint, z_min_m, z_max_m, kEaveMarginM, geometry, options);
  if (planes.empty()) return result;
  auto mask = std::make_shared<std::vector<uint8_t>>(mesh.NumTriangles(), 0);
  const double search = options.search_fraction * geometry.stand_off_m;
  for (const RoofPlane& plane : planes) {
    for (StructureLine& line : MakeFaceLines(object, -1, plane.polygon, plane.normal, search, search, geometry)) {
      line.kind = "roof";
      // IN_i is the plane's own normal: the mean of the hit normals would lean towards the
      // neighbouring planes of a hip or valley wherever a strip's samples spill over onto them.
      line.direction = plane.normal;
      result.lines.push_back(std::move(line));
    }
    for (int t : plane.triangles) (*mask)[t] = 1;
    result.area_m2 += plane.area_m2;
    ++result.planes;
  }
  result.triangles = std::move(mask);
  return result;
}

}  // namespace nook::planner
