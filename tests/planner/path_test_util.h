// Helpers of the flight-path tests: hand-made strips and an independent clearance check that
// samples every leg densely (it shares no code with planner/safety.cc's sphere tracing).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/plan.h"
#include "core/pose.h"
#include "core/ray_caster.h"

namespace nook::testing {

// A strip of viewpoints from `from` to `to` (count >= 1), all looking at `target_offset` from
// their position.
inline Strip MakeStrip(const std::string& id, const Eigen::Vector3d& from, const Eigen::Vector3d& to, int count,
                       const Eigen::Vector3d& target_offset) {
  Strip strip;
  strip.id = id;
  strip.object = 0;
  strip.kind = "facade";
  for (int i = 0; i < count; ++i) {
    const double t = count == 1 ? 0.0 : static_cast<double>(i) / (count - 1);
    Viewpoint v;
    v.id = id + "_v" + std::to_string(i);
    v.position_m = from + t * (to - from);
    v.target_m = v.position_m + target_offset;
    v.distance_m = target_offset.norm();
    HeadingPitchFromDirection(target_offset, &v.heading_deg, &v.pitch_deg);
    strip.viewpoints.push_back(v);
  }
  return strip;
}

// Smallest proxy distance over all legs of the path, sampled every `step_m`, skipping the
// take-off/landing columns (the first and last leg of every sortie, from/to the ground point).
inline double MinPathClearance(const RayCaster& caster, const std::vector<Waypoint>& path, double step_m,
                               const std::vector<std::pair<int, int>>& sorties) {
  double best = 1e300;
  for (const auto& [first, last] : sorties) {
    for (int i = first + 1; i + 1 < last; ++i) {
      const Eigen::Vector3d a = path[i].position_m, b = path[i + 1].position_m;
      const int samples = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step_m)));
      for (int k = 0; k <= samples; ++k) {
        const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(k) / samples);
        best = std::min(best, caster.Nearest(p).distance_m);
      }
    }
  }
  return best;
}

inline std::vector<std::pair<int, int>> SortiesOf(const Plan& plan) {
  std::vector<std::pair<int, int>> sorties;
  for (const auto& s : plan.stats.at("sorties")) {
    sorties.emplace_back(s.at("first_waypoint").get<int>(), s.at("last_waypoint").get<int>());
  }
  return sorties;
}

}  // namespace nook::testing
