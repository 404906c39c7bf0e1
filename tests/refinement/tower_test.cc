// A three-tier octagonal tower with eaves, drawn as ONE regular body around its lowest storey. The
// upper storeys step back 3.2 m and 5.5 m: strips that stay on the sketch would see them at up to
// 1.5 x the GSD; projecting the structure lines onto the real walls keeps every storey at d.
#include <gtest/gtest.h>

#include <iostream>

#include "refinement/refine.h"
#include "planner/strip_units.h"
#include "tests/planner/planner_test_util.h"

namespace nook {
namespace {

using nlohmann::json;

constexpr double kGsd = 0.003;  // d = 3648 * 3 mm = 10.944 m
constexpr double kRotation = 22.5;

struct Tower {
  Mesh mesh;
  std::vector<int> walls;  // the side walls of the three storeys
};

Tower MakeTower() {
  Tower tower;
  tower.mesh = testing::EmptyMesh({"walls", "eaves"});
  auto storey = [&](double radius, double z0, double z1) {
    const std::vector<int> walls =
        testing::AddPrism(&tower.mesh, testing::RegularPolygon(8, radius, kRotation), z0, z1, false, 0, 0);
    tower.walls.insert(tower.walls.end(), walls.begin(), walls.end());
  };
  auto eave = [&](double radius, double z0, double z1) {
    testing::AddPrism(&tower.mesh, testing::RegularPolygon(8, radius, kRotation), z0, z1, true, 1, 1);
  };
  storey(10.0, 0.0, 7.0);
  eave(11.0, 7.0, 7.3);
  storey(6.5, 7.3, 13.0);
  eave(7.5, 13.0, 13.3);
  storey(4.0, 13.3, 18.0);
  eave(5.0, 18.0, 18.2);
  // Pyramid roof.
  const std::vector<Eigen::Vector2d> roof = testing::RegularPolygon(8, 5.0, kRotation);
  for (size_t i = 0; i < roof.size(); ++i) {
    const Eigen::Vector2d& a = roof[i];
    const Eigen::Vector2d& b = roof[(i + 1) % roof.size()];
    testing::AddTriangle(&tower.mesh, {a.x(), a.y(), 18.2}, {b.x(), b.y(), 18.2}, {0, 0, 21.0}, 1);
  }
  return tower;
}

json TowerBody() {
  return json::array({{{"type", "body"},
                       {"name", "tower"},
                       {"regular", {{"sides", 8}, {"center_m", {0, 0}}, {"radius_m", 10.5}, {"rotation_deg", kRotation}}},
                       {"z_min_m", 0},
                       {"z_max_m", 18}}});
}

class TowerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    tower_ = MakeTower();
    caster_ = std::make_unique<RayCaster>(tower_.mesh);
    mission_ = testing::WriteMission(testing::MakeTempDir("planner_tower"), tower_.mesh, TowerBody(), kGsd);
  }
  testing::CoverageResult Coverage(const std::vector<CameraPose>& poses) const {
    return testing::SeenCoverage(tower_.mesh, *caster_, tower_.walls, mission_.camera, poses, kGsd);
  }
  Tower tower_;
  std::unique_ptr<RayCaster> caster_;
  Mission mission_;
};

TEST_F(TowerTest, OneBodyCoversAllThreeStoreysAtTheGsd) {
  const Plan plan = refinement::PlanAndRefine(mission_, tower_.mesh, *caster_);
  const testing::CoverageResult coverage = Coverage(testing::PosesOf(plan));
  std::cout << "tower (one body): " << plan.strips.size() << " strips, " << plan.NumViewpoints()
            << " viewpoints, wall area " << coverage.area_m2 << " m2, seen by >= 2 views at <= 1.25 GSD: "
            << 100 * coverage.Fraction() << " %\n";
  RecordProperty("coverage_percent", std::to_string(100 * coverage.Fraction()));
  EXPECT_GE(coverage.Fraction(), 0.97);
  EXPECT_GE(testing::MinClearance(plan, *caster_), mission_.requirements.min_clearance_m);
  // Each strip flies at one altitude.
  for (const Strip& strip : plan.strips) {
    for (const Viewpoint& v : strip.viewpoints) EXPECT_DOUBLE_EQ(v.position_m.z(), strip.viewpoints[0].position_m.z());
  }
}

