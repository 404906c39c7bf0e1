// Photographic objects (paper 3.2) resolved against the proxy into structure lines and top lines.
//
// point: `at_m` snapped to the nearest surface point (or `ray` intersected), IN = surface normal;
// line: both ends snapped, IN = normalized mean of the two normals; pitch_deg/heading_deg override
// the camera direction of both. plane: horizontal structure lines over the polygon (or the mesh
// group's hull), IN from the proxy behind it; facing up it becomes nadir strips. body: every side
// face of the prism is a plane; `top` adds nadir strips; `footprint_m: "auto"` takes the outline
// of the proxy inside `region_m` seen from above (planner/extraction.h, like `auto`).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/mission.h"
#include "core/ray_caster.h"
#include "planner/planner.h"
#include "planner/strip_units.h"

namespace nook::planner {

struct ResolvedObject {
  std::vector<StructureLine> lines;
  std::vector<TopLine> tops;
  nlohmann::json resolved = nlohmann::json::object();  // what it resolved to, for plan.json objects[]
  std::vector<std::string> warnings;
  // Planes and bodies: an InputError with this message when no line or top meets the proxy.
  std::string no_surface_message;
};

// Throws nook::InputError "<mission file>: objects[i].<key>: <why>".
[[noreturn]] void FailObject(const Mission& mission, const PhotographicObjectSpec& object, const std::string& key,
                             const std::string& message);

ResolvedObject ResolveObject(const Mission& mission, const PhotographicObjectSpec& object, const Mesh& mesh,
                             const RayCaster& caster, const StripGeometry& geometry, const PlannerOptions& options);

// Horizontal structure lines over a planar polygon with outward normal `normal` (not vertical):
// lines spaced by Eq. 1 across, each spanning the polygon's extent within its footprint band.
std::vector<StructureLine> MakeFaceLines(int object, int face, const std::vector<Eigen::Vector3d>& polygon,
                                         const Eigen::Vector3d& normal, double search_in_m, double search_out_m,
                                         const StripGeometry& geometry);

}  // namespace nook::planner
