// End-to-end tests of the `nook` binary: exit codes, messages, and `nook info` on every real mesh.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;

int Nook(const std::string& arguments, std::string* output) {
  return testing::RunCommand(testing::NookBinary().string() + " " + arguments, output);
}

// Triangles an OBJ file describes, counted independently of assimp: a face of n corners is n-2.
int CountObjTriangles(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  int triangles = 0;
  while (std::getline(in, line)) {
    if (line.size() < 2 || line[0] != 'f' || (line[1] != ' ' && line[1] != '\t')) continue;
    std::istringstream corners(line.substr(2));
    std::string corner;
    int count = 0;
    while (corners >> corner) ++count;
    triangles += std::max(0, count - 2);
  }
  return triangles;
}

int InfoTriangles(const std::string& output) {
  std::smatch match;
  if (!std::regex_search(output, match, std::regex("triangles: (\\d+)"))) return -1;
  return std::stoi(match[1]);
}

TEST(CliTest, HelpVersionAndUnknownCommand) {
  std::string output;
  EXPECT_EQ(Nook("help", &output), 0);
  for (const char* command : {"validate", "info", "asset", "version"}) {
    EXPECT_NE(output.find(command), std::string::npos) << command << " missing from help";
  }
  EXPECT_EQ(Nook("version", &output), 0);
  EXPECT_NE(output.find("nook 0."), std::string::npos);
  EXPECT_EQ(Nook("fly-me-to-the-moon", &output), 2);
  EXPECT_NE(output.find("unknown command \"fly-me-to-the-moon\""), std::string::npos);
  EXPECT_EQ(Nook("info --help", &output), 0);
  EXPECT_NE(output.find("--up"), std::string::npos);
  EXPECT_NE(Nook("info", &output), 0);  // missing argument
}

TEST(CliTest, ValidateReportsThePathOfTheBadField) {
  const fs::path dir = testing::MakeTempDir("cli_validate");
  std::ofstream(dir / "box.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  std::ofstream(dir / "good.json") << R"({"proxy": {"path": "box.obj"}, "camera": {"preset": "dji_p4rtk"},
      "requirements": {"gsd_m": 0.005}, "objects": [{"type": "auto"}]})";
  std::ofstream(dir / "bad.json") << R"({"proxy": {"path": "box.obj"}, "camera": {"preset": "dji_p4rtk"},
      "requirements": {"gsd_m": 0.005}, "objects": [{"type": "auto"},
      {"type": "body", "footprint_m": [[0,0],[1,0],[1,1]], "z_min_m": 4, "z_max_m": 2}]})";
  std::string output;
  EXPECT_EQ(Nook("validate " + (dir / "good.json").string(), &output), 0) << output;
  EXPECT_NE(output.find("valid"), std::string::npos);
  EXPECT_EQ(Nook("validate " + (dir / "bad.json").string(), &output), 1) << output;
  EXPECT_NE(output.find("bad.json: objects[1].z_max_m = 2: must be greater than z_min_m (4)"), std::string::npos)
      << output;
  // One line, no stack trace.
  EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
}

TEST(CliTest, BundledMissionsValidate) {
  for (const char* name : {"tower", "city_wall", "courtyard"}) {
    const fs::path mission = testing::AssetsDir() / name / "mission.json";
    ASSERT_TRUE(fs::exists(mission)) << mission;
    std::string output;
    EXPECT_EQ(Nook("validate " + mission.string(), &output), 0) << output;
  }
}

TEST(CliTest, InfoCountsEveryTriangleOfEveryRealMesh) {
  NOOK_REQUIRE_SHARED_DATA();
  const fs::path data = testing::SharedDataDir();
  int checked = 0;
  for (const auto& entry : fs::recursive_directory_iterator(data)) {
    if (entry.path().extension() != ".obj") continue;
    const std::string relative = fs::relative(entry.path(), data).string();
    // The README of ../shared/data lists which models are Y-up.
    const bool y_up = relative.find("odedstein_meshes") == 0 || relative.find("ifc_buildings") == 0 ||
                      relative.find("classic_test_models/stanford-bunny") == 0 ||
                      relative.find("classic_test_models/spot") == 0;
    std::string output;
    ASSERT_EQ(Nook("info " + entry.path().string() + (y_up ? " --up y" : ""), &output), 0) << output;
    if (relative == "ifc_buildings/duplex_assimp.obj") {
      // An IFC export whose 16 openings-with-bridges polygons of 90 corners are not simple: assimp's
      // ear clipper gives up on parts of them (1275 of 26755 fan triangles). Bounded, not exact.
      EXPECT_GE(InfoTriangles(output), 0.95 * CountObjTriangles(entry.path())) << relative;
      EXPECT_LE(InfoTriangles(output), CountObjTriangles(entry.path())) << relative;
    } else {
      EXPECT_EQ(InfoTriangles(output), CountObjTriangles(entry.path())) << relative;
    }
    EXPECT_NE(output.find("textures: "), std::string::npos);
    ++checked;
  }
  EXPECT_GE(checked, 17);
  std::string output;
  ASSERT_EQ(Nook("info " + (data / "helsinki_sum_tile/tiny_test_c.ply").string(), &output), 0) << output;
  EXPECT_EQ(InfoTriangles(output), 1973);  // "element face 1973", all triangles
  ASSERT_EQ(Nook("info " + (data / "ifc_buildings/duplex.ifc").string() + " --up y", &output), 0) << output;
  EXPECT_GT(InfoTriangles(output), 1000);
}

TEST(CliTest, InfoFailsClearlyOnIfc4) {
  NOOK_REQUIRE_SHARED_DATA();
  std::string output;
  const fs::path ifc4 = testing::SharedDataDir() / "ifc_buildings/AC20-FZK-Haus.ifc";
  EXPECT_EQ(Nook("info " + ifc4.string(), &output), 1);
  EXPECT_NE(output.find("AC20-FZK-Haus.ifc: cannot read this model"), std::string::npos) << output;
}

TEST(CliTest, InfoFindsTexturesWithSpaces) {
  NOOK_REQUIRE_SHARED_DATA();
  std::string output;
  const fs::path obj = testing::SharedDataDir() / "ingolstadt_lod3/4018115/4018115.obj";
  ASSERT_EQ(Nook("info " + obj.string(), &output), 0);
  EXPECT_NE(output.find("textures: "), std::string::npos);
  EXPECT_EQ(output.find("MISSING"), std::string::npos) << output;
  EXPECT_EQ(InfoTriangles(output), 4659);
}

}  // namespace
}  // namespace nook
