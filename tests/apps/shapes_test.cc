// Shapes the bundled assets do not have, through the CLI as a user runs them (`nook plan`, then
// `nook evaluate`; issue #13's cases).
//
// Proxies of few, large triangles (LoD1/LoD2 walls and roofs, ground slabs): coverage is measured
// on surface elements, so a triangle larger than a photo is covered as far as the photos reach.
//   - a 120 x 80 m ground of 2 triangles mapped by a horizontal `plane` object: >= 95 %;
//   - `auto` on a building standing on that ground: the ground is terrain (context, not target),
//     and the building is covered;
//   - a `point` on a 60 x 20 m wall of 2 triangles: its target is the wall around the point, not
//     "no target triangles", and its photos cover it.
// Horizontal surfaces at several levels (`auto`): every level gets its own nadir strips, d above
// it, so terraces and eave tops are seen at the GSD, not from above the highest roof:
//   - a three-storey stepped terrace and a three-tier tower with eave slabs: every level's top
//     >= 95 % covered, nadir strips at >= 3 altitudes.
// What gap filling cannot reach it says, per patch and why: the walls of a 2 m slot between two
// buildings (clearance 3 m).
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/file_util.h"
#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

// An OBJ of the 120 x 80 m ground (2 triangles) and, optionally, a closed 20 x 12 x 10 m box
// building on it (2 triangles per face).
void WriteScene(const fs::path& file, bool building, double wall_length_m = 0) {
  std::ofstream out(file);
  out << "v 0 0 0\nv 120 0 0\nv 120 80 0\nv 0 80 0\nf 1 2 3\nf 1 3 4\n";
  if (building) {
    const double x0 = 50, x1 = 70, y0 = 34, y1 = 46, z1 = 10;
    out << "v " << x0 << " " << y0 << " 0\nv " << x1 << " " << y0 << " 0\nv " << x1 << " " << y1 << " 0\nv " << x0
        << " " << y1 << " 0\n";
    out << "v " << x0 << " " << y0 << " " << z1 << "\nv " << x1 << " " << y0 << " " << z1 << "\nv " << x1 << " " << y1
        << " " << z1 << "\nv " << x0 << " " << y1 << " " << z1 << "\n";
    // Vertices 5..12: bottom 5-8, top 9-12, faces outward.
    out << "f 5 6 10\nf 5 10 9\nf 6 7 11\nf 6 11 10\nf 7 8 12\nf 7 12 11\nf 8 5 9\nf 8 9 12\nf 9 10 11\nf 9 11 12\n";
  }
  if (wall_length_m > 0) {  // a free-standing wall x in [30, 30 + L], at y = 60, 20 m high, facing -Y
    const double x0 = 30, x1 = 30 + wall_length_m;
    out << "v " << x0 << " 60 0\nv " << x1 << " 60 0\nv " << x1 << " 60 20\nv " << x0 << " 60 20\n";
    const int b = building ? 13 : 5;
    out << "f " << b << " " << b + 1 << " " << b + 2 << "\nf " << b << " " << b + 2 << " " << b + 3 << "\n";
    // The back, facing +Y, 0.5 m behind.
    out << "v " << x0 << " 60.5 0\nv " << x1 << " 60.5 0\nv " << x1 << " 60.5 20\nv " << x0 << " 60.5 20\n";
    out << "f " << b + 4 << " " << b + 6 << " " << b + 5 << "\nf " << b + 4 << " " << b + 7 << " " << b + 6 << "\n";
  }
}

json Mission(const json& objects) {
  return {{"proxy", {{"path", "scene.obj"}}},
          {"camera", {{"preset", "dji_p4rtk"}}},
          {"requirements", {{"gsd_m", 0.01}, {"min_clearance_m", 3.0}}},
          {"flight", {{"battery_minutes", 30}, {"takeoff_m", {5, 5, 0}}}},
          {"objects", objects}};
}

// Plans and evaluates; returns coverage.json.
json PlanAndEvaluate(const std::string& name, bool building, double wall_m, const json& objects) {
  const fs::path dir = testing::MakeTempDir(name);
  WriteScene(dir / "scene.obj", building, wall_m);
  WriteFileAtomically(dir / "mission.json", Mission(objects).dump(1));
  std::string output;
  const std::string nook = testing::NookBinary().string();
  EXPECT_EQ(testing::RunCommand(nook + " plan " + (dir / "mission.json").string() + " --out " + (dir / "plan").string(), &output), 0)
      << output;
  EXPECT_EQ(testing::RunCommand(nook + " evaluate " + (dir / "plan" / "plan.json").string() + " --out " + (dir / "eval").string(),
                                &output),
            0)
      << output;
  std::printf("%s: %s", name.c_str(), output.c_str());
  return json::parse(ReadFile(dir / "eval" / "coverage.json"));
}

