// Eq. 1 and 2 on a closed-form scene: a 40 x 20 m facade, dji_p4rtk (f_px = 3648), GSD 5 mm:
// d = 18.24 m, W = 27.36 m, H = 18.24 m, line spacing 9.12 m, shot spacing 8.208 m.
#include <gtest/gtest.h>

#include <cmath>

#include "core/plan.h"
#include "planner/planner.h"
#include "planner/strip_units.h"
#include "tests/planner/planner_test_util.h"

namespace nook {
namespace {

using nlohmann::json;

constexpr double kGsd = 0.005;

// A 40 x 10 x 20 m box; its front (south, y = 0) facade is the 40 x 20 m object.
Mesh FacadeBox() {
  Mesh mesh = testing::EmptyMesh();
  testing::AddPrism(&mesh, {{0, 0}, {40, 0}, {40, 10}, {0, 10}}, 0, 20);
  return mesh;
}

json FacadePlane() {
  return json::array({{{"type", "plane"}, {"polygon_m", {{0, 0, 0}, {40, 0, 0}, {40, 0, 20}, {0, 0, 20}}}}});
}

TEST(FootprintCentres, CountsFollowEquationOne) {
  // n = ceil((L - F) / s) + 1, spacing exactly s, centred.
  EXPECT_EQ(planner::FootprintCentres(40, 27.36, 8.208, false).size(), 3u);
  EXPECT_EQ(planner::FootprintCentres(20, 18.24, 9.12, false).size(), 2u);
  EXPECT_EQ(planner::FootprintCentres(10, 18.24, 9.12, false).size(), 1u);
  EXPECT_EQ(planner::FootprintCentres(18.24 + 2 * 9.12, 18.24, 9.12, false).size(), 3u);  // exact fit
  // Stereo ends: two more, or two when the whole length fits in the overlap of two photos.
  EXPECT_EQ(planner::FootprintCentres(40, 27.36, 8.208, true).size(), 5u);
  EXPECT_EQ(planner::FootprintCentres(5, 27.36, 8.208, true).size(), 2u);
  EXPECT_EQ(planner::FootprintCentres(25, 27.36, 8.208, true).size(), 3u);
  const std::vector<double> centres = planner::FootprintCentres(40, 27.36, 8.208, false);
  EXPECT_NEAR(centres[0] - 27.36 / 2, 40 / 2.0 - 8.208 - 13.68, 1e-12);
  EXPECT_LE(centres.front() - 27.36 / 2, 0.0);  // the footprints reach both ends
  EXPECT_GE(centres.back() + 27.36 / 2, 40.0);
}

class FacadeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    mesh_ = FacadeBox();
    caster_ = std::make_unique<RayCaster>(mesh_);
    mission_ = testing::WriteMission(testing::MakeTempDir("planner_facade"), mesh_, FacadePlane(), kGsd);
    plan_ = planner::PlanMission(mission_, mesh_, *caster_);
  }
  Mesh mesh_;
  std::unique_ptr<RayCaster> caster_;
  Mission mission_;
  Plan plan_;
};

TEST_F(FacadeTest, StandOffIsFocalTimesGsd) {
  EXPECT_DOUBLE_EQ(mission_.camera.FocalPx(), 3648.0);
  EXPECT_NEAR(mission_.StandOffDistanceM(), 18.24, 1e-12);
  EXPECT_DOUBLE_EQ(plan_.stand_off_m, 18.24);
  EXPECT_TRUE(plan_.warnings.empty()) << plan_.warnings.front().message;
}

