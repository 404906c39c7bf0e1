// `nook plan MISSION.json --out DIR` end to end: plan.json written, readable, byte-identical on a
// second run; a bad object fails with exit code 1 and a message naming objects[i].
#include <gtest/gtest.h>

#include <fstream>

#include "core/file_util.h"
#include "core/plan.h"
#include "tests/planner/planner_test_util.h"

namespace nook {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

fs::path WriteMissionFile(const fs::path& dir, const json& objects) {
  Mesh mesh = testing::EmptyMesh();
  testing::AddPrism(&mesh, {{0, 0}, {40, 0}, {40, 10}, {0, 10}}, 0, 20);
  WriteObj(mesh, dir / "proxy.obj");
  const json mission = {{"proxy", {{"path", "proxy.obj"}}},
                        {"camera", {{"preset", "dji_p4rtk"}}},
                        {"requirements", {{"gsd_m", 0.005}}},
                        {"objects", objects}};
  std::ofstream(dir / "mission.json") << mission.dump(2);
  return dir / "mission.json";
}

TEST(PlanCommand, WritesADeterministicPlanJson) {
  const fs::path nook = testing::NookBinary();
  if (nook.empty() || !fs::exists(nook)) GTEST_SKIP() << "nook binary not built";
  const fs::path dir = testing::MakeTempDir("plan_command");
  const fs::path mission = WriteMissionFile(
      dir, json::array({{{"type", "body"},
                         {"footprint_m", {{0, 0}, {40, 0}, {40, 10}, {0, 10}}},
                         {"z_min_m", 0},
                         {"z_max_m", 20},
                         {"top", true}}}));
  std::string output;
  ASSERT_EQ(testing::RunCommand(nook.string() + " plan " + mission.string() + " --out " + (dir / "a").string(), &output), 0)
      << output;
  EXPECT_NE(output.find("strips"), std::string::npos) << output;
  EXPECT_NE(output.find("stand-off d = 18.240 m"), std::string::npos) << output;
  ASSERT_EQ(testing::RunCommand(nook.string() + " plan " + mission.string() + " --out " + (dir / "b").string(), &output), 0)
      << output;
  EXPECT_EQ(ReadFile(dir / "a" / "plan.json"), ReadFile(dir / "b" / "plan.json"));
  const Plan plan = ReadPlan(dir / "a" / "plan.json");
  EXPECT_GT(plan.NumViewpoints(), 0);
  EXPECT_EQ(plan.mission_file, fs::absolute(mission).lexically_normal());
}

TEST(PlanCommand, BadObjectFailsNamingIt) {
  const fs::path nook = testing::NookBinary();
  if (nook.empty() || !fs::exists(nook)) GTEST_SKIP() << "nook binary not built";
  const fs::path dir = testing::MakeTempDir("plan_command_bad");
  const fs::path mission = WriteMissionFile(
      dir, json::array({{{"type", "point"}, {"ray", {{"from_m", {20, -30, 5}}, {"dir", {0, -1, 0}}}}}}));
  std::string output;
  EXPECT_EQ(testing::RunCommand(nook.string() + " plan " + mission.string() + " --out " + (dir / "a").string(), &output), 1);
  EXPECT_NE(output.find("objects[0].ray"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(dir / "a" / "plan.json"));
}

}  // namespace
}  // namespace nook
