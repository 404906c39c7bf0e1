// Flight statistics of a path (plan.json "stats"): photos, lengths, climbs, turns, flight time and
// an energy estimate, per sortie and in total.
//
// Time: every waypoint is a stop (waypoint missions with straight legs brake at each point), so a
// leg of length L at cruise speed v with acceleration a takes L/v + v/a when L >= v^2/a, else
// 2 sqrt(L/a) (triangular profile); legs inside a strip fly at flight.speed_mps, others at
// flight.transition_speed_mps; each photo adds flight.photo_stop_s.
// Energy (EnergyModel): E = P_hover * t + m g h_climb / eta_climb. Hovering power is charged for the
// whole flight time (multirotors at 3-5 m/s draw about hover power), climbing adds the potential
// energy m g h through the propulsion efficiency eta; descent recovers nothing.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/mission.h"
#include "core/plan.h"

namespace nook::planner {

struct EnergyModel {
  double mass_kg = 1.39;          // take-off mass (DJI Phantom 4 RTK: 1.391 kg)
  double hover_power_w = 180.0;   // average electrical power in hover / slow flight
  double climb_efficiency = 0.5;  // electrical -> potential energy when climbing
  double gravity_mps2 = 9.81;
  nlohmann::json ToJson() const;
};

struct PathStats {
  int waypoints = 0;
  int photos = 0;
  double horizontal_m = 0.0;
  double climb_m = 0.0;
  double descent_m = 0.0;
  double length_m = 0.0;      // 3D
  int altitude_changes = 0;   // legs that change height by more than 0.5 m
  double turn_sum_deg = 0.0;  // sum of the 3D turn angles at the waypoints
  double time_s = 0.0;
  double energy_wh = 0.0;
  nlohmann::json ToJson() const;
};

// Statistics of waypoints [first, last] of a path.
PathStats ComputePathStats(const std::vector<Waypoint>& path, size_t first, size_t last,
                           const FlightSpec& flight, const EnergyModel& energy);

// Time of one leg with a stop at both ends (see above).
double LegTimeS(double length_m, double speed_mps, double acceleration_mps2);

}  // namespace nook::planner
