// Point, line, plane and body objects on a box, convergent copies, nadir tops, and the errors that
// name objects[i] for objects that resolve to nothing.
#include <gtest/gtest.h>

#include "core/error.h"
#include "planner/planner.h"
#include "tests/planner/planner_test_util.h"

namespace nook {
namespace {

using nlohmann::json;

constexpr double kGsd = 0.005;  // d = 18.24 m

Mesh Box() {
  Mesh mesh = testing::EmptyMesh();
  testing::AddPrism(&mesh, {{0, 0}, {40, 0}, {40, 10}, {0, 10}}, 0, 20);
  return mesh;
}

class ObjectsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    mesh_ = Box();
    caster_ = std::make_unique<RayCaster>(mesh_);
  }
  Plan PlanObjects(const json& objects, const std::string& name) {
    mission_ = testing::WriteMission(testing::MakeTempDir(name), mesh_, objects, kGsd);
    return planner::PlanMission(mission_, mesh_, *caster_);
  }
  // The message of the InputError planning throws (empty when none).
  std::string PlanError(const json& objects, const std::string& name) {
    try {
      PlanObjects(objects, name);
    } catch (const InputError& error) {
      return error.what();
    }
    return "";
  }
  Mesh mesh_;
  std::unique_ptr<RayCaster> caster_;
  Mission mission_;
};

TEST_F(ObjectsTest, PointSnapsToTheSurfaceAndLooksAlongItsNormal) {
  const Plan plan = PlanObjects(json::array({{{"type", "point"}, {"at_m", {20, -0.4, 5}}}}), "point");
  ASSERT_EQ(plan.strips.size(), 1u);
  EXPECT_EQ(plan.strips[0].kind, "point");
  ASSERT_EQ(plan.strips[0].viewpoints.size(), 1u);
  const Viewpoint& v = plan.strips[0].viewpoints[0];
  EXPECT_TRUE(v.target_m.isApprox(Eigen::Vector3d(20, 0, 5), 1e-9));
  EXPECT_TRUE(v.position_m.isApprox(Eigen::Vector3d(20, -18.24, 5), 1e-9));
  EXPECT_NEAR(v.heading_deg, 0, 1e-9);
  EXPECT_NEAR(v.pitch_deg, 0, 1e-9);
}

TEST_F(ObjectsTest, PointByRayWithOverriddenPitch) {
  const Plan plan = PlanObjects(
      json::array({{{"type", "point"}, {"ray", {{"from_m", {20, -30, 5}}, {"dir", {0, 1, 0}}}}, {"pitch_deg", -30}}}),
      "point_ray");
  ASSERT_EQ(plan.NumViewpoints(), 1);
  const Viewpoint& v = plan.strips[0].viewpoints[0];
  EXPECT_NEAR(v.pitch_deg, -30, 1e-6);
  EXPECT_NEAR((v.position_m - v.target_m).norm(), 18.24, 1e-6);
  EXPECT_GT(v.position_m.z(), v.target_m.z());  // looking down at it
}

TEST_F(ObjectsTest, LineObjectGivesOneStripAlongIt) {
  const Plan plan =
      PlanObjects(json::array({{{"type", "line"}, {"from_m", {2, 0, 10}}, {"to_m", {38, 0, 10}}}}), "line");
  ASSERT_EQ(plan.strips.size(), 1u);
  EXPECT_EQ(plan.strips[0].kind, "line");
  // 36 m: ceil((36 - 27.36) / 8.208) + 3 = 5.
  EXPECT_EQ(plan.strips[0].viewpoints.size(), 5u);
  for (const Viewpoint& v : plan.strips[0].viewpoints) EXPECT_NEAR(v.position_m.y(), -18.24, 1e-6);
}

TEST_F(ObjectsTest, LineEndsBehindTheSurfaceArePlannedFromOutside) {
  // Both ends 3 cm inside the front wall (y = 0, outward -Y): snapped to the wall, photographed
  // along its outward normal, not from behind (where the box blocks every line of sight).
  const Plan plan =
      PlanObjects(json::array({{{"type", "line"}, {"from_m", {2, 0.03, 10}}, {"to_m", {38, 0.03, 10}}}}), "line_behind");
  ASSERT_EQ(plan.strips.size(), 1u);
  EXPECT_EQ(plan.strips[0].kind, "line");
  EXPECT_EQ(plan.strips[0].viewpoints.size(), 5u);  // as for the line on the surface: none dropped
  for (const Viewpoint& v : plan.strips[0].viewpoints) {
    EXPECT_NEAR(v.position_m.y(), -18.24, 1e-6);  // the stand-off in front of the wall
    EXPECT_NEAR(v.target_m.y(), 0, 1e-6);          // on the surface
    EXPECT_NEAR(v.heading_deg, 0, 1e-6);           // looking north, at the wall
    EXPECT_NEAR(v.pitch_deg, 0, 1e-6);
  }
}

