// The bundled tower mission (assets/tower) end to end, as issue #6 asks: nook's plan (strips plus
// gap filling, refinement/gap_filling.h) reaches >= 98 % coverage at the target GSD as the evaluation
// measures it; without gap filling and with the orbit baseline of a similar number of photos it
// reaches less. Every gap-filling shot keeps the clearance, sees its target and stays within the
// gimbal's range; the plan is the same on a second run.
#include <gtest/gtest.h>

#include "core/mesh_io.h"
#include "core/mission.h"
#include "evaluation/evaluate.h"
#include "planner/baselines.h"
#include "planner/flight_path.h"
#include "refinement/refine.h"
#include "tests/planner/planner_test_util.h"
#include "tests/test_support.h"

namespace nook {
namespace {

class TowerMission : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    mission_ = new Mission(LoadMission(testing::AssetsDir() / "tower" / "mission.json"));
    mesh_ = new Mesh(LoadMesh(mission_->proxy.path, {mission_->proxy.up, mission_->proxy.unit_scale}));
    caster_ = new RayCaster(*mesh_);
  }
  static void TearDownTestSuite() {
    delete caster_;
    delete mesh_;
    delete mission_;
  }

  static Plan PlanTower(bool gap_filling) {
    refinement::PlanningOptions options;
    options.gap_filling.enabled = gap_filling;
    Plan plan = refinement::PlanAndRefine(*mission_, *mesh_, *caster_, options);
    planner::BuildFlightPath(*mission_, *caster_, &plan);
    return plan;
  }

  static double Coverage(const Plan& plan) {
    const Mission mission = MissionOfPlan(plan);
    evaluation::EvaluateOptions options = evaluation::OptionsForMission(mission);
    options.show_progress = false;
    return evaluation::EvaluatePlan(plan, *mesh_, mission.objects, options).mission.target.Fraction();
  }

  static Mission* mission_;
  static Mesh* mesh_;
  static RayCaster* caster_;
};

Mission* TowerMission::mission_ = nullptr;
Mesh* TowerMission::mesh_ = nullptr;
RayCaster* TowerMission::caster_ = nullptr;

TEST_F(TowerMission, NookPlanCoversTheTowerAndTheOrbitDoesNot) {
  const Plan plan = PlanTower(true);
  const Plan strips_only = PlanTower(false);
  const Plan orbit = planner::MakeBaselinePlan(planner::BaselineKind::kOrbit, *mission_, *mesh_, *caster_);
  const double nook = Coverage(plan), without = Coverage(strips_only), ring = Coverage(orbit);
  std::printf("tower: nook %d photos %.2f %%, strips only %d photos %.2f %%, orbit %d photos %.2f %%\n",
              plan.NumViewpoints(), 100 * nook, strips_only.NumViewpoints(), 100 * without, orbit.NumViewpoints(),
              100 * ring);
  EXPECT_GE(nook, 0.98);
  EXPECT_LT(without, nook - 0.05);
  EXPECT_LT(ring, nook);
  // "A similar number of photos": the orbit flies within a factor of 1.5 of nook's count.
  EXPECT_GT(orbit.NumViewpoints(), plan.NumViewpoints() / 1.5);
  EXPECT_LT(orbit.NumViewpoints(), plan.NumViewpoints() * 1.5);
  // Gap filling measures with the report's own elements and rule: its figure is the report's, to
  // the 6 decimals plan.json keeps.
  EXPECT_NEAR(plan.stats.at("gap_filling").at("coverage_after").get<double>(), nook, 5e-7 + 1e-12);
}

TEST_F(TowerMission, GapFillingShotsAreSafeSeeingAndReachable) {
  const Plan plan = PlanTower(true);
  const double clearance = mission_->requirements.min_clearance_m;
  int fills = 0;
  for (const Strip& strip : plan.strips) {
    if (strip.kind != "fill") continue;
    for (const Viewpoint& v : strip.viewpoints) {
      ++fills;
      const NearestSurface nearest = caster_->Nearest(v.position_m, clearance);
      EXPECT_FALSE(nearest.found) << v.id << " is " << nearest.distance_m << " m from the proxy";
      const Eigen::Vector3d to_camera = v.position_m - v.target_m;
      const double distance = to_camera.norm();
      EXPECT_NEAR(distance, v.distance_m, 1e-5) << v.id;
      EXPECT_FALSE(caster_->Occluded({v.target_m + to_camera / distance * 0.02, to_camera / distance, 0.0,
                                      distance - 0.03}))
          << v.id << " does not see its target";
      EXPECT_GE(v.pitch_deg, mission_->flight.gimbal_pitch_min_deg) << v.id;
      EXPECT_LE(v.pitch_deg, mission_->flight.gimbal_pitch_max_deg) << v.id;
      // Aimed at its target: the optical axis passes through it.
      const Eigen::Vector3d axis = ViewDirection(v.heading_deg, v.pitch_deg);
      EXPECT_LT((v.position_m + axis * v.distance_m - v.target_m).norm(), 1e-4) << v.id;
    }
  }
  EXPECT_GT(fills, 0);
  EXPECT_EQ(fills, plan.stats.at("gap_filling").at("viewpoints_added").get<int>());
}

// Issue #3: `auto` on the bundled tower produces line objects whose strips (with gap filling)
// cover >= 95 % of the facade area: near-vertical surface open to the outside, seen by >= 2
// viewpoints at <= 1.25 x the GSD (tests/planner/planner_test_util.h, independent of the evaluation).
TEST_F(TowerMission, AutoExtractionCoversTheFacades) {
  nlohmann::json document = mission_->raw;
  document["proxy"]["path"] = mission_->proxy.path.string();
  document["objects"] = nlohmann::json::array({{{"type", "auto"}}});
  const Mission mission = ParseMission(document, mission_->file);
  const Plan plan = refinement::PlanAndRefine(mission, *mesh_, *caster_);
  ASSERT_GT(plan.objects[0].value("line_objects", 0), 0);
  std::vector<int> facades;
  for (int t = 0; t < mesh_->NumTriangles(); ++t) {
    if (mesh_->TriangleArea(t) > 0 && std::abs(mesh_->FaceNormal(t).z()) < 0.3) facades.push_back(t);
  }
  const testing::CoverageResult coverage =
      testing::SeenCoverage(*mesh_, *caster_, facades, mission.camera, testing::PosesOf(plan),
                            mission.requirements.gsd_m, 1.25, 2, 4.0, nullptr, false, true);
  std::printf("tower auto: %d line objects, %d viewpoints, open facades %.1f m2 seen: %.2f %%\n",
              plan.objects[0].value("line_objects", 0), plan.NumViewpoints(), coverage.area_m2,
              100 * coverage.Fraction());
  EXPECT_GE(coverage.Fraction(), 0.95);
  EXPECT_GE(testing::MinClearance(plan, *caster_), mission.requirements.min_clearance_m);
}

TEST_F(TowerMission, PlanIsDeterministic) {
  EXPECT_EQ(PlanToJson(PlanTower(true)).dump(), PlanToJson(PlanTower(true)).dump());
}

}  // namespace
}  // namespace nook
