#include "planner/flight_stats.h"

#include <algorithm>
#include <cmath>

namespace nook::planner {

nlohmann::json EnergyModel::ToJson() const {
  return {{"model", "E = P_hover * t + m g h_climb / eta_climb"},
          {"mass_kg", mass_kg},
          {"hover_power_w", hover_power_w},
          {"climb_efficiency", climb_efficiency}};
}

nlohmann::json PathStats::ToJson() const {
  return {{"waypoints", waypoints},       {"photos", photos},
          {"length_m", length_m},         {"horizontal_m", horizontal_m},
          {"climb_m", climb_m},           {"descent_m", descent_m},
          {"altitude_changes", altitude_changes}, {"turn_sum_deg", turn_sum_deg},
          {"time_s", time_s},             {"energy_wh", energy_wh}};
}

double LegTimeS(double length_m, double speed_mps, double acceleration_mps2) {
  if (length_m <= 0) return 0.0;
  const double v = speed_mps, a = acceleration_mps2;
  if (length_m >= v * v / a) return length_m / v + v / a;
  return 2.0 * std::sqrt(length_m / a);
}

PathStats ComputePathStats(const std::vector<Waypoint>& path, size_t first, size_t last,
                           const FlightSpec& flight, const EnergyModel& energy) {
  PathStats stats;
  if (path.empty() || first > last || last >= path.size()) return stats;
  stats.waypoints = static_cast<int>(last - first + 1);
  Eigen::Vector3d previous_dir = Eigen::Vector3d::Zero();
  for (size_t i = first; i <= last; ++i) {
    if (path[i].photo) ++stats.photos;
    if (i == last) break;
    const Eigen::Vector3d d = path[i + 1].position_m - path[i].position_m;
    const double horizontal = d.head<2>().norm(), length = d.norm();
    stats.horizontal_m += horizontal;
    stats.length_m += length;
    if (d.z() > 0) stats.climb_m += d.z();
    else stats.descent_m -= d.z();
    if (std::abs(d.z()) > 0.5) ++stats.altitude_changes;
    if (length > 1e-3) {
      if (previous_dir.norm() > 0) {
        stats.turn_sum_deg += std::acos(std::clamp(previous_dir.dot(d / length), -1.0, 1.0)) * 180.0 / M_PI;
      }
      previous_dir = d / length;
    }
    const bool in_strip = !path[i].strip.empty() && path[i].strip == path[i + 1].strip;
    stats.time_s += LegTimeS(length, in_strip ? flight.speed_mps : flight.transition_speed_mps,
                             flight.acceleration_mps2);
  }
  stats.time_s += stats.photos * flight.photo_stop_s;
  const double joules = energy.hover_power_w * stats.time_s +
                        energy.mass_kg * energy.gravity_mps2 * stats.climb_m / energy.climb_efficiency;
  stats.energy_wh = joules / 3600.0;
  return stats;
}

}  // namespace nook::planner
