// `nook run` end to end on three real models of ../shared/data (missions in tests/missions/):
// every deliverable exists and parses, checked with the tools users have (ogrinfo, gdalinfo,
// unzip, colmap) where they are installed.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/file_util.h"
#include "core/plan.h"
#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

bool HaveTool(const std::string& tool) {
  std::string output;
  return testing::RunCommand("command -v " + tool, &output) == 0;
}

class RealModelRunTest : public ::testing::TestWithParam<std::string> {};

TEST_P(RealModelRunTest, EveryDeliverableExistsAndParses) {
  NOOK_REQUIRE_SHARED_DATA();
  const fs::path mission = testing::AssetsDir().parent_path() / "tests" / "missions" / (GetParam() + ".json");
  const fs::path out = testing::MakeTempDir("run_" + GetParam());
  std::string output;
  ASSERT_EQ(testing::RunCommand(testing::NookBinary().string() + " run " + mission.string() + " --out " + out.string() +
                                    " --quiet", &output), 0) << output;

  // plan.json: the schema reads back, with strips, viewpoints and a path from and back to take-off.
  const Plan plan = ReadPlan(out / "plan" / "plan.json");
  EXPECT_GT(plan.NumViewpoints(), 10);
  ASSERT_GT(plan.path.size(), 2u);
  EXPECT_LT((plan.path.front().position_m - plan.path.back().position_m).norm(), 1e-6);
  EXPECT_GT(plan.stats.value("length_m", 0.0), 0.0);

  // Flight-controller exports.
  const json qgc = json::parse(ReadFile(out / "plan" / "mission.plan"));
  EXPECT_EQ(qgc.at("fileType"), "Plan");
  EXPECT_GT(qgc.at("mission").at("items").size(), plan.path.size() / 2);
  std::ifstream wpl(out / "plan" / "mission.waypoints");
  std::string line;
  std::getline(wpl, line);
  EXPECT_EQ(line, "QGC WPL 110");
  std::ifstream litchi(out / "plan" / "litchi.csv");
  std::getline(litchi, line);
  EXPECT_EQ(std::count(line.begin(), line.end(), ',') + 1, 46) << line;  // formats.md's field list
  if (HaveTool("unzip")) {
    ASSERT_EQ(testing::RunCommand("unzip -l " + (out / "plan" / "mission.kmz").string(), &output), 0) << output;
    EXPECT_NE(output.find("wpmz/template.kml"), std::string::npos);
    EXPECT_NE(output.find("wpmz/waylines.wpml"), std::string::npos);
  }
  if (HaveTool("ogrinfo")) {
    for (const char* vector : {"path.kml", "path.geojson"}) {
      ASSERT_EQ(testing::RunCommand("ogrinfo -ro -al -so " + (out / "plan" / vector).string(), &output), 0) << output;
      EXPECT_NE(output.find("Feature Count: "), std::string::npos) << vector;
    }
  }

  // Rendered image set and its COLMAP model.
  int images = 0;
  for (const auto& entry : fs::directory_iterator(out / "render" / "images")) images += entry.path().extension() == ".jpg";
  EXPECT_EQ(images, plan.NumViewpoints());
  if (HaveTool("colmap")) {
    const fs::path binary = out / "colmap_bin";
    fs::create_directories(binary);
    EXPECT_EQ(testing::RunCommand("colmap model_converter --input_path " + (out / "render" / "colmap").string() +
                                      " --output_path " + binary.string() + " --output_type BIN", &output), 0)
        << output;
  }

  // Coverage.
  const json coverage = json::parse(ReadFile(out / "evaluation" / "coverage.json"));
  const double fraction = coverage.at("coverage").at("fraction").get<double>();
  EXPECT_GT(fraction, 0.2);
  EXPECT_LE(fraction, 1.0);
  EXPECT_TRUE(fs::exists(out / "evaluation" / "report.html"));

  // The DOM: a GeoTIFF GDAL reads, in the mission's CRS.
  if (HaveTool("gdalinfo")) {
    ASSERT_EQ(testing::RunCommand("gdalinfo " + (out / "ortho" / "dom.tif").string(), &output), 0) << output;
    EXPECT_NE(output.find("Size is "), std::string::npos);
    EXPECT_NE(output.find("Pixel Size = "), std::string::npos);
  }
  EXPECT_TRUE(fs::exists(out / "index.html"));

  // A second run with nothing changed skips every stage but the report.
  ASSERT_EQ(testing::RunCommand(testing::NookBinary().string() + " run " + mission.string() + " --out " + out.string(),
                                &output), 0) << output;
  EXPECT_NE(output.find("plan       skipped"), std::string::npos) << output;
  EXPECT_NE(output.find("ortho      skipped"), std::string::npos) << output;
}

INSTANTIATE_TEST_SUITE_P(SharedData, RealModelRunTest,
                         ::testing::Values("old_town_house_lod3", "textured_buildings", "harbour_block_lod2"));

}  // namespace
}  // namespace nook
