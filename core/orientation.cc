#include "core/orientation.h"

#include "core/terrain.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>
#include <vector>

namespace nook {
std::vector<Eigen::Vector3d> FibonacciSphereDirections(int count) {
  std::vector<Eigen::Vector3d> directions;
  const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / count;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    directions.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return directions;
}

OpenSpaceProbe::OpenSpaceProbe(const RayCaster& caster, int sphere_directions, double min_cos_normal,
                               double offset_m)
    : caster_(caster),
      sphere_(FibonacciSphereDirections(sphere_directions)),
      min_cos_normal_(min_cos_normal),
      offset_m_(offset_m) {}

bool OpenSpaceProbe::Open(const Eigen::Vector3d& point_m, const Eigen::Vector3d& normal) const {
  const Eigen::Vector3d origin = point_m + offset_m_ * normal;
  constexpr double kFar = std::numeric_limits<double>::infinity();
  if (!caster_.Occluded({origin, normal, 0.0, kFar})) return true;  // straight out: most open points
  for (const Eigen::Vector3d& d : sphere_) {
    if (d.dot(normal) >= min_cos_normal_ && !caster_.Occluded({origin, d, 0.0, kFar})) return true;
  }
  return false;
}

OrientationReport OrientFacesOutward(Mesh* mesh, const RayCaster& caster) {
  const OpenSpaceProbe probe(caster);
  auto side_open = [&](const Eigen::Vector3d* points, const Eigen::Vector3d& normal) {
    for (int p = 0; p < 4; ++p) {
      if (probe.Open(points[p], normal)) return true;
    }
    return false;
  };
  const int n = mesh->NumTriangles();
  std::vector<uint8_t> flip(n, 0);
  // The ground is open on both sides at its edges: where a slope runs through a building's
  // footprint (the floor of a sloping courtyard's arcade, under its wings) every sample of a
  // ground face can be closed above while rays escape under the ground. So the terrain is turned
  // round as a whole or not at all: only when more of it is open below than above (a closed
  // building's floor wound inwards is "terrain" too in a scene of one building).
  const Terrain terrain = DetectTerrain(*mesh);
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 256), [&](const tbb::blocked_range<int>& range) {
    for (int t = range.begin(); t != range.end(); ++t) {
      const Eigen::Vector3d normal = mesh->FaceNormal(t);
      if (normal.isZero()) continue;
      Eigen::Vector3d a, b, c;
      mesh->TriangleCorners(t, &a, &b, &c);
      // The centroid and a point towards each corner: a face partly inside another still shows.
      const Eigen::Vector3d points[4] = {(a + b + c) / 3, (4 * a + b + c) / 6, (a + 4 * b + c) / 6,
                                         (a + b + 4 * c) / 6};
      if (side_open(points, normal)) continue;
      if (side_open(points, -normal)) flip[t] = 1;
    }
  });
  double terrain_area = 0.0, terrain_flip_area = 0.0;
  for (int t = 0; t < n; ++t) {
    if (!terrain.mask[t]) continue;
    terrain_area += mesh->TriangleArea(t);
    if (flip[t]) terrain_flip_area += mesh->TriangleArea(t);
  }
  const bool keep_terrain = terrain_flip_area <= 0.5 * terrain_area;
  OrientationReport report;
  for (int t = 0; t < n; ++t) {
    if (!flip[t] || (keep_terrain && terrain.mask[t])) continue;
    std::swap(mesh->triangles[t][1], mesh->triangles[t][2]);
    ++report.flipped;
    report.flipped_area_m2 += mesh->TriangleArea(t);
  }
  return report;
}

}  // namespace nook
