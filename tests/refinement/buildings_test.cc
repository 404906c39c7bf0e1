// Whole buildings: an L-shaped body from its footprint, the real Ingolstadt LoD3 houses with
// `footprint_m: "auto"` (and `auto`), and `auto` extraction on the Delft LoD1 buildings. Every
// viewpoint keeps the clearance; the facades are seen by >= 2 viewpoints at <= 1.25 x the GSD.
//
// GSD as formats.md defines it (sqrt(A_world / A_image_px), planner_test_util.h); the stricter
// worst-direction figure is printed beside it. Only surface open to the outside counts (a wall
// behind an attached bay or a window pane is seen by no camera); the figure counting it is printed. The Ingolstadt walls are more than half wound
// inwards in the source; LoadMesh turns them round (core/orientation.h), and gap filling
// (refinement/gap_filling.h) adds the shots that the strips leave out.
#include <gtest/gtest.h>

#include <iostream>

#include "core/mesh_io.h"
#include "refinement/refine.h"
#include "tests/planner/planner_test_util.h"

namespace nook {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// Facade triangles a camera can face: near-vertical with `free_m` of free space along their normal
// (party walls, walls inside the model and walls too close to a neighbour for a camera that keeps
// the clearance from both are not photographable).
std::vector<int> PhotographableFacades(const Mesh& mesh, const RayCaster& caster, double free_m) {
  std::vector<int> facades;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    const Eigen::Vector3d n = mesh.FaceNormal(t);
    if (mesh.TriangleArea(t) <= 0 || std::abs(n.z()) > 0.3) continue;
    Ray probe;
    probe.origin_m = mesh.TriangleCentroid(t) + n * 0.05;
    probe.direction = n;
    probe.t_far = free_m;
    if (!caster.Occluded(probe)) facades.push_back(t);
  }
  return facades;
}

Mission RealMission(const fs::path& dir, const fs::path& obj, const json& objects, double gsd_m) {
  const json mission = {{"proxy", {{"path", fs::absolute(obj).string()}}},
                        {"camera", {{"preset", "dji_p4rtk"}}},
                        {"requirements", {{"gsd_m", gsd_m}}},
                        {"objects", objects}};
  return ParseMission(mission, dir / "mission.json");
}

TEST(LShapedBuilding, FootprintBodyKeepsClearanceAndCoversTheFacades) {
  Mesh mesh = testing::EmptyMesh();
  const std::vector<Eigen::Vector2d> footprint = {{0, 0}, {30, 0}, {30, 10}, {12, 10}, {12, 25}, {0, 25}};
  // Walls one by one (the L is not star-shaped about a corner, so no caps from AddPrism).
  std::vector<int> walls;
  for (size_t i = 0; i < footprint.size(); ++i) {
    const Eigen::Vector2d& a = footprint[i];
    const Eigen::Vector2d& b = footprint[(i + 1) % footprint.size()];
    const int t = testing::AddQuad(&mesh, {a.x(), a.y(), 0}, {b.x(), b.y(), 0}, {b.x(), b.y(), 12}, {a.x(), a.y(), 12});
    walls.push_back(t);
    walls.push_back(t + 1);
  }
  testing::AddQuad(&mesh, {0, 0, 12}, {30, 0, 12}, {30, 10, 12}, {0, 10, 12});
  testing::AddQuad(&mesh, {0, 10, 12}, {12, 10, 12}, {12, 25, 12}, {0, 25, 12});
  const RayCaster caster(mesh);
  json corners = json::array();
  for (const Eigen::Vector2d& p : footprint) corners.push_back({p.x(), p.y()});
  const Mission mission = testing::WriteMission(
      testing::MakeTempDir("planner_l"), mesh,
      json::array({{{"type", "body"}, {"footprint_m", corners}, {"z_min_m", 0}, {"z_max_m", 12}, {"top", true}}}), 0.004,
      {{"requirements", {{"min_clearance_m", 4.0}}}});
  const Plan plan = refinement::PlanAndRefine(mission, mesh, caster);
  const double clearance = testing::MinClearance(plan, caster);
  std::vector<Eigen::Vector3d> uncovered;
  const testing::CoverageResult coverage =
      testing::SeenCoverage(mesh, caster, walls, mission.camera, testing::PosesOf(plan), 0.004, 1.25, 2, 4.0, &uncovered);
  for (size_t i = 0; i < uncovered.size() && i < 10; ++i) std::cout << "  not seen: " << uncovered[i].transpose() << "\n";
  std::cout << "L-shaped body: " << plan.strips.size() << " strips, " << plan.NumViewpoints()
            << " viewpoints, min clearance " << clearance << " m, facades seen: " << 100 * coverage.Fraction()
            << " %, " << plan.warnings.size() << " warnings\n";
  EXPECT_GE(clearance, 4.0);
  EXPECT_GE(coverage.Fraction(), 0.97);
}

