// End to end through the built `nook` binary: evaluate a plan.json on disk, shard and merge it, and
// compare the result with a thinner plan. Skipped when the binary is not built.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/file_util.h"
#include "core/obj_writer.h"
#include "core/plan.h"
#include "tests/evaluation/synthetic_scenes.h"
#include "tests/test_support.h"

namespace nook {
namespace {

namespace fs = std::filesystem;

class EvaluateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    binary_ = testing::NookBinary();
    if (binary_.empty() || !fs::exists(binary_)) GTEST_SKIP() << "nook binary not built (NOOK_BINARY)";
    dir_ = testing::MakeTempDir("evaluate_cli");
    WriteObj(testing::MakeFacade(1.0), dir_ / "facade.obj");
    Plan plan = testing::MakeFacadePlan(testing::SmallCamera(), 10, {4, 8, 12, 16}, testing::Range(5, 35, 3), 0.1);
    plan.proxy.path = dir_ / "facade.obj";
    CreateDirectories(dir_ / "full");
    WritePlan(plan, dir_ / "full" / "plan.json");
    plan.strips = {plan.strips[0], plan.strips[2]};
    CreateDirectories(dir_ / "thin");
    WritePlan(plan, dir_ / "thin" / "plan.json");
  }

  int Nook(const std::string& args, std::string* output) {
    return testing::RunCommand(binary_.string() + " " + args, output);
  }

  nlohmann::json Coverage(const fs::path& dir) { return nlohmann::json::parse(ReadFile(dir / "coverage.json")); }

  fs::path binary_, dir_;
};

TEST_F(EvaluateCli, EvaluateShardMergeAndCompare) {
  std::string output;
  const std::string full = (dir_ / "full").string(), thin = (dir_ / "thin").string();
  ASSERT_EQ(Nook("evaluate " + full + "/plan.json --out " + full + "/eval", &output), 0) << output;
  EXPECT_NE(output.find("coverage 94.00 %"), std::string::npos) << output;
  EXPECT_DOUBLE_EQ(Coverage(dir_ / "full" / "eval")["coverage"]["fraction"].get<double>(), 0.94);
  for (const char* name : {"triangles.csv", "coverage.ply", "report.html", "run.json"}) {
    EXPECT_TRUE(fs::exists(dir_ / "full" / "eval" / name)) << name;
  }
  ASSERT_EQ(Nook("evaluate " + thin + "/plan.json --out " + thin + "/eval", &output), 0) << output;
  EXPECT_LT(Coverage(dir_ / "thin" / "eval")["coverage"]["fraction"].get<double>(), 0.94);

  for (int k = 0; k < 2; ++k) {
    ASSERT_EQ(Nook("evaluate " + full + "/plan.json --out " + full + "/s" + std::to_string(k) + " --shard " +
                   std::to_string(k) + "/2", &output), 0) << output;
  }
  ASSERT_EQ(Nook("evaluate " + full + "/plan.json --out " + full + "/merged --merge " + full + "/s0 " + full + "/s1",
                 &output), 0) << output;
  EXPECT_EQ(ReadFile(dir_ / "full" / "merged" / "coverage.json"), ReadFile(dir_ / "full" / "eval" / "coverage.json"));
  EXPECT_NE(Nook("evaluate " + full + "/plan.json --out " + full + "/bad --merge " + full + "/s0", &output), 0);
  EXPECT_NE(output.find("cover"), std::string::npos) << output;
  EXPECT_EQ(Nook("evaluate " + full + "/plan.json --out " + full + "/bad --shard 2/2", &output), 1) << output;

  ASSERT_EQ(Nook("compare " + full + "/eval " + thin + "/eval " + thin + " --out " + (dir_ / "cmp").string(), &output), 0)
      << output;
  EXPECT_NE(output.find("| " + full + "/eval | test | 44 | 4 |"), std::string::npos) << output;
  EXPECT_NE(output.find("94.00"), std::string::npos) << output;
  for (const char* name : {"compare.json", "compare.md", "compare.html"}) EXPECT_TRUE(fs::exists(dir_ / "cmp" / name));
}

}  // namespace
}  // namespace nook
