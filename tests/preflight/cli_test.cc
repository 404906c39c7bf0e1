// `nook check` end to end on the bundled tower: the planner's plan passes; one waypoint moved into
// the tower by a JSON edit fails, naming that waypoint.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;

int Nook(const std::string& arguments, std::string* output) {
  return testing::RunCommand(testing::NookBinary().string() + " " + arguments, output);
}

TEST(CheckCommandTest, TowerPlanPassesAndAWaypointInsideTheTowerFails) {
  if (testing::NookBinary().empty()) GTEST_SKIP() << "NOOK_BINARY not set (run through ctest)";
  const fs::path dir = testing::MakeTempDir("check_cli");
  const fs::path mission = testing::AssetsDir() / "tower" / "mission.json";
  std::string output;
  ASSERT_EQ(Nook("plan " + mission.string() + " --out " + (dir / "plan").string(), &output), 0) << output;
  const fs::path plan_path = dir / "plan" / "plan.json";

  ASSERT_EQ(Nook("check " + plan_path.string() + " --json " + (dir / "check.json").string(), &output), 0) << output;
  EXPECT_NE(output.find("preflight: OK"), std::string::npos) << output;
  nlohmann::json report = nlohmann::json::parse(std::ifstream(dir / "check.json"));
  EXPECT_TRUE(report["ok"].get<bool>());
  EXPECT_GT(report["checked"]["waypoints"].get<int>(), 10);
  EXPECT_GT(report["checked"]["leg_samples"].get<int>(), 0);

  // Move a photo waypoint from the middle of the path to the tower's axis at 20 m: inside storey 2,
  // about 11 m from its walls (farther than the clearance), so the inside rule must catch it.
  nlohmann::json plan = nlohmann::json::parse(std::ifstream(plan_path));
  nlohmann::json& waypoints = plan["path"]["waypoints"];
  ASSERT_GT(waypoints.size(), 20u);
  size_t index = waypoints.size() / 2;
  while (index < waypoints.size() && !waypoints[index]["photo"].get<bool>()) ++index;
  ASSERT_LT(index, waypoints.size());
  const std::string viewpoint = waypoints[index]["viewpoint"].get<std::string>();
  waypoints[index]["position_m"] = {0.0, 0.0, 20.0};
  const fs::path edited = dir / "edited.json";
  std::ofstream(edited) << plan.dump(1);

  EXPECT_EQ(Nook("check " + edited.string() + " --json " + (dir / "edited_check.json").string(), &output), 1) << output;
  const std::string expected =
      "inside: sortie 1 waypoint " + std::to_string(index) + " (photo " + viewpoint + ") at (0.00, 0.00, 20.00)";
  EXPECT_NE(output.find(expected), std::string::npos) << output;
  EXPECT_NE(output.find("crossing: sortie 1 leg " + std::to_string(index - 1) + "-" + std::to_string(index)),
            std::string::npos)
      << output;
  report = nlohmann::json::parse(std::ifstream(dir / "edited_check.json"));
  EXPECT_FALSE(report["ok"].get<bool>());
  bool named = false;
  for (const auto& v : report["violations"]) {
    named = named || (v["rule"] == "inside" && v["waypoint"].get<size_t>() == index && v["viewpoint"] == viewpoint);
  }
  EXPECT_TRUE(named) << report.dump(1);
}

TEST(CheckCommandTest, MissingPlanIsAOneLineError) {
  if (testing::NookBinary().empty()) GTEST_SKIP() << "NOOK_BINARY not set (run through ctest)";
  std::string output;
  EXPECT_NE(Nook("check /nonexistent/plan.json", &output), 0);
  EXPECT_NE(output.find("nook check: error"), std::string::npos) << output;
}

}  // namespace
}  // namespace nook
