// The preflight's own geometric tests (no planner code): inside a closed solid by ray parity,
// points and segments against no-fly prisms. Proxy frame, metres.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/mission.h"
#include "core/ray_caster.h"

namespace nook::preflight {

// Inside test by ray parity over kInsideRays fixed directions (spread over the sphere, none
// along an axis, so rays rarely run along the edges of axis-aligned models). Along each ray every
// crossing is counted by repeated RayCaster::Intersect calls, each starting just past the last
// hit (kCrossingStepM, or 1e-6 of the distance when that is more; a hit on the same triangle
// within 1 mm is not counted again). Plain parity breaks on the open sheets of real proxies (terrain, a ground
// plane: every ray that goes down from a point above it crosses it once), so facing is used too
// (LoadMesh orients every part so that fronts face the open side):
//  - a ray to infinity leaves the last closed solid through the back of a face, so a last crossing
//    through a front face entered an open sheet and is not counted;
//  - a direction votes "inside" when its first hit is the back of a face (the ray leaves a solid
//    there) and the remaining count is odd.
// Inside when a strict majority of the directions vote so.
inline constexpr int kInsideRays = 7;
inline constexpr double kCrossingStepM = 1e-4;
inline constexpr int kMaxCrossingsPerRay = 4096;

struct InsideResult {
  bool inside = false;
  int votes = 0;      // directions voting inside
  int64_t casts = 0;  // Intersect calls made
};
InsideResult InsideByRayParity(const RayCaster& caster, const Eigen::Vector3d& point_m);

// Point in an XY polygon (either winding), the boundary included.
bool PointInPolygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& point);
// Inside the closed prism polygon x [z_min_m, z_max_m].
bool PointInPrism(const NoFlyVolume& volume, const Eigen::Vector3d& point_m);
// The smallest t in [0, 1] with a + t (b - a) in the closed prism, or nullopt when the segment
// misses it. Exact: the segment is clipped to the prism's height range, then its XY part is tested
// against the polygon (start inside, or the first crossing of an edge).
std::optional<double> SegmentPrismEntry(const NoFlyVolume& volume, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace nook::preflight
