// Gap filling: the strips of paper 3.4 photograph each face head-on, which leaves what no face
// strip sees well: the sides of corner columns (too oblique from both walls), the undersides of
// eaves, roof hips seen once, recesses and setbacks of real buildings. The paper adds convergent
// shots at corners and under eaves; nook finds such places from the plan itself.
//
// FillCoverageGaps measures the plan with the evaluation's own surface elements, visibility and
// coverage rule (the numbers `nook evaluate` reports: an element of the target surface is covered
// when >= min_views views see it at <= (1 + gsd_tolerance) x the target GSD with enough
// parallax), groups the uncovered target elements into patches (nearby, similar normals), and
// proposes candidate viewpoints for each patch: on cones about the patch normal (tilts 0, 30, 55
// degrees), at the distance that keeps the GSD at the target for that tilt (d cos tilt), nearer
// when the first spot is unsafe. An underside's directions come down to the gimbal's upward
// limit (a soffit seen from below and outside at +28 degrees on DJI), incidence permitting.
// A candidate must keep min_clearance_m and every no-fly and altitude limit (SafetyChecker), see its aim point, and need a gimbal pitch in range. A greedy
// set cover then picks the candidates that add the most covered area, each scored by the same
// per-view visibility; rounds repeat on what is still uncovered. Each pick becomes a one-shot
// strip of kind "fill" of the object whose target it serves. Deterministic.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/mesh.h"
#include "core/mission.h"
#include "core/plan.h"
#include "core/ray_caster.h"

namespace nook::refinement {

struct GapFillingOptions {
  bool enabled = true;
  int max_rounds = 8;  // rounds stop earlier when no candidate gains min_gain
  int max_patches_per_round = 400;  // largest uncovered patches get candidates first
  double patch_radius_fraction = 0.25;   // of the footprint height H
  double patch_max_angle_deg = 30.0;     // normals within this of the patch seed's
  std::vector<double> tilts_deg = {0.0, 30.0, 55.0};  // candidate cones about the patch normal
  int directions_per_tilt = 6;
  // At most this many fill viewpoints, as a fraction of the strips' viewpoints (and at least
  // 24): gap filling must not turn a structured flight into a cloud of single shots. Upward shots
  // (pitch > 0, for undersides no strip looks at) have a budget of their own of the same size.
  double max_added_fraction = 1.0;
  // A candidate is taken only when it adds at least this much covered area: min_gain_m2, or
  // min_gain_fraction of the target area when larger, capped at min_gain_footprint_fraction of a
  // photo's footprint at the GSD (so that a district's size does not price single walls out).
  double min_gain_m2 = 0.05;
  double min_gain_fraction = 2e-4;
  double min_gain_footprint_fraction = 0.002;
  double safety_margin_m = 0.2;  // on top of min_clearance_m
  void Check() const;  // throws nook::InputError naming the option
};

// Why no candidate viewpoint could photograph a patch (the reason most of its candidate spots
// failed for, in this order when tied).
enum class UnreachableReason : uint8_t {
  kInsideClearance,  // every spot nearer than the clearance to the proxy, a no-fly volume or an altitude limit
  kOccluded,         // no line of sight from the spot to the patch
  kGimbalRange,      // the pitch needed is outside the gimbal's range
  kNoRoom,           // the free space in front of the patch is shorter than the clearance (not open to the sky)
};
const char* UnreachableReasonName(UnreachableReason reason);

struct UnreachablePatch {
  Eigen::Vector3d aim_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double area_m2 = 0.0;
  int object = -1;
  UnreachableReason reason = UnreachableReason::kInsideClearance;
};

struct GapFillingReport {
  double coverage_before = 0.0;  // area fraction of the target, as nook evaluate measures it
  double coverage_after = 0.0;
  double target_area_m2 = 0.0;
  int viewpoints_added = 0;
  int rounds = 0;
  int candidates_tried = 0;
  // Patches of the last round for which no spot passed, largest first: what gap filling shows it
  // cannot reach, and why. What stays uncovered elsewhere was reachable but not worth a shot
  // (min_gain) or past the budget.
  std::vector<UnreachablePatch> unreachable;
  bool budget_exhausted = false;
};

// Appends fill strips to `plan` (whose strips must be final: ids, safety done). `caster` must be
// built on `mesh`, the mission's proxy. A plan without target surface or views is left alone.
GapFillingReport FillCoverageGaps(const Mission& mission, const Mesh& mesh, const RayCaster& caster,
                                  const GapFillingOptions& options, Plan* plan);

}  // namespace nook::refinement
