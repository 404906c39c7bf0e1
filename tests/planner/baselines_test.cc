// Baselines on a box building: each keeps the stand-off, aims at the proxy, passes the same safety
// checks and gets a path.
#include <gtest/gtest.h>

#include <iostream>

#include "planner/baselines.h"
#include "planner/flight_path.h"
#include "tests/planner/path_test_util.h"
#include "tests/planner/planner_test_util.h"

namespace nook {
namespace {

using nlohmann::json;

TEST(Baselines, EveryKindPlansAndFliesSafely) {
  Mesh mesh = testing::EmptyMesh();
  testing::AddPrism(&mesh, {{-10, -6}, {10, -6}, {10, 6}, {-10, 6}}, 0, 12, true);
  const RayCaster caster(mesh);
  const Mission mission = testing::WriteMission(testing::MakeTempDir("baselines"), mesh, json::array({{{"type", "auto"}}}),
                                                0.004, {{"flight", {{"takeoff_m", {0, -40, 0}}}}});
  const double d = mission.StandOffDistanceM();
  for (const char* name : {"orbit", "structure-scan", "oblique-grid"}) {
    Plan plan = planner::MakeBaselinePlan(planner::ParseBaselineKind(name), mission, mesh, caster);
    EXPECT_EQ(plan.generator, name);
    ASSERT_GT(plan.NumViewpoints(), 0) << name;
    int hits = 0;
    for (const Viewpoint* v : plan.Viewpoints()) hits += std::abs(caster.Nearest(v->target_m).distance_m) < 1e-3;
    const planner::PathSummary summary = planner::BuildFlightPath(mission, caster, &plan);
    std::cout << name << ": " << plan.strips.size() << " strips, " << plan.NumViewpoints() << " viewpoints ("
              << hits << " aimed at the proxy), " << summary.BriefReport() << "\n";
    EXPECT_TRUE(summary.ok) << name;
    // A grid covers the surroundings too (no ground in this proxy): only some shots hit the building.
    EXPECT_GT(hits, std::string(name) == "oblique-grid" ? 0 : plan.NumViewpoints() / 3) << name;
    const double min_clearance = testing::MinPathClearance(caster, plan.path, 0.1, testing::SortiesOf(plan));
    EXPECT_GE(min_clearance, mission.requirements.min_clearance_m - 0.003) << name;
    if (std::string(name) == "structure-scan") {
      for (const Viewpoint* v : plan.Viewpoints()) EXPECT_GE(caster.Nearest(v->position_m).distance_m, d - 0.05);
    }
  }
}

}  // namespace
}  // namespace nook