class IngolstadtTest : public ::testing::TestWithParam<std::string> {};

TEST_P(IngolstadtTest, FootprintAutoKeepsClearanceAndCoversTheFacades) {
  NOOK_REQUIRE_SHARED_DATA();
  const fs::path obj = testing::SharedDataDir() / "ingolstadt_lod3" / GetParam() / (GetParam() + ".obj");
  const Mesh mesh = LoadMesh(obj);
  const RayCaster caster(mesh);
  constexpr double kGsd = 0.005;
  const double free_m = 2 * 3.0 + 0.5;  // a camera keeping the default clearance from both walls
  const std::vector<int> facades = PhotographableFacades(mesh, caster, free_m);
  const double goal = 0.97;
  struct Case {
    const char* label;
    json object;
  };
  for (const Case& c : {Case{"body, footprint auto", {{"type", "body"}, {"footprint_m", "auto"}, {"top", true}}},
                        Case{"auto", {{"type", "auto"}}}}) {
    const Mission mission = RealMission(testing::MakeTempDir("planner_ingolstadt"), obj, json::array({c.object}), kGsd);
    const Plan plan = refinement::PlanAndRefine(mission, mesh, caster);
    const double clearance = testing::MinClearance(plan, caster);
    const testing::CoverageResult coverage = testing::SeenCoverage(
        mesh, caster, facades, mission.camera, testing::PosesOf(plan), kGsd, 1.25, 2, 4.0, nullptr, false, true);
    const testing::CoverageResult strict = testing::SeenCoverage(
        mesh, caster, facades, mission.camera, testing::PosesOf(plan), kGsd, 1.25, 2, 4.0, nullptr, true, true);
    const testing::CoverageResult all =
        testing::SeenCoverage(mesh, caster, facades, mission.camera, testing::PosesOf(plan), kGsd);
    std::cout << "Ingolstadt " << GetParam() << " (" << c.label << "): " << plan.strips.size() << " strips, "
              << plan.NumViewpoints() << " viewpoints, min clearance " << clearance << " m, open facades "
              << coverage.area_m2 << " m2 seen: " << 100 * coverage.Fraction() << " % (worst-direction GSD: "
              << 100 * strict.Fraction() << " %; counting hidden surface too: " << 100 * all.Fraction() << " % of "
              << all.area_m2 << " m2)\n";
    EXPECT_GE(clearance, mission.requirements.min_clearance_m) << c.label;
    EXPECT_GE(coverage.Fraction(), goal) << c.label;
  }
}

INSTANTIATE_TEST_SUITE_P(Houses, IngolstadtTest, ::testing::Values("4018115", "4018215", "4018267"));

TEST(Delft, AutoExtractionCoversTheFacades) {
  NOOK_REQUIRE_SHARED_DATA();
  const fs::path obj = testing::SharedDataDir() / "delft_3dfier" / "delft_buildings_only.obj";
  const Mesh mesh = LoadMesh(obj);
  const RayCaster caster(mesh);
  constexpr double kGsd = 0.005;
  const Mission mission =
      RealMission(testing::MakeTempDir("planner_delft"), obj, json::array({{{"type", "auto"}}}), kGsd);
  const Plan plan = refinement::PlanAndRefine(mission, mesh, caster);
  const double clearance = testing::MinClearance(plan, caster);
  const double free_m = 2 * mission.requirements.min_clearance_m + 0.5;
  const std::vector<int> facades = PhotographableFacades(mesh, caster, free_m);
  const testing::CoverageResult coverage = testing::SeenCoverage(
      mesh, caster, facades, mission.camera, testing::PosesOf(plan), kGsd, 1.25, 2, 1.0, nullptr, false, true);
  std::cout << "Delft auto: " << plan.objects[0]["buildings"] << " buildings, " << plan.objects[0]["line_objects"]
            << " line objects, " << plan.strips.size() << " strips, " << plan.NumViewpoints()
            << " viewpoints, min clearance " << clearance << " m, facades " << coverage.area_m2
            << " m2 seen: " << 100 * coverage.Fraction() << " %, " << plan.warnings.size() << " warnings\n";
  EXPECT_GE(clearance, mission.requirements.min_clearance_m);
  // 96.8 % before the above-ground rule (planner/safety.h): part of it came from gap-filling
  // shots under z = 0 looking up at the wall bases of this ground-less model, which no drone can
  // take. Above the ground it is 89.9 %; what the street canyons leave is issue 13's planning.
  EXPECT_GE(coverage.Fraction(), 0.88);
}

}  // namespace
}  // namespace nook
