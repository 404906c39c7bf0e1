// Proxies of few, large triangles (LoD1/LoD2 walls and roofs, ground slabs), through the CLI as a
// user runs them (`nook plan`, then `nook evaluate`): coverage is measured on surface elements, so
// a triangle larger than a photo is covered as far as the photos reach (issue #13's cases).
//   - a 120 x 80 m ground of 2 triangles mapped by a horizontal `plane` object: >= 95 %;
//   - `auto` on a building standing on that ground: the ground is terrain (context, not target),
//     and the building is covered;
//   - a `point` on a 60 x 20 m wall of 2 triangles: its target is the wall around the point, not
//     "no target triangles", and its photos cover it.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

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

}  // namespace
}  // namespace nook
