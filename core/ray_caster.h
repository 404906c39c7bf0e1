// Ray casting against the proxy, the one interface the planner and the evaluation use.
// Embree 3 builds and traverses the BVH behind a pimpl; no Embree type leaks out of this header.
//
// Frames: all positions and distances are in the proxy frame of the Mesh (double, metres). Rays are
// re-expressed relative to the mesh origin before they reach Embree's float BVH, so results stay
// exact to ~0.1 mm for models at UTM coordinates.
// Facing: Embree here has no back-face culling; hits report both faces, `normal` is the geometric
// normal of the hit triangle by its winding (not flipped toward the ray). Check facing yourself.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>

#include "core/mesh.h"

namespace nook {

struct Ray {
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // need not be unit; t is in units of |direction|
  double t_near = 0.0;
  double t_far = std::numeric_limits<double>::infinity();
};

struct RayHit {
  bool hit = false;
  double t = std::numeric_limits<double>::infinity();  // ray parameter; distance when direction is unit
  int triangle = -1;                                   // index into Mesh::triangles, -1 on miss
  double u = 0.0, v = 0.0;                             // barycentrics of corners 1 and 2
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();   // unit geometric normal of the triangle
};

// Rays already in the BVH's frame, for callers that trace millions: float coordinates relative to
// Mesh::origin_m (form them in double as point_m - mesh().origin_m and round once, so that models at
// UTM coordinates stay exact), structure of arrays, one entry per ray in every span. A ray covers
// t in [0, t_far[i]] in units of |direction|; t_far < 0 makes it inactive (never occluded).
struct LocalRayBatch {
  std::span<const float> origin_x, origin_y, origin_z;
  std::span<const float> direction_x, direction_y, direction_z;
  std::span<const float> t_far;
  size_t size() const { return t_far.size(); }
};

// Whether occlusion packets that suit Embree's coherent traversal take it: kAuto measures both
// modes now and then and takes the faster, the others force one (for tests and benchmarks).
enum class CoherentTraversal { kAuto, kNever, kAlways };

struct NearestSurface {
  bool found = false;  // false when nothing lies within the query radius
  double distance_m = std::numeric_limits<double>::infinity();
  int triangle = -1;
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
};

class RayCaster {
 public:
  // Builds the BVH over the mesh's triangles (the mesh is copied; it may be destroyed afterwards).
  explicit RayCaster(const Mesh& mesh);
  ~RayCaster();
  RayCaster(RayCaster&&) noexcept;
  RayCaster& operator=(RayCaster&&) noexcept;
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  // Closest hit along the ray within [t_near, t_far].
  RayHit Intersect(const Ray& ray) const;
  // True when any triangle lies on the ray within [t_near, t_far].
  bool Occluded(const Ray& ray) const;

  // Batched queries for many rays: packets of 16, multi-threaded (TBB). `hits`/`occluded` must have
  // rays.size() elements. Coherent rays (one camera, one surface region) run fastest.
  void IntersectBatch(std::span<const Ray> rays, std::span<RayHit> hits) const;
  void OccludedBatch(std::span<const Ray> rays, std::span<uint8_t> occluded) const;
  // The same test for rays in the mesh's local float frame, without the per-ray conversion: packets
  // of 16 are loaded straight from the arrays. Up to 4096 rays run on the calling thread (callers
  // that parallelise themselves pass blocks of that size), more are split into TBB tasks.
  // `occluded[i]` is 1 when a triangle lies on ray i. Same packets and results as OccludedBatch on
  // the equivalent double rays.
  void OccludedBatch(const LocalRayBatch& rays, std::span<uint8_t> occluded) const;
  // Occlusion results do not depend on these: only their speed does. Set the policy while no query
  // runs; OcclusionUsesCoherent says what kAuto chose last.
  void SetCoherentOcclusion(CoherentTraversal policy);
  bool OcclusionUsesCoherent() const;

  // Nearest surface point to `point_m` within `max_distance_m` (rtcPointQuery, exact
  // point-triangle distance).
  NearestSurface Nearest(const Eigen::Vector3d& point_m,
                         double max_distance_m = std::numeric_limits<double>::infinity()) const;

  // True when the point lies inside the closed surface: the parity of crossings of a few rays
  // (majority vote over several directions, so that rays grazing an edge do not decide alone).
  bool IsInside(const Eigen::Vector3d& point_m) const;

  const Mesh& mesh() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nook