TEST_F(ObjectsTest, ConvergentOffsetsRotateAboutTheSurfacePoint) {
  const Plan plan = PlanObjects(
      json::array({{{"type", "plane"},
                    {"polygon_m", {{0, 0, 0}, {40, 0, 0}, {40, 0, 20}, {0, 0, 20}}},
                    {"convergent", {{"heading_offsets_deg", {-20, 20}}, {"pitch_offsets_deg", {-15}}}}}}),
      "convergent");
  int base = 0, convergent = 0;
  for (const Strip& strip : plan.strips) (strip.kind == "convergent" ? convergent : base) += 1;
  EXPECT_EQ(base, 2);
  EXPECT_EQ(convergent, 6);
  for (const Viewpoint* v : plan.Viewpoints()) EXPECT_NEAR(v->distance_m, 18.24, 1e-6);
  // The first convergent copy turns the first strip by -20 degrees of heading.
  const Strip& turned = plan.strips[1];
  ASSERT_EQ(turned.kind, "convergent");
  EXPECT_NEAR(turned.viewpoints[0].heading_deg, 340.0, 1e-6);
  EXPECT_TRUE(turned.viewpoints[0].target_m.isApprox(plan.strips[0].viewpoints[0].target_m, 1e-9));
}

TEST_F(ObjectsTest, BodyTopIsFlownAtTheStandOffAboveTheRoof) {
  const Plan plan = PlanObjects(json::array({{{"type", "body"},
                                              {"footprint_m", {{0, 0}, {40, 0}, {40, 10}, {0, 10}}},
                                              {"z_min_m", 0},
                                              {"z_max_m", 20},
                                              {"top", true}}}),
                                "top");
  int tops = 0;
  for (const Strip& strip : plan.strips) {
    if (strip.kind != "top") continue;
    ++tops;
    for (const Viewpoint& v : strip.viewpoints) {
      EXPECT_NEAR(v.pitch_deg, -90, 1e-9);
      EXPECT_NEAR(v.position_m.z(), 20 + 18.24, 1e-6);
      // Landscape along the long side (x): the image x axis is east or west.
      EXPECT_NEAR(std::abs(std::cos(DegToRad(v.heading_deg))), 1.0, 1e-9);
    }
  }
  EXPECT_EQ(tops, 1);  // the 10 m short side fits in one footprint height
  std::vector<int> roof;
  for (int t = 0; t < mesh_.NumTriangles(); ++t) {
    if (mesh_.FaceNormal(t).z() > 0.99) roof.push_back(t);
  }
  const testing::CoverageResult coverage =
      testing::SeenCoverage(mesh_, *caster_, roof, mission_.camera, testing::PosesOf(plan), kGsd);
  EXPECT_GE(coverage.Fraction(), 0.99);
}

TEST_F(ObjectsTest, StandOffBelowTheClearanceIsWarned) {
  mission_ = testing::WriteMission(testing::MakeTempDir("clearance"), mesh_,
                                   json::array({{{"type", "plane"}, {"polygon_m", {{0, 0, 0}, {40, 0, 0}, {40, 0, 20}}}}}),
                                   0.0005, {{"requirements", {{"min_clearance_m", 3.0}}}});
  const Plan plan = planner::PlanMission(mission_, mesh_, *caster_);
  ASSERT_FALSE(plan.warnings.empty());
  EXPECT_NE(plan.warnings[0].message.find("not reachable safely"), std::string::npos) << plan.warnings[0].message;
  EXPECT_GE(plan.stand_off_m, 3.0);
  EXPECT_GE(testing::MinClearance(plan, *caster_), 3.0);
}

TEST_F(ObjectsTest, PointWhoseRayMissesNamesTheObject) {
  const std::string error = PlanError(
      json::array({{{"type", "plane"}, {"polygon_m", {{0, 0, 0}, {40, 0, 0}, {40, 0, 20}}}},
                   {{"type", "point"}, {"ray", {{"from_m", {20, -30, 5}}, {"dir", {0, -1, 0}}}}}}),
      "ray_misses");
  EXPECT_NE(error.find("mission.json: objects[1].ray"), std::string::npos) << error;
  EXPECT_NE(error.find("misses the proxy"), std::string::npos) << error;
}

