// Exposure: the part of a triangle that is open to the outside at all. Proxies carry surface that
// no camera anywhere can see: a column standing half inside a wall, the foot of a storey inside
// the eave below, faces inside a closed solid, the hidden halves of intersecting parts of a BIM or
// CityGML model. Counting it in the target would make full coverage impossible for any plan.
//
// A sample is exposed when its normal, or one of a fixed set of directions over its normal's
// hemisphere (a Fibonacci sphere, directions within ~84 degrees of the normal), leaves the model
// without hitting anything, and the first surface straight above it is not terrain (terrain.h:
// a terrain mesh is open at its edges, so a wall's foot buried in a slope would otherwise find a
// way out under it). An element facing down (an underside: a soffit, a balcony, an arcade's
// ceiling) is exposed where a camera fits under it instead, as the drone must fly there: along
// some upward view within the gimbal's limit and the incidence limit, the way it faces, the line
// of sight is free for the mission's clearance, and the camera standing that far off still keeps
// the clearance from the surface below it (a soffit 4 m above the ground is not reachable with a
// 3 m clearance: the camera would be 2.5 m up). The surface straight below must face up at it
// (seen from behind, it is the inside of a solid the element is buried in; with nothing below at
// all it is the base of the model, which no flight sees either), and the air under it must reach
// the outside upwards (past an eave's edge, out of an arcade's openings; not an attic floor's in a
// closed house). The evaluation counts only exposed elements in the target area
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
  double camera_clearance_m = 3.0;  // the mission's requirements.min_clearance_m
  double underside_normal_z = -0.5;  // "faces down": normal z below this
  double gimbal_pitch_max_deg = 30.0;  // how far up the camera looks (the mission's flight)
  double max_incidence_deg = 70.0;     // the evaluation's
};

// Per element (SurfaceModel::element_begin numbering): 1 when it is exposed; degenerate triangles'
// elements count as exposed (they carry no area). `caster` must be built on the model's mesh.
std::vector<uint8_t> ExposedElements(const SurfaceModel& model, const RayCaster& caster,
                                     const ExposureOptions& options = {});

// The exposed fraction of each mesh triangle's elements (1 where model.exposed is empty).
std::vector<float> ExposedFractions(const SurfaceModel& model);

// Removes the triangles with no exposed element from the target (its mask and every object's
// list; the rest count only their exposed elements' area, see mission_metrics.h) and records the
// rule and the unexposed target area in target->rule_json.
void ExcludeUnexposed(const SurfaceModel& model, const std::vector<double>& areas_m2, TargetSurface* target);

}  // namespace nook::evaluation
