// Strip safety: a strip inside a wall, a strip crossing it, an unrepairable strip, a path that
// must detour around the proxy; SafetyChecker against closed-form distances.
#include <gtest/gtest.h>

#include <iostream>

#include "planner/flight_path.h"
#include "planner/safety.h"
#include "tests/planner/path_test_util.h"
#include "tests/planner/planner_test_util.h"

namespace nook {
namespace {

using nlohmann::json;

// A closed wall 40 m long (x), 4 m thick (y in [0, 4]), 10 m high.
Mesh MakeWall() {
  Mesh mesh = testing::EmptyMesh();
  testing::AddPrism(&mesh, {{-20, 0}, {20, 0}, {20, 4}, {-20, 4}}, 0, 10, true);
  return mesh;
}

FlightSpec Flight() {
  FlightSpec flight;
  flight.max_altitude_m = 120;
  return flight;
}

TEST(Safety, DistancesAndSegmentsAgainstClosedForm) {
  const Mesh mesh = MakeWall();
  const RayCaster caster(mesh);
  FlightSpec flight = Flight();
  flight.no_fly.push_back({{{30, -5}, {40, -5}, {40, 5}, {30, 5}}, 0, 20});
  const planner::SafetyChecker safety(caster, flight, 3.0, {0, -30, 0});
  EXPECT_NEAR(safety.SurfaceDistance({0, -5, 5}), 5.0, 1e-6);
  EXPECT_TRUE(safety.PointSafe({0, -5, 5}));
  EXPECT_FALSE(safety.PointSafe({0, -2, 5}));   // 2 m from the wall
  EXPECT_FALSE(safety.PointSafe({0, 2, 5}));    // inside the wall
  EXPECT_FALSE(safety.PointSafe({35, 0, 5}));   // in the no-fly box
  EXPECT_FALSE(safety.PointSafe({0, -30, 125})); // above the altitude limit
  EXPECT_TRUE(safety.SegmentSafe({-30, -5, 5}, {25, -5, 5}));
  EXPECT_FALSE(safety.SegmentSafe({0, -5, 5}, {0, 9, 5}));    // through the wall
  EXPECT_FALSE(safety.SegmentSafe({0, -5, 5}, {0, -2.9, 5})); // ends 2.9 m away
  EXPECT_FALSE(safety.SegmentSafe({25, -8, 5}, {45, -8, 5}) && safety.SegmentSafe({25, 0, 5}, {45, 0, 5}));
  EXPECT_TRUE(safety.CrossesProxy({0, -5, 5}, {0, 9, 5}));
}

TEST(Safety, StripInsideTheWallIsDetectedAndRepairedOrRejected) {
  const Mesh mesh = MakeWall();
  const RayCaster caster(mesh);
  const planner::SafetyChecker safety(caster, Flight(), 3.0, {0, -30, 0});
  // Inside the wall 1 m behind its south face, aimed at that face.
  std::vector<Strip> strips = {testing::MakeStrip("inside", {-10, 1, 5}, {10, 1, 5}, 5, {0, -1, 0})};
  for (Viewpoint& v : strips[0].viewpoints) v.target_m = {v.position_m.x(), 0.0, 5.0};
  const auto report = planner::CheckAndRepairStrips(safety, CameraPreset("dji_p4rtk"), &strips);
  ASSERT_EQ(report.size(), 1u);
  std::cout << report[0].status << ": " << report[0].message << "\n";
  EXPECT_NE(report[0].status, "ok");
  EXPECT_NE(report[0].problem.find("inside the proxy"), std::string::npos) << report[0].problem;
  if (report[0].status != "rejected") {
    for (const Viewpoint& v : strips[0].viewpoints) {
      EXPECT_FALSE(caster.IsInside(v.position_m));
      EXPECT_GE(caster.Nearest(v.position_m).distance_m, 3.0 - 1e-6);
      // Re-aimed at its target.
      double heading, pitch;
      HeadingPitchFromDirection(v.target_m - v.position_m, &heading, &pitch);
      EXPECT_NEAR(v.heading_deg, heading, 1e-6);
      EXPECT_NEAR(v.pitch_deg, pitch, 1e-6);
    }
    EXPECT_GT(report[0].max_gsd_m, 0);
  }
}

TEST(Safety, StripCrossingTheWallIsLiftedOverIt) {
  const Mesh mesh = MakeWall();
  const RayCaster caster(mesh);
  const planner::SafetyChecker safety(caster, Flight(), 3.0, {0, -30, 0});
  // Two shots on either side of the wall; the leg between them crosses it.
  std::vector<Strip> strips = {testing::MakeStrip("cross", {0, -8, 5}, {0, 12, 5}, 2, {1, 0, 0})};
  const auto report = planner::CheckAndRepairStrips(safety, CameraPreset("dji_p4rtk"), &strips);
  std::cout << report[0].status << ": " << report[0].message << "\n";
  EXPECT_NE(report[0].problem.find("crosses the proxy"), std::string::npos) << report[0].problem;
  ASSERT_EQ(report[0].status, "lifted");
  EXPECT_GE(strips[0].viewpoints[0].position_m.z(), 13.0 - 1e-6);  // roof 10 m + clearance 3 m
  EXPECT_TRUE(safety.SegmentSafe(strips[0].viewpoints[0].position_m, strips[0].viewpoints[1].position_m));
}

TEST(Safety, UnrepairableStripIsLeftOutOfThePathWithAWarning) {
  Mesh mesh = testing::EmptyMesh();
  testing::AddPrism(&mesh, {{-50, 0}, {50, 0}, {50, 60}, {-50, 60}}, 0, 60, true);  // a 60 m block
  const RayCaster caster(mesh);
  Plan plan;
  plan.camera = CameraPreset("dji_p4rtk");
  plan.strips.push_back(testing::MakeStrip("deep", {-10, 30, 30}, {10, 30, 30}, 3, {0, -30, 0}));
  plan.strips.push_back(testing::MakeStrip("good", {-10, -11, 30}, {10, -11, 30}, 3, {0, 11, 0}));
  const Mission mission = testing::WriteMission(testing::MakeTempDir("safety_deep"), mesh,
                                                json::array({{{"type", "auto"}}}), 0.003,
                                                {{"flight", {{"takeoff_m", {0, -40, 0}}}}});
  const planner::PathSummary summary = planner::BuildFlightPath(mission, caster, &plan);
  EXPECT_EQ(summary.strips_rejected, 1);
  EXPECT_EQ(summary.strips_flown, 1);
  bool warned = false;
  for (const PlanWarning& w : plan.warnings) warned |= w.message.find("deep") != std::string::npos;
  EXPECT_TRUE(warned);
  for (const Waypoint& w : plan.path) EXPECT_NE(w.strip, "deep");
  for (const Waypoint& w : plan.path) EXPECT_FALSE(caster.IsInside(w.position_m));
}

// A 200 x 200 m ground of two triangles at z = 0 and a wall on it: a point 10 m under the ground
// is farther than the clearance from every triangle, and must still be unsafe.
TEST(Safety, PointsUnderTheGroundAreUnsafeWhateverTheirDistanceToTheMesh) {
  Mesh mesh = MakeWall();
  const int base = mesh.NumVertices();
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(-100, -100, 0), Eigen::Vector3d(100, -100, 0),
                                   Eigen::Vector3d(100, 100, 0), Eigen::Vector3d(-100, 100, 0)}) {
    mesh.positions.push_back(p.cast<float>());
  }
  mesh.triangles.emplace_back(base, base + 1, base + 2);
  mesh.triangles.emplace_back(base, base + 2, base + 3);
  mesh.triangle_material.insert(mesh.triangle_material.end(), 2, 0);
  mesh.triangle_group.insert(mesh.triangle_group.end(), 2, 0);
  const RayCaster caster(mesh);
  FlightSpec flight = Flight();
  flight.min_agl_m = 2.0;
  const planner::SafetyChecker safety(caster, flight, 3.0, {0, -30, 0});
  const Eigen::Vector3d under(0, -30, -10);
  EXPECT_GT(safety.SurfaceDistance(under), 3.0);  // distance alone would let it pass
  EXPECT_FALSE(safety.PointSafe(under));
  EXPECT_NE(safety.Violation(under).find("10.00 m under the ground"), std::string::npos) << safety.Violation(under);
  EXPECT_TRUE(safety.PointSafe({0, -30, 5}));
  EXPECT_FALSE(safety.PointSafe({0, -50, 2.5}));  // within the 3 m clearance of the ground triangles
  EXPECT_FALSE(safety.SegmentSafe({0, -30, 5}, {0, -60, -10}));  // dives under the ground
  EXPECT_TRUE(safety.SegmentSafe({0, -30, 5}, {0, -60, 5}));
  // Without terrain in the mesh, the AGL rule alone keeps the drone up: 1.5 m over the wall's base.
  const Mesh wall = MakeWall();
  const RayCaster wall_caster(wall);
  const planner::SafetyChecker wall_safety(wall_caster, flight, 3.0, {0, -30, 0});
  EXPECT_FALSE(wall_safety.PointSafe({0, -5, 1.5}));
  EXPECT_NE(wall_safety.Violation({0, -5, 1.5}).find("above the ground (minimum 2.00 m)"), std::string::npos);
  EXPECT_TRUE(wall_safety.PointSafe({0, -5, 2.5}));
}

