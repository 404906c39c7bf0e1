// Mission-level behaviour: coverage reacts to the plan, results do not depend on the thread
// count, shards merge into the single-run result, and the target rules pick the right surface.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>

#include "core/error.h"
#include "core/ray_caster.h"
#include "evaluation/evaluate.h"
#include "evaluation/exposure.h"
#include "evaluation/visibility.h"
#include "tests/evaluation/synthetic_scenes.h"
#include "tests/test_support.h"

namespace nook::evaluation {
namespace {

using testing::MakeFacade;
using testing::MakeFacadePlan;
using testing::Range;
using testing::QuietOptions;
using testing::SmallCamera;


Plan FacadePlan() { return MakeFacadePlan(SmallCamera(), 10, {4, 8, 12, 16}, Range(5, 35, 3), 0.1); }

TEST(Coverage, RemovingEveryOtherStripLowersCoverage) {
  const Mesh mesh = MakeFacade(1.0);
  Plan plan = FacadePlan();
  const double full = EvaluatePlan(plan, mesh, {}, QuietOptions()).mission.target.Fraction();
  Plan thinned = plan;
  thinned.strips.clear();
  for (size_t s = 0; s < plan.strips.size(); s += 2) thinned.strips.push_back(plan.strips[s]);
  const Evaluation e = EvaluatePlan(thinned, mesh, {}, QuietOptions());
  std::printf("coverage with 4 strips %.4f, with every other strip removed %.4f\n", full, e.mission.target.Fraction());
  // Closed form: rows z = 4, 12 with 8 m footprints leave z > 16 unseen; the strips x < 3 and
  // x > 37 are single-view; the rest (34 x 16 m) has two views or more.
  EXPECT_NEAR(full, (800.0 - 4 * 3 * 4) / 800.0, 1e-9);  // only the four 3 x 4 m corners have one view
  EXPECT_NEAR(e.mission.target.Fraction(), 34.0 * 16.0 / 800.0, 1e-9);
  EXPECT_NEAR(e.mission.target.area_by_reason[static_cast<int>(UncoveredReason::kNotSeen)], 160.0, 1e-6);
  EXPECT_NEAR(e.mission.target.area_by_reason[static_cast<int>(UncoveredReason::kSingleView)], 96.0, 1e-6);
}

TEST(Coverage, CoarseAndObliqueViewsAreNamedAsReasons) {
  const Mesh mesh = MakeFacade(1.0);
  Plan plan = FacadePlan();
  plan.requirements.gsd_m = 0.05;  // the cameras deliver 0.1 m: everything too coarse
  Evaluation e = EvaluatePlan(plan, mesh, {}, QuietOptions());
  EXPECT_EQ(e.mission.target.covered_area_m2, 0.0);
  EXPECT_GT(e.mission.target.area_by_reason[static_cast<int>(UncoveredReason::kGsdTooCoarse)], 700.0);
  // One camera almost edge-on (80 deg incidence): seen only beyond the incidence limit.
  Plan oblique = MakeFacadePlan(SmallCamera(), 10, {10}, {20}, 0.1);
  oblique.strips[0].viewpoints[0].position_m = Eigen::Vector3d(-40, -8, 10);
  oblique.strips[0].viewpoints[0].heading_deg = 80;
  e = EvaluatePlan(oblique, mesh, {}, QuietOptions());
  EXPECT_EQ(e.mission.target.seen_area_m2, 0.0);
  EXPECT_GT(e.mission.target.area_by_reason[static_cast<int>(UncoveredReason::kTooOblique)], 10.0);
}

TEST(Coverage, ResultsDoNotDependOnTheThreadCount) {
  const Mesh mesh = MakeFacade(0.5);
  const Plan plan = FacadePlan();
  std::string one, many;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = CoverageJson(plan, mesh, EvaluatePlan(plan, mesh, {}, QuietOptions())).dump();
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 8);
    many = CoverageJson(plan, mesh, EvaluatePlan(plan, mesh, {}, QuietOptions())).dump();
  }
  EXPECT_EQ(one, many);
}

