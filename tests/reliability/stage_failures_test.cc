// A run that survives its stages (issue #15): a stage that fails is reported with its reason in
// the summary and index.html, the stages that do not need it still write their outputs, and the
// exit code is non-zero; a view with nothing to show is a warning; the mission's ortho.extent_m
// does not break the run's facade views.
#include "core/file_util.h"
#include "tests/reliability/hostile.h"

namespace nook {
namespace {
namespace fs = std::filesystem;

TEST(StageFailures, FailedOrthoLeavesPlanEvaluationAndReport) {
  const fs::path dir = testing::MakeTempDir("stage_failures");
  testing::WriteBox(dir / "box.obj");
  nlohmann::json mission = testing::BoxMission();
  mission["ortho"] = {{"gsd_m", 1e-5}};  // a 1e6 px wide DOM of a 10 m box: over the pixel budget
  std::ofstream(dir / "m.json") << mission.dump();
  const testing::NookResult result = testing::RunNookIn(dir, "run --stages plan,evaluate,ortho,report --out out m.json", 120);
  EXPECT_EQ(result.status, 1) << result.output;
  EXPECT_NE(result.output.find("stage ortho failed"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("too large"), std::string::npos) << result.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "plan" / "plan.json"));
  EXPECT_TRUE(fs::exists(dir / "out" / "evaluation" / "coverage.json"));
  ASSERT_TRUE(fs::exists(dir / "out" / "index.html"));
  const std::string index = ReadFile(dir / "out" / "index.html");
  EXPECT_NE(index.find("too large"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "out" / ".nook" / "ortho.stamp"));  // the next run tries again
}

TEST(StageFailures, StagesNeedingAFailedPlanDoNotRun) {
  const fs::path dir = testing::MakeTempDir("stage_failures_plan");
  testing::WriteBox(dir / "box.obj");
  nlohmann::json mission = testing::BoxMission();
  // A point far off the box: valid JSON and mission, but the planner cannot resolve it.
  mission["objects"] = {{{"type", "point"}, {"at_m", {500, 500, 5}}}};
  std::ofstream(dir / "m.json") << mission.dump();
  const testing::NookResult result =
      testing::RunNookIn(dir, "run --stages plan,render,evaluate,ortho,report --out out m.json", 120);
  EXPECT_EQ(result.status, 1) << result.output;
  EXPECT_NE(result.output.find("stage plan failed"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("not run: the plan stage failed"), std::string::npos) << result.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "ortho" / "dom.tif")) << result.output;  // needs no plan
  EXPECT_TRUE(fs::exists(dir / "out" / "index.html"));
}

TEST(StageFailures, ViewWithNothingToShowIsAWarning) {
  const fs::path dir = testing::MakeTempDir("stage_nothing");
  // A flat ground: no facade plane.
  testing::WriteText(dir / "ground.obj", "v 0 0 0\nv 20 0 0\nv 20 20 0\nv 0 20 0\nf 1 2 3\nf 1 3 4\n");
  nlohmann::json mission = testing::BoxMission("ground.obj");
  mission["objects"] = {{{"type", "plane"}, {"polygon_m", {{2, 2, 0}, {18, 2, 0}, {18, 18, 0}, {2, 18, 0}}}}};
  std::ofstream(dir / "m.json") << mission.dump();
  const testing::NookResult result = testing::RunNookIn(dir, "ortho m.json --view facades --gsd 0.05 --out o", 60);
  EXPECT_EQ(result.status, 0) << result.output;
  EXPECT_NE(result.output.find("nothing to show"), std::string::npos) << result.output;
}

TEST(StageFailures, MissionExtentDoesNotStopTheRunsFacadeViews) {
  const fs::path dir = testing::MakeTempDir("stage_extent");
  testing::WriteBox(dir / "box.obj");
  nlohmann::json mission = testing::BoxMission();
  mission["ortho"] = {{"extent_m", {-2, -2, 12, 12}}, {"gsd_m", 0.05}};
  std::ofstream(dir / "m.json") << mission.dump();
  const testing::NookResult result = testing::RunNookIn(dir, "run --stages ortho --out out m.json", 120);
  EXPECT_EQ(result.status, 0) << result.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "ortho" / "dom.tif")) << result.output;
  int facades = 0;
  for (const auto& entry : fs::directory_iterator(dir / "out" / "ortho")) {
    facades += entry.path().filename().string().rfind("facade_", 0) == 0 && entry.path().extension() == ".png";
  }
  EXPECT_GE(facades, 4) << result.output;
}

}  // namespace
}  // namespace nook
