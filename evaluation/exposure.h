// Exposure: the part of a triangle that is open to the outside at all. Proxies carry surface that
// no camera anywhere can see: a column standing half inside a wall, the foot of a storey inside
// the eave below, faces inside a closed solid, the hidden halves of intersecting parts of a BIM or
// CityGML model. Counting it in the target would make full coverage impossible for any plan.
//
// A sample is exposed when its normal, or one of a fixed set of directions over its normal's
// hemisphere (a Fibonacci sphere, directions within ~84 degrees of the normal), leaves the model
// without hitting anything. The evaluation keeps a triangle in the target only when its exposed fraction
// reaches min_visible_fraction: a view must see that fraction of its samples to count
// (docs/evaluation.md "Target surface").
#pragma once

#include <vector>

#include "core/ray_caster.h"
#include "evaluation/surface_samples.h"
#include "evaluation/target_surface.h"

namespace nook::evaluation {

struct ExposureOptions {
  int sphere_directions = 64;  // of which about half lie over each sample's hemisphere, plus the normal
  double min_cos_normal = 0.1;
  double offset_m = 0.005;     // rays start this far off the surface (float BVH)
};

// Per mesh triangle (Mesh::triangles order): the fraction of its samples that are exposed; 1 for
// degenerate triangles (they carry no area). `caster` must be built on the model's mesh.
std::vector<float> ExposedFractions(const SurfaceModel& model, const RayCaster& caster,
                                    const ExposureOptions& options = {});

// Removes the triangles whose exposed fraction is below `min_fraction` from the target (its mask
// and every object's list) and records the rule and what it removed in target->rule_json.
void ExcludeUnexposed(const std::vector<float>& exposed, double min_fraction, const std::vector<double>& areas_m2,
                      TargetSurface* target);

}  // namespace nook::evaluation
