// Outward orientation of faces. Real proxies are often wound inconsistently: in the Ingolstadt
// LoD3 houses more than half of the WallSurface area has its polygons running the wrong way round,
// so their normals point into the building. Every stage reads the front side from the winding
// (the planner's IN_i, the evaluation's front-facing test, shading), so such a wall would be
// planned from inside and never count as seen.
//
// A face is turned round when no point of its front side is open to the outside while its back
// side is: from a few points on the face, rays over the hemisphere of each side (a Fibonacci
// sphere) either all hit the model or some escape. Faces open on both sides (a free-standing
// wall, the ground) and faces closed on both sides (inside a solid) keep their winding, and so
// does the terrain (core/terrain.h) unless most of its area is open only below: where a slope
// runs through a building, rays from under the ground escape below it while the samples of the
// faces inside are closed above.
#pragma once

#include <vector>

#include "core/mesh.h"
#include "core/ray_caster.h"

namespace nook {

struct OrientationReport {
  int flipped = 0;
  double flipped_area_m2 = 0.0;
};

// `count` unit directions spread evenly over the sphere (a golden-angle spiral), in a fixed order.
std::vector<Eigen::Vector3d> FibonacciSphereDirections(int count);

// Whether a point on a surface sees open space on the side its normal points to: a ray along the
// normal, or along one of `sphere_directions` Fibonacci directions within acos(min_cos_normal) of
// it, leaves the model without hitting anything. Rays start offset_m off the surface (float BVH).
// Shared by the face orientation here and the evaluation's exposure test.
class OpenSpaceProbe {
 public:
  explicit OpenSpaceProbe(const RayCaster& caster, int sphere_directions = 64, double min_cos_normal = 0.1,
                          double offset_m = 0.005);
  bool Open(const Eigen::Vector3d& point_m, const Eigen::Vector3d& normal) const;

 private:
  const RayCaster& caster_;
  std::vector<Eigen::Vector3d> sphere_;
  double min_cos_normal_, offset_m_;
};

// Reverses the winding of the faces described above, in place. `caster` must be built on `mesh`
// (winding does not change the BVH, so it stays valid). Vertex normals are left as they are.
OrientationReport OrientFacesOutward(Mesh* mesh, const RayCaster& caster);

}  // namespace nook
