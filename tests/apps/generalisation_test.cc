// The generalisation suite, reduced for CI (the full 40 instances are a benchmark:
// bench/generalisation_suite.sh, docs/generalisation.md): one instance of each family of
// `nook asset suite` (seed 1), five of them on sloping ground, each planned with `auto` and
// with its hand-written objects through the CLI. Every plan must pass `nook check`, the
// independent preflight (clearance, crossings, inside, AGL, battery), which shares no code with
// the planner's safety rules, and cover 95 % of its target at the GSD (`nook evaluate`); what gap
// filling shows unreachable (plan.json stats.gap_filling) is printed beside it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/file_util.h"
#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;

class Generalisation : public ::testing::TestWithParam<std::string> {
 protected:
  static void SetUpTestSuite() {
    suite_ = new fs::path(testing::MakeTempDir("suite"));
    std::string output;
    ASSERT_EQ(testing::RunCommand(testing::NookBinary().string() + " asset suite --count 18 --seed 1 --out " +
                                      suite_->string(), &output),
              0)
        << output;
  }
  static void TearDownTestSuite() { delete suite_; }
  static fs::path* suite_;
};
fs::path* Generalisation::suite_ = nullptr;

TEST_P(Generalisation, PlansCoverAndPassThePreflight) {
  const fs::path dir = *suite_ / GetParam();
  ASSERT_TRUE(fs::exists(dir / "model.obj")) << dir;
  const std::string nook = testing::NookBinary().string();
  for (const std::string kind : {"auto", "objects"}) {
    SCOPED_TRACE(GetParam() + " " + kind);
    const fs::path plan = dir / ("plan_" + kind), eval = dir / ("eval_" + kind);
    std::string output;
    ASSERT_EQ(testing::RunCommand(nook + " plan " + (dir / ("mission_" + kind + ".json")).string() + " --out " +
                                      plan.string() + " -q", &output),
              0)
        << output;
    ASSERT_EQ(testing::RunCommand(nook + " check " + (plan / "plan.json").string(), &output), 0) << output;
    ASSERT_EQ(testing::RunCommand(nook + " evaluate " + (plan / "plan.json").string() + " --out " + eval.string() + " -q",
                                  &output),
              0)
        << output;
    const nlohmann::json coverage = nlohmann::json::parse(ReadFile(eval / "coverage.json"));
    const double fraction = coverage["coverage"]["fraction"].get<double>();
    std::printf("%s %s: coverage %.2f %% of %.0f m2\n", GetParam().c_str(), kind.c_str(), 100 * fraction,
                coverage["coverage"]["target_area_m2"].get<double>());
    const nlohmann::json plan_json = nlohmann::json::parse(ReadFile(plan / "plan.json"));
    double unreachable = 0;
    for (const auto& [reason, area] : plan_json["stats"]["gap_filling"]["unreachable_area_m2_by_reason"].items()) {
      unreachable += area.get<double>();
    }
    const double target = coverage["coverage"]["target_area_m2"].get<double>();
    const double covered = coverage["coverage"]["covered_area_m2"].get<double>();
    std::printf("  unreachable %.1f m2: %.2f %% of the reachable target\n", unreachable,
                100 * covered / (target - unreachable));
    EXPECT_GE(fraction, 0.95);
    EXPECT_GT(coverage["coverage"]["target_area_m2"].get<double>(), 100.0);
  }
}

INSTANTIATE_TEST_SUITE_P(OneOfEachFamily, Generalisation,
                         ::testing::Values("00_tiered_tower", "10_gabled_house", "02_domed_drum", "12_bell_tower",
                                           "04_stepped_terrace", "14_gate_wall", "06_hipped_house",
                                           "16_open_belfry", "08_arcaded_courtyard",
                                           // On a slope: the ground runs through the wings and
                                           // buries the feet of the court's walls.
                                           "17_arcaded_courtyard"));

}  // namespace
}  // namespace nook
