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