// Views in groups (with a group's merge overlapping the next group's work) give the log of one
// view after another, observation for observation, on 1 and 8 threads; progress adds up.
TEST(Coverage, GroupedViewsGiveTheLogOfOneViewAfterAnother) {
  const Mesh mesh = MakeFacade(0.5);
  const Plan plan = FacadePlan();
  const EvaluateOptions options = ResolveOptions(plan, QuietOptions());
  const SurfaceModel model = BuildSurfaceModel(mesh, options.spec.samples_per_m2);
  const RayCaster caster(mesh);
  std::vector<CameraPose> poses;
  for (const Viewpoint* v : plan.Viewpoints()) poses.push_back(v->Pose());
  ASSERT_GT(poses.size(), 17u);  // more than two groups, the last one partial
  ObservationLog single;
  {
    VisibilityEvaluator evaluator(caster, model, plan.camera, options.visibility);
    for (size_t v = 0; v < poses.size(); ++v) evaluator.EvaluateView(poses[v], static_cast<uint32_t>(v + 3), &single);
  }
  ASSERT_GT(single.observations.size(), 100u);
  for (const int threads : {1, 8}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    VisibilityEvaluator evaluator(caster, model, plan.camera, options.visibility);
    ObservationLog grouped;
    int done = 0;
    evaluator.EvaluateViews(poses, 3, &grouped, [&](int n) { done += n; });
    EXPECT_EQ(done, static_cast<int>(poses.size()));
    EXPECT_EQ(grouped.views, single.views);
    EXPECT_EQ(grouped.rays, single.rays);
    EXPECT_EQ(grouped.samples_tested, single.samples_tested);
    EXPECT_EQ(grouped.oblique_views, single.oblique_views);
    ASSERT_EQ(grouped.observations.size(), single.observations.size()) << threads << " threads";
    for (size_t i = 0; i < single.observations.size(); ++i) {
      const Observation& a = grouped.observations[i];
      const Observation& b = single.observations[i];
      ASSERT_TRUE(a.triangle == b.triangle && a.view == b.view && a.gsd_m == b.gsd_m &&
                  a.cos_incidence == b.cos_incidence)
          << "observation " << i << ", " << threads << " threads";
    }
  }
}

TEST(Coverage, ShardsMergeIntoTheSingleRunResult) {
  const Mesh mesh = MakeFacade(1.0);
  const Plan plan = FacadePlan();
  const Evaluation single = EvaluatePlan(plan, mesh, {}, QuietOptions());
  const EvaluateOptions options = ResolveOptions(plan, QuietOptions());
  SurfaceModel model = BuildSurfaceModel(mesh, options.spec.samples_per_m2);
  const RayCaster caster(mesh);
  model.exposed = ExposedElements(model, caster);
  std::vector<std::filesystem::path> dirs;
  const std::filesystem::path root = testing::MakeTempDir("shards");
  for (int k = 2; k >= 0; --k) {  // any order
    EvaluateOptions shard = options;
    shard.shard_index = k;
    shard.shard_count = 3;
    WriteShard(plan, mesh, shard, ObserveViews(plan, caster, model, shard), root / std::to_string(k));
    dirs.push_back(root / std::to_string(k));
  }
  const ObservationLog merged = ReadShards(plan, mesh, options, dirs);
  const Evaluation from_shards = EvaluateObservations(plan, mesh, model, merged, {}, options);
  EXPECT_EQ(CoverageJson(plan, mesh, single).dump(), CoverageJson(plan, mesh, from_shards).dump());
  dirs.pop_back();
  EXPECT_THROW(ReadShards(plan, mesh, options, dirs), InputError);  // a missing shard
  Plan other = plan;
  other.strips[0].viewpoints[0].position_m.x() += 1;
  dirs.push_back(root / "0");
  EXPECT_THROW(ReadShards(other, mesh, options, dirs), InputError);  // another plan
}

