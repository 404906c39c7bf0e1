// Baseline plans to compare nook against (same camera, GSD target and safety checks), written as
// plans of the same schema (core/plan.h) with generator = the baseline's name:
//  - orbit: circular orbits as Pix4D's circular mission: centre and radius from the proxy's
//    footprint (radius = circumscribed radius + stand-off d), one ring per layer of height
//    (1 - side_overlap) H, images every angle that gives the forward overlap on the facade (at most
//    10 degrees), camera aimed horizontally at the axis, plus a top ring at -45 degrees.
//  - structure-scan: as QGroundControl's Structure Scan: the footprint (convex hull of the proxy)
//    offset outward by d, layers from the side overlap, images every (1 - forward_overlap) W along
//    the offset path, one gimbal pitch (0), camera facing the structure.
//  - oblique-grid: a double grid (lines along x and along y, alternate lines facing opposite ways)
//    at the height where the slant distance to the roof is d, one fixed gimbal pitch (-60 default),
//    covering the footprint widened by the oblique look-back.
// Viewpoint targets are where the optical axis meets the proxy (distance_m the range), or the
// point at distance d when it misses.
#pragma once

#include <string>

#include "core/mesh.h"
#include "core/mission.h"
#include "core/plan.h"
#include "core/ray_caster.h"

namespace nook::planner {

enum class BaselineKind { kOrbit, kStructureScan, kObliqueGrid };

// "orbit", "structure-scan", "oblique-grid"; throws nook::InputError for other names.
BaselineKind ParseBaselineKind(const std::string& name);
const char* BaselineName(BaselineKind kind);

struct BaselineOptions {
  double orbit_max_step_deg = 10.0;  // Pix4D's default angle between images
  double grid_pitch_deg = -60.0;     // oblique grid camera pitch
  bool top_ring = true;              // orbit: an extra ring looking down at the roof
  void Check() const;
};

// The baseline's strips for the whole proxy; the path is not built (call BuildFlightPath).
Plan MakeBaselinePlan(BaselineKind kind, const Mission& mission, const Mesh& mesh, const RayCaster& caster,
                      const BaselineOptions& options = {});

}  // namespace nook::planner
