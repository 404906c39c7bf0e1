// Hard limits of the aircraft and of the flight-controller formats, and the preflight's own
// flight-time model. Tables with their sources; the preflight (preflight.h) applies them.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/mission.h"
#include "core/plan.h"

namespace nook::preflight {

// Flight-controller files nook writes (planner/exports.cc) and a few it does not.
enum class ExportFormat {
  kDjiWpml,     // mission.kmz (DJI Pilot 2 / FlightHub 2 / DJI MSDK v5)
  kLitchi,      // litchi.csv (Litchi Mission Hub)
  kQgcPlan,     // mission.plan (QGroundControl)
  kMavlinkWpl,  // mission.waypoints (QGC WPL 110)
  kDjiFly,      // DJI Fly / DJI Pilot simple waypoint missions (nook writes none)
};

struct ExportLimit {
  ExportFormat format;
  const char* name;    // "dji_wpml"
  const char* file;    // "mission.kmz"
  int max_waypoints;   // airborne waypoints per mission file (per sortie); 0: no fixed limit
  bool enforced;       // applied by the preflight when the format is selected
  const char* source;  // where the number comes from
};

// The table, one row per ExportFormat.
const std::vector<ExportLimit>& ExportLimits();
const ExportLimit& ExportLimitOf(ExportFormat format);
// The formats nook writes: kDjiWpml, kLitchi, kQgcPlan, kMavlinkWpl.
std::vector<ExportFormat> DefaultExportFormats();

// Physical gimbal pitch range of the aircraft that carries a camera preset.
struct GimbalRange {
  double min_deg = -90.0;
  double max_deg = 30.0;
  const char* aircraft = "";  // "DJI Phantom 4 RTK"
  const char* source = "";    // the specification it comes from
};
// By Camera::name (the preset name); nullopt for an explicit ("custom") or unknown camera, whose
// range is the mission's alone.
std::optional<GimbalRange> AircraftGimbalRange(const std::string& camera_name);

// The preflight's flight-time model, independent of planner/flight_stats.*: every waypoint is a
// stop; each leg moves horizontally at the cruise speed and vertically at the cruise speed capped
// by the climb / descent limit, both at once, each with a trapezoidal (or, when too short,
// triangular) speed profile at flight.acceleration_mps2; the leg takes the longer of the two.
// Cruise: flight.speed_mps between two photos of one strip, flight.transition_speed_mps otherwise.
// Plus flight.photo_stop_s per photo waypoint and a fixed take-off + landing allowance per sortie.
struct FlightTimeModel {
  // Motors start, automatic take-off to ~1.2 m, landing and touch-down: not in plan.path.
  double takeoff_landing_allowance_s = 20.0;
  // Vertical speed limits of the usual survey aircraft (DJI Phantom 4 RTK specification: ascent
  // 6 m/s, descent 3 m/s; Mavic 3 Enterprise: 6 / 6 m/s; Matrice 300 RTK: 6 / 5 m/s): 5 m/s up and
  // 3 m/s down keep to all of them.
  double max_climb_mps = 5.0;
  double max_descent_mps = 3.0;
};

// Time to move `distance_m` from standstill to standstill at cruise `speed_mps` with `accel_mps2`:
// d / v + v / a when d >= v^2 / a (trapezoid), else 2 sqrt(d / a) (triangle).
double StopToStopTimeS(double distance_m, double speed_mps, double accel_mps2);

// Estimated flight time of waypoints [first, last] of `path` (one sortie), seconds.
double SortieFlightTimeS(const std::vector<Waypoint>& path, size_t first, size_t last, const FlightSpec& flight,
                         const FlightTimeModel& model);

}  // namespace nook::preflight