TEST(LargeTriangles, HorizontalPlaneOverTwoGroundTrianglesIsCovered) {
  const json coverage = PlanAndEvaluate(
      "ground_plane", false, 0, json::array({{{"type", "plane"}, {"polygon_m", {{0, 0, 0}, {120, 0, 0}, {120, 80, 0}, {0, 80, 0}}}}}));
  EXPECT_NEAR(coverage["coverage"]["target_area_m2"].get<double>(), 9600.0, 1e-6);
  EXPECT_GE(coverage["coverage"]["fraction"].get<double>(), 0.95);
}

TEST(LargeTriangles, AutoTargetsTheBuildingNotTheGround) {
  const json coverage = PlanAndEvaluate("auto_on_slab", true, 0, json::array({{{"type", "auto"}}}));
  // The ground (9,600 m2) is terrain; the building's 4 walls and roof (640 + 240 m2) are the target.
  EXPECT_NEAR(coverage["target"]["terrain"]["area_m2"].get<double>(), 9600.0, 1e-6);
  EXPECT_NEAR(coverage["coverage"]["target_area_m2"].get<double>(), 2 * (20 + 12) * 10 + 20 * 12, 1.0);
  EXPECT_GE(coverage["coverage"]["fraction"].get<double>(), 0.9);
}

TEST(LargeTriangles, PointOnALargeWallTargetsTheSurfaceAroundIt) {
  const json coverage =
      PlanAndEvaluate("point_on_wall", false, 60, json::array({{{"type", "point"}, {"at_m", {60, 60, 10}}}}));
  const json& object = coverage["objects"][0];
  const double area = object["target_area_m2"].get<double>();
  // The wall's two triangles are 600 m2 each; the point's target is the part within a quarter of
  // the footprint's short side (~36 m at 1 cm: ~9 m) of where its photos aim: a disc, not the wall.
  EXPECT_GT(area, 50.0);
  EXPECT_LT(area, 600.0);
  EXPECT_GE(object["target_triangles"].get<int>(), 1);
  EXPECT_GE(coverage["coverage"]["fraction"].get<double>(), 0.9);
  for (const auto& warning : coverage["warnings"]) EXPECT_EQ(warning.get<std::string>().find("no target"), std::string::npos);
}

