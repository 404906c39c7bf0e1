#include "preflight/limits.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace nook::preflight {

const std::vector<ExportLimit>& ExportLimits() {
  // Waypoints counted are a sortie's airborne waypoints: what planner/exports.cc writes into each
  // flight-controller file (the take-off point and the landing are the controller's own).
  static const std::vector<ExportLimit> table = {
      {ExportFormat::kDjiWpml, "dji_wpml", "mission.kmz", 65535, true,
       "DJI WPML waylines.wpml: wpml:index is 0..65535; DJI MSDK WaypointV2 error MISSION_COUNT_OVER_RANGE "
       "(-2001): 'larger than max waypoint count of 65535'"},
      {ExportFormat::kLitchi, "litchi", "litchi.csv", 99, true,
       "DJI MSDK v4 DJIWaypointMission: 'the number of waypoints should be in the range [2, 99]'; Litchi "
       "(forum.flylitchi.com 'DJI SDK limits'): 2-99 per mission, Litchi 4.24+ chains 99-waypoint blocks in "
       "flight, which needs the RC link at each block"},
      {ExportFormat::kQgcPlan, "qgc_plan", "mission.plan", 0, false,
       "no limit in the format; the autopilot's mission storage decides (ArduPilot: EEPROM/SD size, PX4: "
       "dataman); nook adds 2 items per photo"},
      {ExportFormat::kMavlinkWpl, "mavlink_wpl", "mission.waypoints", 0, false,
       "as mission.plan: the autopilot's mission storage decides"},
      {ExportFormat::kDjiFly, "dji_fly", "(not written by nook)", 99, false,
       "DJI MSDK v4 waypoint missions (Phantom 4, Mavic 2): [2, 99]; DJI Fly's own waypoint flight on newer "
       "aircraft differs"},
  };
  return table;
}

const ExportLimit& ExportLimitOf(ExportFormat format) {
  for (const ExportLimit& limit : ExportLimits()) {
    if (limit.format == format) return limit;
  }
  NOOK_CHECK(false) << "export format " << static_cast<int>(format) << " missing from ExportLimits()";
  return ExportLimits().front();
}

std::vector<ExportFormat> DefaultExportFormats() {
  return {ExportFormat::kDjiWpml, ExportFormat::kLitchi, ExportFormat::kQgcPlan, ExportFormat::kMavlinkWpl};
}

std::optional<GimbalRange> AircraftGimbalRange(const std::string& camera_name) {
  // Controllable pitch ranges from the manufacturer's specification pages ("Gimbal: controllable
  // range"), 0 = horizon, -90 = nadir. The P1's mechanical tilt range is -125..+40; its
  // controllable range in DJI Pilot 2 is taken as -120..+30, inside it.
  struct Entry {
    const char* preset;
    GimbalRange range;
  };
  static const Entry kTable[] = {
      {"dji_p4rtk", {-90, 30, "DJI Phantom 4 RTK", "Phantom 4 RTK specs: gimbal pitch -90 to +30 deg"}},
      {"dji_p4p", {-90, 30, "DJI Phantom 4 Pro", "Phantom 4 Pro V2.0 specs: gimbal pitch -90 to +30 deg"}},
      {"dji_m3e", {-90, 35, "DJI Mavic 3 Enterprise", "Mavic 3 Enterprise specs: controllable tilt -90 to +35 deg"}},
      {"dji_mavic3_wide", {-90, 35, "DJI Mavic 3", "Mavic 3 specs: controllable tilt -90 to +35 deg"}},
      {"dji_p1_35mm",
       {-120, 30, "DJI Zenmuse P1 on M300/M350 RTK", "Zenmuse P1 specs: tilt -125 to +40 deg mechanical"}},
      {"dji_p1_24mm",
       {-120, 30, "DJI Zenmuse P1 on M300/M350 RTK", "Zenmuse P1 specs: tilt -125 to +40 deg mechanical"}},
  };
  for (const Entry& entry : kTable) {
    if (camera_name == entry.preset) return entry.range;
  }
  return std::nullopt;
}

double StopToStopTimeS(double distance_m, double speed_mps, double accel_mps2) {
  if (!(distance_m > 0)) return 0.0;
  if (!(speed_mps > 0)) return std::numeric_limits<double>::infinity();
  if (!(accel_mps2 > 0)) return distance_m / speed_mps;
  // Accelerating to v and braking back both take v / a and cover v^2 / (2a) each.
  if (distance_m >= speed_mps * speed_mps / accel_mps2) return distance_m / speed_mps + speed_mps / accel_mps2;
  return 2.0 * std::sqrt(distance_m / accel_mps2);
}

double SortieFlightTimeS(const std::vector<Waypoint>& path, size_t first, size_t last, const FlightSpec& flight,
                         const FlightTimeModel& model) {
  double time_s = model.takeoff_landing_allowance_s;
  if (path.empty() || first > last || last >= path.size()) return time_s;
  for (size_t i = first; i <= last; ++i) {
    if (path[i].photo) time_s += flight.photo_stop_s;
  }
  for (size_t i = first; i < last; ++i) {
    const Waypoint& a = path[i];
    const Waypoint& b = path[i + 1];
    const bool in_strip = a.photo && b.photo && !a.strip.empty() && a.strip == b.strip;
    const double cruise = in_strip ? flight.speed_mps : flight.transition_speed_mps;
    const Eigen::Vector3d d = b.position_m - a.position_m;
    const double horizontal = d.head<2>().norm();
    const double vertical = std::abs(d.z());
    const double vertical_speed = std::min(cruise, d.z() > 0 ? model.max_climb_mps : model.max_descent_mps);
    time_s += std::max(StopToStopTimeS(horizontal, cruise, flight.acceleration_mps2),
                       StopToStopTimeS(vertical, vertical_speed, flight.acceleration_mps2));
  }
  return time_s;
}

}  // namespace nook::preflight
