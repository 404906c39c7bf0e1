// The stages as library calls (apps/stages.h, issue #15): `nook run` and the commands run the same
// functions, and each stage writes the options it ran with beside its outputs (options.json).
#include "apps/stages.h"

#include "core/file_util.h"
#include "tests/reliability/hostile.h"

namespace nook {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

json ReadJson(const fs::path& path) { return json::parse(ReadFile(path)); }

TEST(StageOptions, RunWritesTheEffectiveOptionsOfEveryStage) {
  const fs::path dir = testing::MakeTempDir("stage_options_run");
  testing::WriteBox(dir / "box.obj");
  json mission = testing::BoxMission();
  mission["evaluation"] = {{"max_incidence_deg", 65}, {"min_views", 3}};
  mission["run"] = {{"preview_width_px", 320}, {"ortho_views", {"dom"}}};
  std::ofstream(dir / "m.json") << mission.dump();
  const testing::NookResult result =
      testing::RunNookIn(dir, "run --stages plan,render,evaluate,ortho,report --out out m.json", 300);
  ASSERT_EQ(result.status, 0) << result.output;

  const json plan = ReadJson(dir / "out" / "plan" / cli::kStageOptionsFile);
  EXPECT_EQ(plan["stage"], "plan");
  EXPECT_EQ(plan["inputs"]["mission"], fs::canonical(dir / "m.json").string());
  EXPECT_EQ(plan["options"]["gap_filling"]["enabled"], true);

  const json render = ReadJson(dir / "out" / "render" / cli::kStageOptionsFile);
  EXPECT_EQ(render["options"]["width_px"], 320);  // run.preview_width_px
  EXPECT_EQ(render["options"]["image_size_px"][0], 320);

  const json evaluation = ReadJson(dir / "out" / "evaluation" / cli::kStageOptionsFile);
  EXPECT_EQ(evaluation["options"]["max_incidence_deg"], 65);  // the mission's, through the plan
  EXPECT_EQ(evaluation["options"]["min_views"], 3);

  // A run's DOM: Wallis dodging and twice the photo GSD unless the mission says otherwise.
  const json ortho = ReadJson(dir / "out" / "ortho" / "options_dom.json");
  EXPECT_EQ(ortho["options"]["dodge"], "wallis");
  EXPECT_DOUBLE_EQ(ortho["options"]["gsd_m"].get<double>(), 0.01);
}

TEST(StageOptions, CommandLineOverridesAreWhatTheStageRecords) {
  const fs::path dir = testing::MakeTempDir("stage_options_cli");
  testing::WriteBox(dir / "box.obj");
  std::ofstream(dir / "m.json") << testing::BoxMission().dump();
  ASSERT_EQ(testing::RunNookIn(dir, "plan m.json --out p --no-gap-filling", 120).status, 0);
  EXPECT_EQ(ReadJson(dir / "p" / cli::kStageOptionsFile)["options"]["gap_filling"]["enabled"], false);
  const testing::NookResult evaluate = testing::RunNookIn(dir, "evaluate p/plan.json --out e --min-views 4", 120);
  ASSERT_EQ(evaluate.status, 0) << evaluate.output;
  const json options = ReadJson(dir / "e" / cli::kStageOptionsFile)["options"];
  EXPECT_EQ(options["min_views"], 4);
  EXPECT_EQ(options["max_incidence_deg"], 70);  // the default: the mission sets none
}

TEST(StageOptions, StagesAreLibraryCalls) {
  const fs::path dir = testing::MakeTempDir("stage_options_library");
  testing::WriteBox(dir / "box.obj");
  std::ofstream(dir / "m.json") << testing::BoxMission().dump();
  cli::PlanStageOptions plan_options{dir / "m.json", dir / "plan", {}};
  plan_options.planning.gap_filling.enabled = false;
  const cli::PlanStageResult plan = cli::RunPlanStage(plan_options);
  EXPECT_EQ(plan.outcome.exit_code, 0);
  EXPECT_GT(plan.plan.NumViewpoints(), 0);
  EXPECT_TRUE(fs::exists(dir / "plan" / "plan.json"));

  cli::EvaluateStageOptions evaluate;
  evaluate.plan = dir / "plan" / "plan.json";
  evaluate.out_dir = dir / "evaluation";
  evaluate.overrides.min_views = 1;
  const cli::EvaluateStageResult one_view = cli::RunEvaluateStage(evaluate);
  evaluate.overrides.min_views = 50;  // more views than the plan has photos of any wall
  evaluate.out_dir = dir / "evaluation_50";
  const cli::EvaluateStageResult fifty_views = cli::RunEvaluateStage(evaluate);
  EXPECT_EQ(one_view.views, plan.plan.NumViewpoints());
  EXPECT_GT(one_view.target.Fraction(), 0.9);
  EXPECT_EQ(fifty_views.target.Fraction(), 0.0);
  EXPECT_TRUE(fs::exists(dir / "evaluation" / "coverage.json"));
}

}  // namespace
}  // namespace nook