TEST_F(TowerTest, ViewpointsStandOffFromTheStoreyTheyPhotograph) {
  const Plan plan = refinement::PlanAndRefine(mission_, tower_.mesh, *caster_);
  int facing = 0;
  for (const Viewpoint* v : plan.Viewpoints()) {
    Ray ray;
    ray.origin_m = v->position_m;
    ray.direction = ViewDirection(v->heading_deg, v->pitch_deg);
    const RayHit hit = caster_->Intersect(ray);
    ASSERT_TRUE(hit.hit) << v->id;
    if (std::abs(hit.normal.dot(ray.direction)) > 0.999) {  // a wall facing the camera square on
      ++facing;
      EXPECT_NEAR(hit.t, mission_.StandOffDistanceM(), 1e-3) << v->id;
    }
  }
  EXPECT_GT(facing, plan.NumViewpoints() / 3);
}

TEST_F(TowerTest, NaiveFixedRadiusRingFailsTheCheck) {
  // The same strips flown on the sketch (d from the drawn octagon, no projection): the stepped-back
  // storeys are seen from up to d + 5.5 m. The check must catch this.
  const planner::StripGeometry geometry = planner::StripGeometry::Make(mission_.camera, mission_.requirements,
                                                                       mission_.StandOffDistanceM());
  const std::vector<Eigen::Vector2d> sketch = testing::RegularPolygon(8, 10.5, kRotation);
  std::vector<CameraPose> ring;
  for (size_t i = 0; i < sketch.size(); ++i) {
    const Eigen::Vector2d a = sketch[i], b = sketch[(i + 1) % sketch.size()];
    const Eigen::Vector2d along = (b - a).normalized();
    const Eigen::Vector3d normal(along.y(), -along.x(), 0);
    for (double z : planner::FootprintCentres(18, geometry.footprint_height_m, geometry.line_spacing_m, false)) {
      for (double s : planner::FootprintCentres((b - a).norm(), geometry.footprint_width_m, geometry.shot_spacing_m, true)) {
        CameraPose pose;
        const Eigen::Vector2d p = a + along * s;
        pose.position_m = Eigen::Vector3d(p.x(), p.y(), z) + normal * geometry.stand_off_m;
        planner::OrientCamera(-normal, Eigen::Vector3d(along.x(), along.y(), 0), &pose.heading_deg, &pose.pitch_deg);
        ring.push_back(pose);
      }
    }
  }
  const testing::CoverageResult coverage = Coverage(ring);
  std::cout << "tower (naive ring, " << ring.size() << " viewpoints): " << 100 * coverage.Fraction() << " %\n";
  RecordProperty("naive_coverage_percent", std::to_string(100 * coverage.Fraction()));
  EXPECT_LT(coverage.Fraction(), 0.97);
}

TEST_F(TowerTest, AutoExtractionCoversTheWalls) {
  const Mission mission = testing::WriteMission(testing::MakeTempDir("planner_tower_auto"), tower_.mesh,
                                                json::array({{{"type", "auto"}}}), kGsd);
  const Plan plan = refinement::PlanAndRefine(mission, tower_.mesh, *caster_);
  const testing::CoverageResult coverage = Coverage(testing::PosesOf(plan));
  std::cout << "tower (auto): " << plan.strips.size() << " strips, " << plan.NumViewpoints() << " viewpoints, "
            << 100 * coverage.Fraction() << " %\n";
  EXPECT_GE(coverage.Fraction(), 0.95);
  EXPECT_GE(testing::MinClearance(plan, *caster_), mission.requirements.min_clearance_m);
}

}  // namespace
}  // namespace nook