// A closed box as an OBJ group (outward faces), vertices appended after `*vertices` ones.
void Box(std::ostream& out, int* vertices, double x0, double x1, double y0, double y1, double z0, double z1,
         const std::string& group) {
  for (double z : {z0, z1}) {
    out << "v " << x0 << " " << y0 << " " << z << "\nv " << x1 << " " << y0 << " " << z << "\nv " << x1 << " " << y1
        << " " << z << "\nv " << x0 << " " << y1 << " " << z << "\n";
  }
  const int b = *vertices + 1;
  out << "g " << group << "\n";
  const int faces[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                            {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  for (const auto& f : faces) out << "f " << b + f[0] << " " << b + f[1] << " " << b + f[2] << "\n";
  *vertices += 8;
}

struct Box3 {
  double x0, x1, y0, y1, z0, z1;
  std::string group;
};

// Plans `auto` at 5 mm on a ground slab with the boxes; returns the covered share of the up-facing
// target area per group and the distinct altitudes of the nadir ("top") strips.
void PlanLevels(const std::string& name, const std::vector<Box3>& boxes, std::map<std::string, double>* up_covered,
                std::set<long>* top_altitudes_cm, json* plan_out = nullptr) {
  const fs::path dir = testing::MakeTempDir(name);
  {
    std::ofstream out(dir / "scene.obj");
    out << "v -60 -60 0\nv 80 -60 0\nv 80 70 0\nv -60 70 0\ng ground\nf 1 2 3\nf 1 3 4\n";
    int vertices = 4;
    for (const Box3& b : boxes) Box(out, &vertices, b.x0, b.x1, b.y0, b.y1, b.z0, b.z1, b.group);
  }
  json mission = Mission(json::array({{{"type", "auto"}}}));
  mission["requirements"]["gsd_m"] = 0.005;
  mission["flight"]["takeoff_m"] = {-40, -40, 0};
  WriteFileAtomically(dir / "mission.json", mission.dump(1));
  std::string output;
  const std::string nook = testing::NookBinary().string();
  ASSERT_EQ(testing::RunCommand(nook + " plan " + (dir / "mission.json").string() + " --out " + (dir / "plan").string(), &output), 0)
      << output;
  ASSERT_EQ(testing::RunCommand(nook + " evaluate " + (dir / "plan" / "plan.json").string() + " --out " + (dir / "eval").string(),
                                &output),
            0)
      << output;
  const json plan = json::parse(ReadFile(dir / "plan" / "plan.json"));
  if (plan_out != nullptr) *plan_out = plan;
  for (const json& strip : plan["strips"]) {
    if (strip["kind"] != "top") continue;
    for (const json& v : strip["viewpoints"]) top_altitudes_cm->insert(std::lround(100 * v["position_m"][2].get<double>()));
  }
  // triangles.csv: area, normal, target, exposed and covered shares per triangle.
  std::istringstream csv(ReadFile(dir / "eval" / "triangles.csv"));
  std::string line;
  std::getline(csv, line);
  std::map<std::string, std::pair<double, double>> areas;  // group -> (target, covered)
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::string field;
    std::istringstream row(line);
    while (std::getline(row, field, ',')) f.push_back(field);
    ASSERT_EQ(f.size(), 24u) << line;
    const std::string group = f[1].substr(1, f[1].size() - 2);
    if (f[10] != "1" || std::stod(f[9]) < 0.9) continue;  // target, facing up
    areas[group].first += std::stod(f[3]) * std::stod(f[22]);
    areas[group].second += std::stod(f[3]) * std::stod(f[23]);
  }
  for (const auto& [group, a] : areas) (*up_covered)[group] = a.first > 0 ? a.second / a.first : 0.0;
  std::printf("%s: %d photos, top strips at %zu altitudes\n", name.c_str(), plan["stats"]["photos"].get<int>(),
              top_altitudes_cm->size());
}

TEST(Levels, SteppedTerraceGetsStripsAboveEveryLevel) {
  std::map<std::string, double> covered;
  std::set<long> altitudes;
  PlanLevels("terrace", {{0, 30, 0, 20, 0, 4, "storey1"}, {0, 30, 6, 20, 4, 8, "storey2"}, {0, 30, 12, 20, 8, 12, "storey3"}},
             &covered, &altitudes);
  for (const char* storey : {"storey1", "storey2", "storey3"}) {
    ASSERT_TRUE(covered.count(storey)) << storey;
    EXPECT_GE(covered[storey], 0.95) << storey << " top";
  }
  EXPECT_GE(altitudes.size(), 3u);
}

TEST(Levels, TieredTowerGetsStripsAboveEveryEave) {
  std::map<std::string, double> covered;
  std::set<long> altitudes;
  PlanLevels("tiers",
             {{-8, 8, -8, 8, 0, 8, "tier1"}, {-10, 10, -10, 10, 8, 8.5, "eave1"}, {-6, 6, -6, 6, 8.5, 16, "tier2"},
              {-8, 8, -8, 8, 16, 16.5, "eave2"}, {-4, 4, -4, 4, 16.5, 24, "tier3"}, {-5.5, 5.5, -5.5, 5.5, 24, 24.5, "roof"}},
             &covered, &altitudes);
  for (const char* level : {"eave1", "eave2", "roof"}) {
    ASSERT_TRUE(covered.count(level)) << level;
    EXPECT_GE(covered[level], 0.95) << level << " top";
  }
  EXPECT_GE(altitudes.size(), 3u);
}

TEST(GapFilling, ReportsTheSlotItCannotReachAndWhy) {
  std::map<std::string, double> covered;
  std::set<long> altitudes;
  json plan;
  PlanLevels("slot", {{0, 20, 0, 10, 0, 10, "north_block"}, {0, 20, 12, 22, 0, 10, "south_block"}}, &covered, &altitudes,
             &plan);
  const json& gap = plan["stats"]["gap_filling"];
  double unreachable = 0;
  for (const auto& [reason, area] : gap["unreachable_area_m2_by_reason"].items()) {
    EXPECT_TRUE(reason == "not_open" || reason == "inside_clearance" || reason == "occluded") << reason;
    unreachable += area.get<double>();
  }
  // The slot's two walls are 2 x 200 m2. A camera above the slot sees their upper parts within
  // the incidence limit; the lower halves (2 x 100 m2) gap filling finds beyond reach.
  EXPECT_GT(unreachable, 150.0) << gap.dump();
  EXPECT_LT(unreachable, 500.0) << gap.dump();
  ASSERT_FALSE(gap["unreachable_patches"].empty());
  const json& largest = gap["unreachable_patches"][0];
  const double y = largest["aim_m"][1].get<double>();
  EXPECT_TRUE(y > 9.9 && y < 12.1) << largest.dump();  // in the slot
}

}  // namespace
}  // namespace nook