TEST_F(FacadeTest, LineAndShotCountsFollowTheFormulas) {
  // Lines: ceil((20 - 18.24) / 9.12) + 1 = 2. Shots: ceil((40 - 27.36) / 8.208) + 3 = 5 (stereo ends).
  ASSERT_EQ(plan_.strips.size(), 2u);
  for (const Strip& strip : plan_.strips) {
    EXPECT_EQ(strip.kind, "facade");
    EXPECT_EQ(strip.object, 0);
    EXPECT_EQ(strip.viewpoints.size(), 5u);
  }
  EXPECT_EQ(plan_.strips[0].id, "o0_s00");
  EXPECT_EQ(plan_.strips[1].viewpoints[3].id, "o0_s01_v003");
  EXPECT_EQ(plan_.NumViewpoints(), 10);
}

TEST_F(FacadeTest, EveryStripAtOneAltitudeLookingAtTheFacade) {
  for (const Strip& strip : plan_.strips) {
    for (const Viewpoint& v : strip.viewpoints) {
      EXPECT_DOUBLE_EQ(v.position_m.z(), strip.viewpoints[0].position_m.z());
      EXPECT_NEAR(v.position_m.y(), -18.24, 1e-6);
      EXPECT_NEAR(v.heading_deg, 0.0, 1e-6);  // looking north, at the south facade
      EXPECT_NEAR(v.pitch_deg, 0.0, 1e-6);
      EXPECT_NEAR(v.distance_m, 18.24, 1e-6);
    }
  }
}

TEST_F(FacadeTest, OverlapsRecomputedFromPositionsMatchTheRequest) {
  const Eigen::Vector2d footprint = mission_.camera.FootprintAtDistance(plan_.stand_off_m);
  for (const Strip& strip : plan_.strips) {
    for (size_t i = 1; i < strip.viewpoints.size(); ++i) {
      const double spacing = (strip.viewpoints[i].position_m - strip.viewpoints[i - 1].position_m).norm();
      EXPECT_NEAR(1 - spacing / footprint.x(), 0.7, 0.01);
    }
  }
  const double line_spacing =
      std::abs(plan_.strips[1].viewpoints[0].position_m.z() - plan_.strips[0].viewpoints[0].position_m.z());
  EXPECT_NEAR(1 - line_spacing / footprint.y(), 0.5, 0.01);
}

TEST_F(FacadeTest, EveryOpticalAxisMeetsTheFacadeAtTheStandOff) {
  for (const Viewpoint* v : plan_.Viewpoints()) {
    Ray ray;
    ray.origin_m = v->position_m;
    ray.direction = ViewDirection(v->heading_deg, v->pitch_deg);
    const RayHit hit = caster_->Intersect(ray);
    ASSERT_TRUE(hit.hit) << v->id;
    EXPECT_NEAR(hit.point_m.y(), 0.0, 1e-4) << v->id;  // on the facade
    EXPECT_NEAR(hit.t, 18.24, 1e-3) << v->id;
    EXPECT_NEAR((hit.point_m - v->target_m).norm(), 0.0, 1e-3) << v->id;
  }
}

TEST_F(FacadeTest, EveryFacadePointLiesInTwoFootprints) {
  int fewest = 1 << 30;
  for (double x = 0; x <= 40 + 1e-9; x += 0.5) {
    for (double z = 0; z <= 20 + 1e-9; z += 0.5) {
      int footprints = 0;
      for (const Viewpoint* v : plan_.Viewpoints()) {
        const Eigen::Isometry3d world_from_camera = WorldFromCamera(v->Pose());
        const Eigen::Vector3d p = world_from_camera.inverse() * Eigen::Vector3d(x, 0, z);
        if (p.z() > 0 && mission_.camera.InImage(mission_.camera.Project(p))) ++footprints;
      }
      fewest = std::min(fewest, footprints);
      EXPECT_GE(footprints, 2) << "facade point x = " << x << ", z = " << z;
    }
  }
  RecordProperty("fewest_footprints", fewest);
}

