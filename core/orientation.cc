#include "core/orientation.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>
#include <vector>

namespace nook {
namespace {

constexpr int kSphereDirections = 64;
constexpr double kMinCosNormal = 0.1;  // directions within ~84 degrees of the side's normal
constexpr double kOffsetM = 0.005;     // rays start this far off the face (float BVH)

// Whether some ray from one of `points`, lifted to the side `normal` points to, escapes.
bool SideOpen(const RayCaster& caster, const Eigen::Vector3d* points, int count, const Eigen::Vector3d& normal,
              const std::vector<Eigen::Vector3d>& sphere) {
  for (int p = 0; p < count; ++p) {
    if (!caster.Occluded({points[p] + kOffsetM * normal, normal, 0.0, std::numeric_limits<double>::infinity()})) {
      return true;  // straight out
    }
    for (const Eigen::Vector3d& d : sphere) {
      if (d.dot(normal) < kMinCosNormal) continue;
      const Ray ray{points[p] + kOffsetM * normal, d, 0.0, std::numeric_limits<double>::infinity()};
      if (!caster.Occluded(ray)) return true;
    }
  }
  return false;
}

}  // namespace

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

OrientationReport OrientFacesOutward(Mesh* mesh, const RayCaster& caster) {
  const std::vector<Eigen::Vector3d> sphere = FibonacciSphereDirections(kSphereDirections);
  const int n = mesh->NumTriangles();
  std::vector<uint8_t> flip(n, 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 256), [&](const tbb::blocked_range<int>& range) {
    for (int t = range.begin(); t != range.end(); ++t) {
      const Eigen::Vector3d normal = mesh->FaceNormal(t);
      if (normal.isZero()) continue;
      Eigen::Vector3d a, b, c;
      mesh->TriangleCorners(t, &a, &b, &c);
      // The centroid and a point towards each corner: a face partly inside another still shows.
      const Eigen::Vector3d points[4] = {(a + b + c) / 3, (4 * a + b + c) / 6, (a + 4 * b + c) / 6,
                                         (a + b + 4 * c) / 6};
      if (SideOpen(caster, points, 4, normal, sphere)) continue;
      if (SideOpen(caster, points, 4, -normal, sphere)) flip[t] = 1;
    }
  });
  OrientationReport report;
  for (int t = 0; t < n; ++t) {
    if (!flip[t]) continue;
    std::swap(mesh->triangles[t][1], mesh->triangles[t][2]);
    ++report.flipped;
    report.flipped_area_m2 += mesh->TriangleArea(t);
  }
  return report;
}

}  // namespace nook