TEST_F(ObjectsTest, PointOffTheSurfaceNamesTheObject) {
  const std::string error = PlanError(json::array({{{"type", "point"}, {"at_m", {20, -5, 5}}}}), "point_off");
  EXPECT_NE(error.find("objects[0].at_m"), std::string::npos) << error;
}

TEST_F(ObjectsTest, LineOffTheSurfaceNamesTheObject) {
  std::string error =
      PlanError(json::array({{{"type", "line"}, {"from_m", {2, 0, 10}}, {"to_m", {38, -6, 10}}}}), "line_off");
  EXPECT_NE(error.find("objects[0].to_m"), std::string::npos) << error;
  // Both ends on surfaces, the middle in the air.
  error = PlanError(json::array({{{"type", "line"}, {"from_m", {0, 0, 2}}, {"to_m", {40, 0, 20}}},
                                 {{"type", "line"}, {"from_m", {0, 0, 0}}, {"to_m", {40, 10, 20}}}}),
                    "line_air");
  EXPECT_NE(error.find("objects[1]: the middle of the line"), std::string::npos) << error;
}

TEST_F(ObjectsTest, BodyAroundNothingNamesTheObject) {
  const std::string error = PlanError(json::array({{{"type", "body"},
                                                    {"footprint_m", {{100, 100}, {120, 100}, {120, 120}, {100, 120}}},
                                                    {"z_min_m", 0},
                                                    {"z_max_m", 10}}}),
                                      "body_nothing");
  EXPECT_NE(error.find("objects[0]: the body encloses no proxy surface"), std::string::npos) << error;
}

TEST_F(ObjectsTest, AutoRegionWithoutSurfaceNamesTheObject) {
  const std::string error = PlanError(
      json::array({{{"type", "auto"}, {"region_m", {{100, 100}, {120, 100}, {120, 120}}}}}), "auto_nothing");
  EXPECT_NE(error.find("objects[0]: region_m encloses no proxy surface"), std::string::npos) << error;
}

TEST_F(ObjectsTest, FootprintAutoInEmptyRegionNamesTheObject) {
  const std::string error = PlanError(
      json::array({{{"type", "body"}, {"footprint_m", "auto"}, {"region_m", {{100, 100}, {120, 100}, {120, 120}}}}}),
      "footprint_nothing");
  EXPECT_NE(error.find("objects[0].region_m: encloses no proxy surface"), std::string::npos) << error;
}

TEST_F(ObjectsTest, UnknownGroupNamesTheObject) {
  const std::string error = PlanError(json::array({{{"type", "plane"}, {"group", "nope"}}}), "group");
  EXPECT_NE(error.find("objects[0].group"), std::string::npos) << error;
}

TEST_F(ObjectsTest, MissionChecksNameTheObjectBeforeAnyPlanning) {
  // Degenerate polygons and inverted heights are caught when the mission is read (core).
  auto parse_error = [&](const json& objects) {
    try {
      testing::WriteMission(testing::MakeTempDir("parse"), mesh_, objects, kGsd);
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  EXPECT_NE(parse_error(json::array({{{"type", "plane"}, {"polygon_m", {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}}}}))
                .find("objects[0].polygon_m"),
            std::string::npos);
  EXPECT_NE(parse_error(json::array({{{"type", "body"},
                                      {"footprint_m", {{0, 0}, {1, 0}, {1, 1}}},
                                      {"z_min_m", 5},
                                      {"z_max_m", 5}}}))
                .find("objects[0].z_max_m"),
            std::string::npos);
}

TEST_F(ObjectsTest, PlaneFromAMeshGroup) {
  Mesh mesh = testing::EmptyMesh({"walls", "front"});
  testing::AddQuad(&mesh, {0, 0, 0}, {40, 0, 0}, {40, 0, 20}, {0, 0, 20}, 1);
  testing::AddQuad(&mesh, {40, 0, 0}, {40, 10, 0}, {40, 10, 20}, {40, 0, 20}, 0);
  const RayCaster caster(mesh);
  const Mission mission =
      testing::WriteMission(testing::MakeTempDir("group"), mesh, json::array({{{"type", "plane"}, {"group", "front"}}}), kGsd);
  const Plan plan = planner::PlanMission(mission, mesh, caster);
  ASSERT_EQ(plan.strips.size(), 2u);
  for (const Viewpoint* v : plan.Viewpoints()) EXPECT_NEAR(v->position_m.y(), -18.24, 1e-6);
}

}  // namespace
}  // namespace nook