// A 10 x 10 x 12 m box on a ground plane: body and plane objects pick its walls, not the ground.
TEST(TargetSurface, BodyAndPlaneRules) {
  Mesh mesh;
  mesh.origin_m = Eigen::Vector3d::Zero();
  mesh.materials.emplace_back();
  mesh.groups = {"box", "ground"};
  auto quad = [&](Eigen::Vector3d a, Eigen::Vector3d b, Eigen::Vector3d c, Eigen::Vector3d d, int group) {
    const int first = mesh.NumVertices();
    for (const Eigen::Vector3d& p : {a, b, c, d}) mesh.positions.push_back(p.cast<float>());
    mesh.triangles.emplace_back(first, first + 1, first + 2);
    mesh.triangles.emplace_back(first, first + 2, first + 3);
    mesh.triangle_material.insert(mesh.triangle_material.end(), 2, 0);
    mesh.triangle_group.insert(mesh.triangle_group.end(), 2, group);
  };
  using V = Eigen::Vector3d;
  quad(V(0, 0, 0), V(10, 0, 0), V(10, 0, 12), V(0, 0, 12), 0);      // south wall, faces -Y
  quad(V(10, 0, 0), V(10, 10, 0), V(10, 10, 12), V(10, 0, 12), 0);  // east, +X
  quad(V(10, 10, 0), V(0, 10, 0), V(0, 10, 12), V(10, 10, 12), 0);  // north, +Y
  quad(V(0, 10, 0), V(0, 0, 0), V(0, 0, 12), V(0, 10, 12), 0);      // west, -X
  quad(V(0, 0, 12), V(10, 0, 12), V(10, 10, 12), V(0, 10, 12), 0);  // roof, +Z
  quad(V(-20, -20, 0), V(30, -20, 0), V(30, 30, 0), V(-20, 30, 0), 1);  // ground, +Z
  PhotographicObjectSpec body;
  body.type = ObjectType::kBody;
  body.json_path = "objects[0]";
  body.footprint_m = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  body.z_min_m = 0;
  body.z_max_m = 12;
  body.top = true;
  PhotographicObjectSpec plane;
  plane.type = ObjectType::kPlane;
  plane.index = 1;
  plane.json_path = "objects[1]";
  plane.polygon_m = {V(0, 0.2, 0), V(0, 0.2, 12), V(10, 0.2, 12), V(10, 0.2, 0)};  // clockwise from the south
  const Plan plan = FacadePlan();
  TargetSurface target = SelectTargetSurface(mesh, {body, plane}, plan, {}, {});
  ASSERT_EQ(target.objects.size(), 2u);
  EXPECT_EQ(target.objects[0].triangles, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(target.objects[0].face, (std::vector<int>{0, 0, 1, 1, 2, 2, 3, 3, -2, -2}));
  EXPECT_EQ(target.objects[1].triangles, (std::vector<int>{0, 1}));
  EXPECT_EQ(target.mask[10] + target.mask[11], 0);  // ground
  body.top = false;
  target = SelectTargetSurface(mesh, {body}, plan, {}, {});
  EXPECT_EQ(target.objects[0].triangles.size(), 8u);
  EvaluationTargetSpec selection;
  selection.groups = {"ground"};
  target = SelectTargetSurface(mesh, {body}, plan, selection, {});
  EXPECT_EQ(target.rule, "selection");
  EXPECT_EQ(target.mask[10] + target.mask[11], 2);
  EXPECT_EQ(target.mask[0], 0);
  selection = {};
  selection.normal = V(1, 0, 0);
  selection.normal_max_angle_deg = 10;
  target = SelectTargetSurface(mesh, {}, plan, selection, {});
  EXPECT_EQ(std::count(target.mask.begin(), target.mask.end(), 1), 2);
  EXPECT_EQ(target.mask[2] + target.mask[3], 2);
}

// The mission's evaluation.target (EvaluationSpec::target) replaces the objects' rule, and is
// written into coverage.json; a selection of the caller (the command line) replaces it in turn.
TEST(TargetSurface, MissionTargetSelectsTheSurface) {
  const Mesh mesh = MakeFacade(1.0);
  const Plan plan = FacadePlan();
  EvaluateOptions options = QuietOptions();
  options.spec.target.region_m = {{0, -1}, {20, -1}, {20, 1}, {0, 1}};  // the west half of the facade
  EXPECT_EQ(ResolveOptions(plan, options).selection.region_m.size(), 4u);
  const Evaluation half = EvaluatePlan(plan, mesh, {}, options);
  EXPECT_EQ(half.target.rule, "selection");
  EXPECT_NEAR(half.mission.target.target_area_m2, 400, 1e-6);
  const nlohmann::ordered_json coverage = CoverageJson(plan, mesh, half);
  EXPECT_EQ(coverage["target"]["mode"], "selection");
  EXPECT_EQ(coverage["target"]["selection"]["region_m"].size(), 4u);
  options.selection.groups = {"facade"};
  const Evaluation whole = EvaluatePlan(plan, mesh, {}, options);
  EXPECT_NEAR(whole.mission.target.target_area_m2, 800, 1e-6);
  EXPECT_FALSE(CoverageJson(plan, mesh, whole)["target"]["selection"].contains("region_m"));
}

}  // namespace
}  // namespace nook::evaluation
