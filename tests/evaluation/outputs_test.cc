// The files of an evaluation: coverage.json keys, triangles.csv rows, a PLY that parses, a
// self-contained report.html, and `compare` tables.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"
#include "evaluation/compare.h"
#include "evaluation/evaluate.h"
#include "evaluation/raster.h"
#include "tests/evaluation/synthetic_scenes.h"
#include "tests/test_support.h"

namespace nook::evaluation {
namespace {

namespace fs = std::filesystem;

struct Evaluated {
  Mesh mesh = testing::MakeFacade(1.0);
  Plan plan = testing::MakeFacadePlan(testing::SmallCamera(), 10, {4, 8, 12, 16}, testing::Range(5, 35, 3), 0.1);
  Evaluation evaluation;
  Evaluated() {
    EvaluateOptions options;
    options.show_progress = false;
    evaluation = EvaluatePlan(plan, mesh, {}, options);
  }
};

TEST(Outputs, CoverageJsonHasTheStableKeys) {
  const Evaluated e;
  const nlohmann::ordered_json j = CoverageJson(e.plan, e.mesh, e.evaluation);
  EXPECT_EQ(j["schema"], "nook.coverage");
  for (const char* key : {"fraction", "target_area_m2", "covered_area_m2"}) EXPECT_TRUE(j["coverage"][key].is_number()) << key;
  EXPECT_TRUE(j["gsd_m"]["p50"].is_number());
  EXPECT_TRUE(j["gsd_m"]["p95"].is_number());
  EXPECT_TRUE(j["views"]["p50"].is_number());
  EXPECT_TRUE(j["objects"].is_array());
  EXPECT_EQ(j["target"]["mode"], "all");
  EXPECT_EQ(j["plan"]["photos"], 44);
  EXPECT_DOUBLE_EQ(j["coverage"]["fraction"].get<double>(), 0.94);
}

TEST(Outputs, FilesAreWrittenAndParse) {
  const Evaluated e;
  const fs::path dir = testing::MakeTempDir("outputs");
  WriteEvaluation(e.plan, e.mesh, e.evaluation, dir);
  for (const char* name : {"coverage.json", "triangles.csv", "coverage.ply", "report.html"}) {
    EXPECT_TRUE(fs::exists(dir / name)) << name;
  }
  const std::string csv = ReadFile(dir / "triangles.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), e.mesh.NumTriangles() + 1);
  EXPECT_EQ(csv.rfind("triangle,group,material,area_m2", 0), 0u);

  // PLY: the header announces what the binary body holds, byte for byte.
  const std::string ply = ReadFile(dir / "coverage.ply");
  const size_t end = ply.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  EXPECT_NE(ply.find("element face " + std::to_string(e.mesh.NumTriangles())), std::string::npos);
  const size_t face_bytes = 1 + 12 + 3 + 4 + 4 + 4 + 1 + 1 + 1 + 4;
  EXPECT_EQ(ply.size() - end - 11, e.mesh.positions.size() * 12 + e.mesh.triangles.size() * face_bytes);

  // report.html: offline (no fetched URL), pictures and histograms inline.
  const std::string html = ReadFile(dir / "report.html");
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
  EXPECT_EQ(html.find("url(http"), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  EXPECT_GE(std::count(html.begin(), html.end(), '<') , 100);
}

TEST(Outputs, PngEncoderWritesAValidSignatureAndSize) {
  RgbImage image;
  image.width = 3;
  image.height = 2;
  image.rgb.assign(18, 200);
  const std::string png = EncodePng(image);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  EXPECT_EQ(Base64("abcd"), "YWJjZA==");
}

TEST(Compare, TablesListEveryEntry) {
  const Evaluated e;
  const fs::path root = testing::MakeTempDir("compare");
  WriteEvaluation(e.plan, e.mesh, e.evaluation, root / "nook");
  Plan baseline = e.plan;
  baseline.generator = "orbit";
  baseline.strips.resize(2);
  baseline.stats["path_length_m"] = 321.5;
  CreateDirectories(root / "orbit");
  WritePlan(baseline, root / "orbit" / "plan.json");
  std::vector<CompareEntry> entries = {LoadCompareEntry(root / "nook"), LoadCompareEntry(root / "orbit")};
  const std::string markdown = CompareMarkdown(entries);
  EXPECT_NE(markdown.find("| nook | test |"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("| orbit | orbit | 22 | 2 | 321.5 |"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("94.00"), std::string::npos) << markdown;
  const nlohmann::ordered_json j = CompareJson(entries);
  EXPECT_EQ(j["entries"].size(), 2u);
  EXPECT_TRUE(j["entries"][1]["coverage_fraction"].is_null());
  EXPECT_NE(CompareHtml(entries).find("<table>"), std::string::npos);
  EXPECT_THROW(LoadCompareEntry(root / "missing"), InputError);
}

}  // namespace
}  // namespace nook::evaluation
