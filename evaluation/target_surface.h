// The target surface: which triangles a mission is meant to photograph, per object and in all
// (docs/evaluation.md "Target surface"). Coverage is measured over these triangles only.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/mission.h"
#include "core/plan.h"
#include "evaluation/surface_samples.h"

namespace nook::evaluation {

// Defaults of the per-object rules.
struct TargetRuleOptions {
  double plane_distance_m = 0.5;      // plane: centroid within this of the polygon
  double plane_max_angle_deg = 60.0;  // plane: normal within this of the polygon's normal
  double region_margin_m = 2.0;       // body: prism grown by this (EvaluationSpec::region_margin_m)
  // Undersides (eave soffits, balconies, arcade ceilings) are target where the camera can look
  // up at them: a surface tilted beta below the horizontal is seen at best beta - pitch_max from
  // head-on, so it is target when that is within max_incidence_deg less the margin (every
  // underside for DJI's +30 deg; only steep ones for a gimbal that cannot look up). Whether a
  // camera fits under it is the exposure's rule (exposure.h).
  double gimbal_pitch_max_deg = 30.0;  // the mission's flight.gimbal_pitch_max_deg
  double max_incidence_deg = 70.0;     // the evaluation's (ResolveOptions sets it)
  double camera_clearance_m = 3.0;     // the plan's requirements.min_clearance_m (ResolveOptions sets it)
  double underside_margin_deg = 5.0;
  // "Faces down" beyond the gimbal's reach: normal z below this.
  double UnreachableUndersideNz() const;
  double up_facing_nz = 0.866;        // body without `top`: normal z above this is the roof, not a target
  double aim_radius_fraction = 0.25;  // line/point: radius = this x the smaller footprint side
};

// A selection replaces the per-object rule for the mission-level target: the mission's
// `evaluation.target` (core/mission.h EvaluationTargetSpec), or `nook evaluate --target-*`. Every
// filter that is set must hold. As coverage.json writes it (`target.selection`):
nlohmann::ordered_json TargetSelectionJson(const EvaluationTargetSpec& selection);

struct ObjectTarget {
  int object = -1;
  std::string name;     // user label or "objects[i]"
  std::string type;     // "plane", "body", ...
  std::string rule;     // the rule in words, for coverage.json
  std::vector<int> triangles;  // ascending
  std::vector<int> face;       // parallel to triangles: body face index, -2 for top, -1 otherwise
};

struct TargetSurface {
  std::vector<ObjectTarget> objects;
  std::vector<uint8_t> mask;  // per mesh triangle: 1 when in the mission-level target
  // Per element (SurfaceModel::element_begin numbering), 1 for the elements of target triangles
  // that are target: a point's or line's footprint takes part of a large triangle. Empty when
  // selected without a surface model (whole triangles).
  std::vector<uint8_t> element_mask;
  std::vector<uint8_t> terrain;  // per mesh triangle: 1 when terrain (terrain.h), context only
  std::string rule;           // "objects", "selection" or "all (no objects)"
  nlohmann::ordered_json rule_json;
};

// Per-object targets from the mission's objects (and the plan's viewpoints for lines and points);
// the mission-level mask is their union, or `selection` when it is not empty. A mission without
// objects (a bare plan) targets every triangle that does not face down and is not terrain; `auto`
// objects leave the terrain out too. With `model`, points and lines select surface elements (the
// footprint around what they aim at), else triangles by centroid.
TargetSurface SelectTargetSurface(const Mesh& mesh, const std::vector<PhotographicObjectSpec>& objects,
                                  const Plan& plan, const EvaluationTargetSpec& selection,
                                  const TargetRuleOptions& options, const SurfaceModel* model = nullptr);

// Point-in-polygon (even-odd) and distance to a polygon's boundary, XY.
bool PointInPolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon);
double DistanceToPolygonBoundary(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon);

}  // namespace nook::evaluation