TEST_F(FacadeTest, SeenByTwoViewsAtTheTargetGsd) {
  std::vector<int> front;
  for (int t = 0; t < mesh_.NumTriangles(); ++t) {
    if (mesh_.FaceNormal(t).y() < -0.99) front.push_back(t);
  }
  const testing::CoverageResult coverage =
      testing::SeenCoverage(mesh_, *caster_, front, mission_.camera, testing::PosesOf(plan_), kGsd);
  EXPECT_NEAR(coverage.area_m2, 800.0, 1e-6);
  EXPECT_GE(coverage.Fraction(), 0.999);
}

TEST_F(FacadeTest, SameMissionGivesByteIdenticalPlanJson) {
  const RayCaster other_caster(mesh_);
  const Plan again = planner::PlanMission(mission_, mesh_, other_caster);
  EXPECT_EQ(PlanToJson(plan_).dump(1), PlanToJson(again).dump(1));
}

TEST_F(FacadeTest, PlanJsonRoundTrips) {
  const auto dir = testing::MakeTempDir("planner_roundtrip");
  WritePlan(plan_, dir / "plan.json");
  const Plan read = ReadPlan(dir / "plan.json");
  ASSERT_EQ(read.strips.size(), plan_.strips.size());
  EXPECT_EQ(read.NumViewpoints(), plan_.NumViewpoints());
  EXPECT_EQ(read.camera.width_px, 5472);
  EXPECT_DOUBLE_EQ(read.stand_off_m, plan_.stand_off_m);
  for (size_t s = 0; s < read.strips.size(); ++s) {
    EXPECT_EQ(read.strips[s].id, plan_.strips[s].id);
    for (size_t v = 0; v < read.strips[s].viewpoints.size(); ++v) {
      EXPECT_EQ(read.strips[s].viewpoints[v].position_m, plan_.strips[s].viewpoints[v].position_m);
      EXPECT_EQ(read.strips[s].viewpoints[v].heading_deg, plan_.strips[s].viewpoints[v].heading_deg);
    }
  }
  EXPECT_EQ(PlanToJson(read).dump(1), PlanToJson(plan_).dump(1));
}

TEST(Facade, WithoutStereoEndsShotsFollowThePlainFormula) {
  const Mesh mesh = FacadeBox();
  const RayCaster caster(mesh);
  const Mission mission = testing::WriteMission(testing::MakeTempDir("planner_plain"), mesh, FacadePlane(), kGsd);
  planner::PlannerOptions options;
  options.stereo_ends = false;
  const Plan plan = planner::PlanMission(mission, mesh, caster, options);
  ASSERT_EQ(plan.strips.size(), 2u);
  EXPECT_EQ(plan.strips[0].viewpoints.size(), 3u);  // ceil((40 - 27.36) / 8.208) + 1
}

TEST(Facade, BodyFaceKeepsTheStandOffFromTheRealWallBehindTheSketch) {
  // The body is drawn 3 m outside the box on every side: the strips still stand d from the walls.
  const Mesh mesh = FacadeBox();
  const RayCaster caster(mesh);
  const json objects = json::array({{{"type", "body"},
                                     {"footprint_m", {{-3, -3}, {43, -3}, {43, 13}, {-3, 13}}},
                                     {"z_min_m", 0},
                                     {"z_max_m", 20}}});
  const Mission mission = testing::WriteMission(testing::MakeTempDir("planner_body_out"), mesh, objects, kGsd);
  const Plan plan = planner::PlanMission(mission, mesh, caster);
  ASSERT_FALSE(plan.strips.empty());
  for (const Viewpoint* v : plan.Viewpoints()) {
    Ray ray;
    ray.origin_m = v->position_m;
    ray.direction = ViewDirection(v->heading_deg, v->pitch_deg);
    const RayHit hit = caster.Intersect(ray);
    if (!hit.hit) continue;  // stereo shots beyond a corner look past it
    if (std::abs(hit.normal.dot(ray.direction)) < 0.999) continue;
    EXPECT_NEAR(hit.t, 18.24, 1e-3) << v->id;
  }
}

}  // namespace
}  // namespace nook