TEST(Safety, TransitionThroughTheModelDetoursAndKeepsTheClearance) {
  const Mesh mesh = MakeWall();
  const RayCaster caster(mesh);
  Plan plan;
  plan.camera = CameraPreset("dji_p4rtk");
  // Facade strips on both sides of the wall: straight transitions between them cross it.
  plan.strips.push_back(testing::MakeStrip("south", {-10, -8, 5}, {10, -8, 5}, 4, {0, 8, 0}));
  plan.strips.push_back(testing::MakeStrip("north", {10, 12, 5}, {-10, 12, 5}, 4, {0, -8, 0}));
  const Mission mission = testing::WriteMission(testing::MakeTempDir("safety_detour"), mesh,
                                                json::array({{{"type", "auto"}}}), 0.003,
                                                {{"flight", {{"takeoff_m", {0, -30, 0}}}}});
  const planner::PathSummary summary = planner::BuildFlightPath(mission, caster, &plan);
  std::cout << "wall: " << summary.BriefReport() << "\n";
  ASSERT_TRUE(summary.ok);
  EXPECT_EQ(summary.strips_flown, 2);
  EXPECT_GE(summary.climbs + summary.arounds, 1);
  const double min_clearance = testing::MinPathClearance(caster, plan.path, 0.05, testing::SortiesOf(plan));
  std::cout << "wall: smallest proxy distance on the path " << min_clearance << " m\n";
  EXPECT_GE(min_clearance, 3.0 - 0.003);
}

}  // namespace
}  // namespace nook
