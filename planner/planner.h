// The planner (paper 3.2-3.4): photographic objects -> structure lines -> elementary strip units.
//
// PlanMission resolves every entry of Mission::objects against the proxy (points and lines snapped
// to the surface, planes and body faces sampled, `auto` extracted from contour cross-sections),
// turns each into horizontal structure lines spaced by the side overlap (Eq. 1), projects their
// samples onto the real proxy surface, and places the viewpoints of each line at p + IN * d (Eq. 2)
// spaced by the forward overlap. The result is a core Plan (core/plan.h) ready for plan.json.
//
// Safety, in this order: a face whose targets have something closer than d + min_clearance_m in
// front of them along IN (a street canyon) is re-planned at the distance that fits, footprints and
// spacings scaled so the overlaps hold; a viewpoint closer than min_clearance_m to the proxy slides
// along its strip (up to one shot spacing), else comes nearer its target (down to 1.05 x the
// clearance); what is still unsafe, has no line of sight to its target or needs a pitch outside the
// gimbal's range is dropped with a warning per strip.
//
// What the strips leave uncovered is filled above this layer (refinement/refine.h), which
// measures the plan with the evaluation.
#pragma once

#include <string>

#include "core/mesh.h"
#include "core/mission.h"
#include "core/plan.h"
#include "core/progress.h"
#include "core/ray_caster.h"

namespace nook::planner {

struct PlannerOptions {
  // First and last shot of a strip stand far enough beyond the object's ends that its end points
  // are in two photos (stereo) rather than one: shots n = ceil((L - W) / b) + 3 instead of + 1.
  // Lines always use n = ceil((L - H) / a) + 1 (their edges are in 2 photos of the strip).
  bool stereo_ends = true;
  // Nadir tops of bodies and `auto` buildings: every horizontal level gets its own strips
  // (strip_units.h TopLevelRuns). A level holds the surface within this fraction of d below its
  // highest point (its GSD within 1 + this of the target); lower levels count from this height
  // above the body's floor, at most this many.
  double top_level_depth_fraction = 0.15;
  double top_level_min_height_m = 1.0;
  double top_level_margin_m = 1.0;  // on top of the clearance, between a lower level's camera and the storeys above
  int max_top_levels = 6;
  // Sloped roofs (roof_planes.h): planes steeper than this get strips along the slope with the
  // camera on their normal, when at least this fraction of a photo's footprint W x H; their
  // triangles' normals agree within roof_plane_max_angle_deg.
  double min_roof_slope_deg = 15.0;
  double min_roof_plane_fraction = 0.02;
  double roof_plane_max_angle_deg = 8.0;
  // Spacing of the rays that project a structure line onto the proxy, as a fraction of the image
  // footprint width W; at most max_sample_spacing_m.
  double sample_spacing_fraction = 1.0 / 24.0;
  double max_sample_spacing_m = 0.5;
  // Points, line ends: the proxy surface must lie within this distance (else objects[i] is off
  // the surface).
  double snap_tolerance_m = 1.0;
  // How far in front of a plane's sketch (towards the camera) its projection looks for the proxy,
  // as a fraction of d; behind it, planes look as far, bodies across the whole footprint.
  double search_fraction = 0.5;
  // Douglas-Peucker tolerance of extracted cross-sections, as a fraction of W (paper 3.3).
  double simplify_fraction = 0.02;
  // Extracted contour segments shorter than this fraction of W are left to their neighbours.
  double min_segment_fraction = 0.02;
  // Surfaces tilted more than this from the vertical count as roof or ground, not facade: they are
  // neither sliced into contours nor taken by the projection of a vertical face (tops cover them).
  double max_facade_tilt_deg = 30.0;
  // Viewpoints must see their target (an occlusion ray from target to camera), not just keep the
  // clearance: a camera inside a neighbouring building is otherwise undetected.
  bool require_line_of_sight = true;

  // Throws nook::InputError naming the option and the violated constraint.
  void Check() const;
};

// Plans every object of the mission against its proxy. `caster` must be built on `mesh`; mesh and
// caster are those of Mission::proxy. Throws nook::InputError "<mission file>: objects[i]...: why"
// for objects that resolve to nothing (a point whose ray misses, a line off the surface, a body
// around no surface). Outcomes the user should know about (stand-off below the clearance, dropped
// viewpoints) are Plan::warnings, also logged. Deterministic: the same inputs give the same plan.
Plan PlanMission(const Mission& mission, const Mesh& mesh, const RayCaster& caster,
                 const PlannerOptions& options = {}, ProgressReporter* progress = nullptr);

// Sets plan.objects[i]'s "strips" and "viewpoints" from plan.strips (after shots were added).
void CountObjectShots(Plan* plan);

}  // namespace nook::planner
