// Outputs that can be trusted (issue #18): `nook run` stage stamps (apps/pipeline.cc,
// out/.nook/<stage>.stamp) record each output's size and hash, so a truncated or edited output runs
// its stage again instead of being kept as "inputs unchanged"; the KMZ is reproducible.
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "tests/reliability/hostile.h"

namespace nook {
namespace {
namespace fs = std::filesystem;

TEST(StaleOutputsTest, TruncatedOutputRunsItsStageAgain) {
  const fs::path dir = testing::MakeTempDir("stale_outputs");
  testing::WriteBox(dir / "box.obj");
  std::ofstream(dir / "m.json") << testing::BoxMission().dump();
  const std::string run = "run --stages plan,evaluate --out out m.json";
  testing::NookResult first = testing::RunNookIn(dir, run, 60);
  ASSERT_EQ(first.status, 0) << first.output;
  const fs::path coverage = dir / "out" / "evaluation" / "coverage.json";
  const auto full_size = fs::file_size(coverage);
  ASSERT_GT(full_size, 100u);

  testing::NookResult again = testing::RunNookIn(dir, run, 60);
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("stage plan: inputs unchanged, skipped"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("stage evaluate: inputs unchanged, skipped"), std::string::npos) << again.output;

  fs::resize_file(coverage, 100);  // a kill or a full disk
  testing::NookResult repaired = testing::RunNookIn(dir, run, 60);
  ASSERT_EQ(repaired.status, 0) << repaired.output;
  EXPECT_NE(repaired.output.find("stage plan: inputs unchanged, skipped"), std::string::npos) << repaired.output;
  EXPECT_NE(repaired.output.find("coverage.json changed since its stage wrote it; written again"), std::string::npos)
      << repaired.output;
  EXPECT_NE(repaired.output.find("stage evaluate done"), std::string::npos) << repaired.output;
  EXPECT_EQ(fs::file_size(coverage), full_size);
}

// A SIGKILL during ortho leaves its hidden staging rasters behind (tens of MB): the next run in
// that folder removes those of dead processes and leaves a live writer's alone.
TEST(StaleOutputsTest, StagingFilesOfAKilledRunAreRemovedByTheNext) {
  const fs::path dir = testing::MakeTempDir("stale_staging");
  testing::WriteBox(dir / "box.obj");
  std::ofstream(dir / "m.json") << testing::BoxMission().dump();
  fs::create_directories(dir / "ortho");
  // 4194305 is above the largest pid Linux hands out (2^22): never a running process.
  const fs::path dead_raw = dir / "ortho" / ".dom.raw4194305.tif";
  const fs::path dead_tmp = dir / "ortho" / ".dom.json.tmp4194305";
  const fs::path live = dir / "ortho" / (".dom.stage" + std::to_string(getpid()) + ".tif");
  const fs::path unrelated = dir / "ortho" / ".notes";
  for (const fs::path& p : {dead_raw, dead_tmp, live, unrelated}) std::ofstream(p) << "partial";
  const testing::NookResult result = testing::RunNookIn(dir, "ortho m.json --view dom --gsd 0.05 --out ortho", 60);
  ASSERT_EQ(result.status, 0) << result.output;
  EXPECT_FALSE(fs::exists(dead_raw));
  EXPECT_FALSE(fs::exists(dead_tmp));
  EXPECT_TRUE(fs::exists(live));  // this test's own process is alive
  EXPECT_TRUE(fs::exists(unrelated));
  EXPECT_TRUE(fs::exists(dir / "ortho" / "dom.tif"));
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(StaleOutputsTest, KmzIsReproducibleWithSourceDateEpoch) {
  const fs::path dir = testing::MakeTempDir("reproducible_kmz");
  testing::WriteBox(dir / "box.obj");
  nlohmann::json mission = testing::BoxMission();
  mission["proxy"]["crs"] = "EPSG:32650";
  mission["proxy"]["offset_m"] = {500000, 4000000, 0};
  std::ofstream(dir / "m.json") << mission.dump();
  auto plan = [&](const std::string& out) {
    const testing::NookResult result = testing::RunNookIn(dir, "plan -q --out " + out + " m.json", 60);
    EXPECT_EQ(result.status, 0) << result.output;
    return ReadBytes(dir / out / "mission.kmz");
  };
  setenv("SOURCE_DATE_EPOCH", "1700000000", 1);
  const std::string first = plan("a");
  std::this_thread::sleep_for(std::chrono::milliseconds(2100));  // ZIP times have 2 s steps
  const std::string second = plan("b");
  setenv("SOURCE_DATE_EPOCH", "1600000000", 1);
  const std::string other = plan("c");
  unsetenv("SOURCE_DATE_EPOCH");
  ASSERT_GT(first.size(), 1000u);
  EXPECT_EQ(first, second) << "the same plan and SOURCE_DATE_EPOCH must give the same KMZ bytes";
  EXPECT_NE(first, other) << "SOURCE_DATE_EPOCH is recorded (createTime, entry times)";
  EXPECT_NE(first.find("wpmz/template.kml"), std::string::npos);
}

}  // namespace
}  // namespace nook
