// The flight path on synthetic scenes: a tower planned by the strip planner, flown with every
// point of every leg at least the clearance from the proxy (checked independently by dense
// sampling), a no-fly box that forces a detour, and sorties split by battery and waypoint limit.
#include <gtest/gtest.h>

#include <iostream>
#include <set>

#include "core/mesh_io.h"
#include "planner/flight_path.h"
#include "planner/planner.h"
#include "tests/planner/path_test_util.h"
#include "tests/planner/planner_test_util.h"

namespace nook {
namespace {

using nlohmann::json;

Mesh MakeTower() {
  Mesh mesh = testing::EmptyMesh({"walls"});
  testing::AddPrism(&mesh, testing::RegularPolygon(8, 10.0, 22.5), 0.0, 18.0, true);
  return mesh;
}

json TowerBody() {
  return json::array({{{"type", "body"},
                       {"regular", {{"sides", 8}, {"center_m", {0, 0}}, {"radius_m", 10.0}, {"rotation_deg", 22.5}}},
                       {"z_min_m", 0},
                       {"z_max_m", 18}}});
}

TEST(FlightPath, TowerPathKeepsTheClearanceEverywhere) {
  const Mesh mesh = MakeTower();
  const RayCaster caster(mesh);
  const Mission mission = testing::WriteMission(testing::MakeTempDir("path_tower"), mesh, TowerBody(), 0.003,
                                                {{"flight", {{"takeoff_m", {0, -35, 0}}}}});
  Plan plan = planner::PlanMission(mission, mesh, caster);
  const int viewpoints = plan.NumViewpoints();
  const planner::PathSummary summary = planner::BuildFlightPath(mission, caster, &plan);
  std::cout << "tower: " << plan.strips.size() << " strips, " << summary.BriefReport() << "; tour cost "
            << summary.tour.cost << ", bound " << summary.tour.lower_bound << "\n";
  ASSERT_TRUE(summary.ok) << summary.message;
  EXPECT_EQ(summary.strips_rejected, 0);
  // Every viewpoint is flown exactly once as a photo waypoint.
  std::multiset<std::string> photos;
  for (const Waypoint& w : plan.path) {
    if (w.photo) photos.insert(w.viewpoint);
  }
  EXPECT_EQ(static_cast<int>(photos.size()), viewpoints);
  for (const Viewpoint* v : plan.Viewpoints()) EXPECT_EQ(photos.count(v->id), 1u) << v->id;
  // Independent check: 5 cm sampling, 3 mm tolerance (the sphere-tracing minimum step).
  const double clearance = mission.requirements.min_clearance_m;
  const double min_clearance = testing::MinPathClearance(caster, plan.path, 0.05, testing::SortiesOf(plan));
  std::cout << "tower: smallest proxy distance on the path " << min_clearance << " m (clearance " << clearance << ")\n";
  EXPECT_GE(min_clearance, clearance - 0.003);
  for (const Waypoint& w : plan.path) EXPECT_FALSE(caster.IsInside(w.position_m));
  EXPECT_LE(summary.tour.lower_bound, summary.tour.cost + 1e-6);
  EXPECT_GT(plan.stats.at("time_s").get<double>(), 0);
  EXPECT_GT(plan.stats.at("energy_wh").get<double>(), 0);
  EXPECT_EQ(plan.stats.at("photos").get<int>(), viewpoints);
  // The first and last waypoints are the take-off point.
  EXPECT_LT((plan.path.front().position_m - Eigen::Vector3d(0, -35, 0)).norm(), 1e-9);
  EXPECT_LT((plan.path.back().position_m - Eigen::Vector3d(0, -35, 0)).norm(), 1e-9);
}

// Two strips 30 m apart, and a no-fly box between them across the straight transition.
struct NoFlyScene {
  Mesh mesh = testing::EmptyMesh();
  NoFlyScene() {
    // A small shed far away, so the proxy is not empty.
    testing::AddPrism(&mesh, testing::RegularPolygon(4, 2.0, 45, {150, 150}), 0, 3, true);
  }
  Plan MakePlan() const {
    Plan plan;
    plan.camera = CameraPreset("dji_p4rtk");
    plan.strips.push_back(testing::MakeStrip("a", {0, 0, 10}, {10, 0, 10}, 4, {0, -10, 0}));
    plan.strips.push_back(testing::MakeStrip("b", {10, 30, 10}, {0, 30, 10}, 4, {0, 10, 0}));
    return plan;
  }
};

TEST(FlightPath, NoFlyBoxAcrossTheStraightTransitionForcesADetour) {
  const NoFlyScene scene;
  const RayCaster caster(scene.mesh);
  const json box = {{"polygon_m", {{-20, 12}, {30, 12}, {30, 18}, {-20, 18}}}, {"z_min_m", -10}, {"z_max_m", 40}};
  auto run = [&](bool with_box, Plan* plan) {
    json flight = {{"takeoff_m", {5, -15, 0}}};
    if (with_box) flight["no_fly"] = json::array({box});
    const Mission mission = testing::WriteMission(testing::MakeTempDir("path_nofly"), scene.mesh, json::array({{{"type", "auto"}}}), 0.003,
                                                  {{"flight", flight}});
    *plan = scene.MakePlan();
    return planner::BuildFlightPath(mission, caster, plan);
  };
  Plan free_plan, box_plan;
  const planner::PathSummary free_summary = run(false, &free_plan);
  const planner::PathSummary box_summary = run(true, &box_plan);
  std::cout << "no box: " << free_summary.BriefReport() << "\nbox: " << box_summary.BriefReport() << "\n";
  ASSERT_TRUE(box_summary.ok);
  EXPECT_EQ(free_summary.climbs + free_summary.arounds, 0);
  EXPECT_GE(box_summary.climbs + box_summary.arounds, 1);
  EXPECT_GT(box_summary.total.length_m, free_summary.total.length_m);
  // Independent check: no sample of any leg inside the box.
  for (size_t i = 0; i + 1 < box_plan.path.size(); ++i) {
    const Eigen::Vector3d a = box_plan.path[i].position_m, b = box_plan.path[i + 1].position_m;
    for (int k = 0; k <= 200; ++k) {
      const Eigen::Vector3d p = a + (b - a) * (k / 200.0);
      const bool inside = p.x() > -20 && p.x() < 30 && p.y() > 12 && p.y() < 18 && p.z() > -10 && p.z() < 40;
      ASSERT_FALSE(inside) << "leg " << i << " enters the no-fly box at " << p.transpose();
    }
  }
}

TEST(FlightPath, SortiesSplitAtStripBoundariesForBatteryAndWaypointLimit) {
  const NoFlyScene scene;
  const RayCaster caster(scene.mesh);
  Plan plan;
  plan.camera = CameraPreset("dji_p4rtk");
  for (int s = 0; s < 8; ++s) {
    plan.strips.push_back(testing::MakeStrip("s" + std::to_string(s), {0, 10.0 * s, 10}, {40, 10.0 * s, 10}, 9,
                                             {0, 0, -10}));
  }
  const Mission mission = testing::WriteMission(
      testing::MakeTempDir("path_sorties"), scene.mesh, json::array({{{"type", "auto"}}}), 0.003,
      {{"flight", {{"takeoff_m", {-10, 0, 0}}, {"battery_minutes", 3.0}, {"battery_reserve", 0.25}, {"max_waypoints", 30}}}});
  const planner::PathSummary summary = planner::BuildFlightPath(mission, caster, &plan);
  std::cout << "sorties: " << summary.BriefReport() << "\n";
  ASSERT_TRUE(summary.ok);
  EXPECT_GE(summary.sorties.size(), 2u);
  int strips = 0;
  for (const planner::Sortie& sortie : summary.sorties) {
    strips += static_cast<int>(sortie.strips.size());
    EXPECT_LE(sortie.stats.time_s, 3.0 * 60 * 0.75 + 1e-6);
    EXPECT_LE(sortie.stats.waypoints, 30);
    EXPECT_LT((plan.path[sortie.first_waypoint].position_m - Eigen::Vector3d(-10, 0, 0)).norm(), 1e-9);
    EXPECT_LT((plan.path[sortie.last_waypoint].position_m - Eigen::Vector3d(-10, 0, 0)).norm(), 1e-9);
  }
  EXPECT_EQ(strips, 8);
  EXPECT_EQ(plan.stats.at("photos").get<int>(), 72);
}

// Two buildings 2 km apart and no take-off in the mission: each is flown from its own site
// beside it, on the ground, and every sortie fits the battery.
TEST(FlightPath, DistantBuildingsFlyFromTheirOwnTakeoffSites) {
  Mesh mesh = testing::EmptyMesh();
  testing::AddPrism(&mesh, {{0, 0}, {20, 0}, {20, 10}, {0, 10}}, 0, 10, true);
  testing::AddPrism(&mesh, {{2000, 500}, {2020, 500}, {2020, 510}, {2000, 510}}, 30, 40, true);  // 30 m higher
  const RayCaster caster(mesh);
  auto make_plan = [] {
    Plan plan;
    plan.camera = CameraPreset("dji_p4rtk");
    plan.strips.push_back(testing::MakeStrip("west", {0, -8, 5}, {20, -8, 5}, 4, {0, 8, 0}));
    plan.strips.push_back(testing::MakeStrip("east", {2000, 492, 35}, {2020, 492, 35}, 4, {0, 8, 0}));
    return plan;
  };
  const Mission mission = testing::WriteMission(testing::MakeTempDir("two_sites"), mesh, json::array({{{"type", "auto"}}}),
                                                0.003, {{"flight", {{"battery_minutes", 10}}}});
  Plan plan = make_plan();
  const planner::PathSummary summary = planner::BuildFlightPath(mission, caster, &plan);
  std::cout << "two sites: " << summary.BriefReport() << "\n";
  ASSERT_TRUE(summary.ok) << summary.message;
  EXPECT_TRUE(summary.feasible);
  ASSERT_EQ(summary.sites.size(), 2u);
  ASSERT_EQ(summary.sorties.size(), 2u);
  EXPECT_EQ(plan.stats["feasible"], true);
  for (const planner::Sortie& sortie : summary.sorties) {
    const Eigen::Vector3d takeoff = plan.path[sortie.first_waypoint].position_m;
    EXPECT_EQ(takeoff, summary.sites[sortie.site]);
    // Beside its own strip (clearance + 5 m beyond its viewpoints), not 2 km away.
    double nearest = 1e300;
    for (int i = sortie.first_waypoint; i <= sortie.last_waypoint; ++i) {
      if (plan.path[i].photo) nearest = std::min(nearest, (plan.path[i].position_m - takeoff).head<2>().norm());
    }
    EXPECT_LT(nearest, 40.0);
    EXPECT_LT(sortie.stats.time_s, 10 * 60 * 0.75);
  }
  // The eastern site stands on its building's ground, 30 m up.
  EXPECT_NEAR(summary.sites[1].z(), 30.0, 1e-3);
  EXPECT_NEAR(summary.sites[0].z(), 0.0, 1e-3);

  // Named sites: each strip flies from the nearest one.
  const Mission named = testing::WriteMission(
      testing::MakeTempDir("two_named_sites"), mesh, json::array({{{"type", "auto"}}}), 0.003,
      {{"flight", {{"takeoff_m", json::array({{2030, 480, 30}, {-20, -20, 0}})}}}});
  Plan named_plan = make_plan();
  const planner::PathSummary named_summary = planner::BuildFlightPath(named, caster, &named_plan);
  ASSERT_EQ(named_summary.sorties.size(), 2u);
  for (const planner::Sortie& sortie : named_summary.sorties) {
    const Eigen::Vector3d takeoff = named_plan.path[sortie.first_waypoint].position_m;
    EXPECT_EQ(sortie.strips.front() == "east", takeoff.x() > 1000) << sortie.strips.front();
  }
}

// One take-off 2 km from a strip and a 3-minute battery: the sortie cannot be flown, and the plan
// says so with the sortie's figures instead of exporting it.
TEST(FlightPath, SortieLongerThanTheBatteryMakesThePlanInfeasible) {
  Mesh mesh = testing::EmptyMesh();
  testing::AddPrism(&mesh, {{0, 0}, {20, 0}, {20, 10}, {0, 10}}, 0, 10, true);
  const RayCaster caster(mesh);
  Plan plan;
  plan.camera = CameraPreset("dji_p4rtk");
  plan.strips.push_back(testing::MakeStrip("far", {0, -8, 5}, {20, -8, 5}, 4, {0, 8, 0}));
  const Mission mission = testing::WriteMission(
      testing::MakeTempDir("infeasible"), mesh, json::array({{{"type", "auto"}}}), 0.003,
      {{"flight", {{"takeoff_m", {0, -2000, 0}}, {"battery_minutes", 3}, {"transition_speed_mps", 5}}}});
  const planner::PathSummary summary = planner::BuildFlightPath(mission, caster, &plan);
  ASSERT_TRUE(summary.ok);
  EXPECT_FALSE(summary.feasible);
  ASSERT_EQ(summary.infeasible.size(), 1u);
  EXPECT_NE(summary.infeasible[0].find("sortie 1 (take-off site 1, strip far): "), std::string::npos) << summary.infeasible[0];
  EXPECT_NE(summary.infeasible[0].find("the battery gives 2.2 min (3.0 min less the 25.0 % reserve)"),
            std::string::npos) << summary.infeasible[0];
  EXPECT_EQ(plan.stats["feasible"], false);
  EXPECT_EQ(plan.stats["infeasible"].size(), 1u);
}

// The bundled assets (nook asset NAME --out assets/NAME): planned, flown, and checked independently.
TEST(FlightPath, BundledAssetsKeepTheClearance) {
  int checked = 0;
  // The bundled proxies, and a real Ingolstadt house (tests/missions/, data from ../shared/data).
  const auto missions = testing::AssetsDir().parent_path() / "tests" / "missions";
  for (const std::string name : {"tower", "city_wall", "courtyard", "old_town_house_lod3"}) {
    const auto file = std::filesystem::exists(testing::AssetsDir() / name / "mission.json")
                          ? testing::AssetsDir() / name / "mission.json"
                          : missions / (name + ".json");
    if (!std::filesystem::exists(file)) continue;
    if (name == "old_town_house_lod3" && testing::SharedDataDir().empty()) continue;
    const Mission mission = LoadMission(file);
    const Mesh mesh = LoadMesh(mission.proxy.path, {mission.proxy.up, mission.proxy.unit_scale});
    const RayCaster caster(mesh);
    Plan plan = planner::PlanMission(mission, mesh, caster);
    const planner::PathSummary summary = planner::BuildFlightPath(mission, caster, &plan);
    ASSERT_TRUE(summary.ok) << name << ": " << summary.message;
    const double clearance = mission.requirements.min_clearance_m;
    const double min_path = testing::MinPathClearance(caster, plan.path, 0.05, testing::SortiesOf(plan));
    double min_viewpoint = 1e300;
    for (const Waypoint& w : plan.path) {
      if (w.photo) min_viewpoint = std::min(min_viewpoint, caster.Nearest(w.position_m).distance_m);
    }
    std::cout << name << ": " << summary.BriefReport() << "; smallest distance: path " << min_path << " m, viewpoints "
              << min_viewpoint << " m (clearance " << clearance << " m)\n";
    EXPECT_GE(min_path, clearance - 0.003) << name;
    EXPECT_GE(min_viewpoint, clearance - 1e-6) << name;
    ++checked;
  }
  if (checked == 0) GTEST_SKIP() << "no bundled asset under " << testing::AssetsDir() << " (nook asset NAME --out assets/NAME)";
}

}  // namespace
}  // namespace nook
