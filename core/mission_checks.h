// Checks of a mission that need the proxy model but no planning, and the typed `run` section.
//
// ParseMission (core/mission.h) checks everything the file alone can say. What it cannot say is
// whether the coordinates fit the model: an object at [5000, 0, 3] beside a 48 m tower is valid
// JSON but a frame mistake (CRS coordinates in a proxy-frame field, a wrong proxy.offset_m), and
// the planner would only find it after minutes of work, or never. CheckMissionAgainstModel runs
// those checks on the loaded mesh in milliseconds; `nook validate` and `nook plan` call it before
// any work.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/mission.h"

namespace nook {

// The mission's `run` section: options of `nook run` (README "Mission file"). ParseMission reads
// it with this function so every command that reads a mission refuses a bad one; `nook run` reads
// it again from Mission::run with the same function.
struct RunSpec {
  int preview_width_px = 1368;                               // [64, 16384]
  std::string backend = "auto";                              // auto | egl | osmesa
  std::string outputs = "color";                             // comma list of color, depth, normal, id
  std::vector<std::string> ortho_views = {"dom", "facades"};  // dom | facade:AZ | facades (syntax: nook::ortho)
};

// Reads `run` (null: the defaults). `file` names the mission in messages. Throws
// nook::InputError "<file>: run.<key> = <value>: <rule>"; unknown keys suggest the nearest one.
RunSpec ReadRunSpec(const nlohmann::json& run, const std::string& file);

// How far outside the model's bounding box a coordinate of the mission may lie. Objects and
// regions (they lie on the model): kOutsideStandOffs x the stand-off distance d plus
// kOutsideSlackM. Take-off sites and no-fly volumes (the pilot stands where the ground allows, a
// no-fly zone covers the neighbourhood): that or kFlightOutsideM, whichever is larger, about the
// range a pilot keeps a small drone in sight. Farther is a frame mistake: CRS coordinates in a
// proxy-frame field, a wrong proxy.offset_m or unit_scale.
constexpr double kOutsideStandOffs = 2.0;
constexpr double kOutsideSlackM = 50.0;
constexpr double kFlightOutsideM = 500.0;
double OutsideMarginM(const Mission& mission);
double FlightOutsideMarginM(const Mission& mission);

// Model size warnings: a largest extent outside [kMinModelExtentM, kMaxModelExtentM] suggests a
// wrong proxy.unit_scale.
constexpr double kMinModelExtentM = 1.0;
constexpr double kMaxModelExtentM = 10000.0;

// The lying-model test (a statue or building read with the wrong up axis), for compact models
// only (largest extent under kCompactExtentM: larger scenes are districts and terrain, which lie
// flat by nature). A model that stands the right way up rests on its base: the surface in its
// lowest kBaseSliceFraction of height spans most of its footprint (a building's walls reach the
// ground all round, a bust has its cut base, a statue its plinth). Read with the wrong up axis the
// lowest slice is the back of a head or the end of a body. The test fires when the footprint of
// the lowest slice covers under kMaxBaseSupport of the footprint's bounding box, and the model read
// with the other proxy.up has a base at least kBaseSupportGain times as wide (and at least
// kMinOtherBaseSupport). Terrain is exempt: an open surface whose area projects mostly onto the
// horizontal (|sum of area x n_z| over the area above kMaxFacingUp; ~0 for a closed statue or a
// building) lies flat by nature, its lowest slice being a valley.
constexpr double kCompactExtentM = 50.0;
constexpr double kMaxFacingUp = 0.5;
constexpr double kBaseSliceFraction = 0.05;
constexpr double kMaxBaseSupport = 0.3;
constexpr double kBaseSupportGain = 2.5;
constexpr double kMinOtherBaseSupport = 0.15;

// The numbers behind the lying-model warning (printed in it, and logged at debug level).
struct UprightReport {
  bool compact = false;            // largest extent < kCompactExtentM
  double facing_up = 0.0;          // |sum of triangle area x n_z| / area: 1 for a flat sheet, ~0 closed
  double base_support = 1.0;       // as loaded: bbox area of the lowest slice / bbox area of the footprint
  double other_base_support = 0.0;  // the same with the other proxy.up
  bool lying = false;              // the warning fires
};
// `up` is the axis the mesh was loaded with ('z' or 'y'); the other reading is computed from it.
UprightReport CheckUpright(const Mesh& mesh, char up);

// Errors and warnings, each a one-line message naming the mission file and the JSON path
// ("mission.json: objects[2].at_m = [5000, 0, 3]: 4950 m outside the model (bounds x 0..48, ...)").
struct MissionChecks {
  std::vector<std::string> errors;    // the mission cannot be planned as written
  std::vector<std::string> warnings;  // plannable, but probably not what was meant
  bool ok() const { return errors.empty(); }
  // Throws nook::InputError with the first error (and how many more there are); nothing when ok().
  void ThrowIfErrors() const;
};

// Every check of `mission` against `mesh` (its proxy, loaded with proxy.up and proxy.unit_scale)
// that needs no planning: every coordinate (objects' points, lines, polygons, footprints, centres,
// z ranges and regions; evaluation.target.region_m) within OutsideMarginM of the model's bounds,
// flight.takeoff_m and flight.no_fly within FlightOutsideMarginM; the model's size; a lying model.
MissionChecks CheckMissionAgainstModel(const Mission& mission, const Mesh& mesh);

// "x 0..48, y -3..40, z 0..22" with as many decimals as the model's size needs.
std::string FormatBounds(const Eigen::Vector3d& min_m, const Eigen::Vector3d& max_m);

}  // namespace nook
