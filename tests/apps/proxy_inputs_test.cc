// Proxies from what heritage users have (issue #17), end to end through `nook plan`, `nook check`
// (the independent preflight) and `nook evaluate`:
//  - a point cloud sampled with noise from a real LoD3 house (Ingolstadt) is reconstructed, planned
//    on, and the plan is measured on the house's true mesh;
//  - a building over a real DSM merged as ground (ODM, EPSG:32651): every viewpoint keeps the
//    minimum height above the DSM, read back with gdallocationinfo (not nook's code).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "core/file_util.h"
#include "core/mesh_io.h"
#include "core/plan.h"
#include "core/ray_caster.h"
#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

std::string RunOk(const std::string& command) {
  std::string output;
  EXPECT_EQ(testing::RunCommand(command, &output), 0) << command << "\n" << output;
  return output;
}

// Area-uniform samples of the mesh (deterministic), each moved by Gaussian noise of `sigma_m`,
// written as an ASCII PLY of points in the proxy frame.
int WriteNoisyPointCloud(const Mesh& mesh, double points_per_m2, double sigma_m, const fs::path& path) {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, sigma_m);
  std::ostringstream body;
  int count = 0;
  double carry = 0.0;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    carry += mesh.TriangleArea(t) * points_per_m2;
    Eigen::Vector3d a, b, c;
    mesh.TriangleCorners(t, &a, &b, &c);
    for (; carry >= 1.0; carry -= 1.0) {
      double u = unit(random), v = unit(random);
      if (u + v > 1) u = 1 - u, v = 1 - v;
      const Eigen::Vector3d p = a + u * (b - a) + v * (c - a) + Eigen::Vector3d(noise(random), noise(random), noise(random));
      char line[96];
      std::snprintf(line, sizeof(line), "%.4f %.4f %.4f\n", p.x(), p.y(), p.z());
      body << line;
      ++count;
    }
  }
  std::ofstream(path) << "ply\nformat ascii 1.0\nelement vertex " << count
                      << "\nproperty double x\nproperty double y\nproperty double z\nend_header\n"
                      << body.str();
  return count;
}

TEST(ProxyInputs, PlanOnAReconstructedPointCloudCoversTheTrueHouse) {
  NOOK_REQUIRE_SHARED_DATA();
  const fs::path house = testing::SharedDataDir() / "ingolstadt_lod3/4018115/4018115.obj";
  const fs::path dir = testing::MakeTempDir("proxy_points");
  const Mesh truth = LoadMesh(house);
  const int points = WriteNoisyPointCloud(truth, 40.0, 0.02, dir / "house.ply");
  ASSERT_GT(points, 10000);
  const json mission = {
      {"proxy", {{"path", (dir / "house.ply").string()}, {"reconstruction", {{"method", "alpha_wrap"}, {"resolution_m", 0.3}}}}},
      {"camera", {{"preset", "dji_p4rtk"}}},
      {"requirements", {{"gsd_m", 0.005}, {"min_clearance_m", 3.0}}},
      {"objects", json::array({{{"type", "auto"}}})}};
  std::ofstream(dir / "mission.json") << mission.dump(1);
  const std::string nook = testing::NookBinary().string();
  RunOk(nook + " plan " + (dir / "mission.json").string() + " --out " + (dir / "plan").string() + " --quiet");
  // The preflight, on the reconstructed proxy the plan names.
  RunOk(nook + " check " + (dir / "plan" / "plan.json").string());
  // The same plan measured on the house itself.
  json plan = json::parse(ReadFile(dir / "plan" / "plan.json"));
  EXPECT_EQ(plan["proxy"]["format"], "points");
  plan["proxy"] = {{"path", house.string()}, {"up", "z"}, {"unit_scale", 1.0}, {"offset_m", {0, 0, 0}}, {"crs", ""}};
  std::ofstream(dir / "plan_on_truth.json") << plan.dump(1);
  // Safe against the house itself: the wrap lies outside the points, so every camera keeps the
  // clearance from the true walls too.
  const RayCaster caster(truth);
  double closest = 1e9;
  for (const Viewpoint* v : ReadPlan(dir / "plan" / "plan.json").Viewpoints()) {
    closest = std::min(closest, caster.Nearest(v->position_m).distance_m);
  }
  EXPECT_GE(closest, 3.0 - 0.05) << "closest viewpoint to the true house";
  RunOk(nook + " evaluate " + (dir / "plan_on_truth.json").string() + " --out " + (dir / "truth").string() + " --quiet");
  const json coverage = json::parse(ReadFile(dir / "truth" / "coverage.json"));
  const double covered = coverage["coverage"]["fraction"].get<double>();
  // Measured: see the README's input table.
  EXPECT_GE(covered, 0.85) << coverage["coverage"].dump();
  std::printf("point-cloud proxy (%d points, alpha wrap 0.3 m): coverage of the true house %.1f %%, closest viewpoint %.2f m\n",
              points, 100 * covered, closest);
}

TEST(ProxyInputs, BuildingOverARealDsmKeepsItsHeightAboveTheDsm) {
  NOOK_REQUIRE_SHARED_DATA();
  const fs::path dsm = testing::SharedDataDir() / "odm_tuniu_dji/odm_dem/dsm.tif";
  const fs::path dir = testing::MakeTempDir("proxy_dsm");
  // A 12 x 12 x 10 m block standing on the DSM near its centre (ground there about 64-70 m).
  std::ofstream(dir / "block.obj") << "v 0 0 0\nv 12 0 0\nv 12 12 0\nv 0 12 0\nv 0 0 10\nv 12 0 10\nv 12 12 10\nv 0 12 10\n"
                                      "f 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\nf 5 6 7 8\n";
  const Eigen::Vector3d offset(292700.0, 2731000.0, 66.0);
  const json mission = {
      {"proxy", {{"path", "block.obj"}, {"crs", "EPSG:32651"}, {"offset_m", {offset.x(), offset.y(), offset.z()}},
                 {"terrain", {{"path", dsm.string()}, {"resolution_m", 1.6}, {"margin_m", 40.0}}}}},
      {"camera", {{"preset", "dji_p4rtk"}}},
      {"requirements", {{"gsd_m", 0.004}, {"min_clearance_m", 3.0}}},
      {"objects", json::array({{{"type", "body"}, {"footprint_m", {{0, 0}, {12, 0}, {12, 12}, {0, 12}}},
                                {"z_min_m", 0.0}, {"z_max_m", 10.0}, {"top", true}}})},
      {"flight", {{"min_agl_m", 4.0}}}};
  std::ofstream(dir / "mission.json") << mission.dump(1);
  const std::string nook = testing::NookBinary().string();
  RunOk(nook + " plan " + (dir / "mission.json").string() + " --out " + (dir / "plan").string() + " --quiet");
  RunOk(nook + " check " + (dir / "plan" / "plan.json").string());
  const Plan plan = ReadPlan(dir / "plan" / "plan.json");
  ASSERT_TRUE(plan.proxy.terrain.has_value());
  ASSERT_GT(plan.NumViewpoints(), 10);
  int checked = 0, photos = 0;
  double lowest_agl = 1e9;
  for (const Waypoint& w : plan.path) {  // the photos flown (viewpoints left out are not)
    if (!w.photo) continue;
    ++photos;
    const Eigen::Vector3d p = w.position_m + offset;
    char command[512];
    std::snprintf(command, sizeof(command), "gdallocationinfo -valonly -geoloc %s %.3f %.3f", dsm.c_str(), p.x(), p.y());
    const std::string value = RunOk(command);
    if (value.find_first_of("0123456789") == std::string::npos) continue;  // outside the DSM
    lowest_agl = std::min(lowest_agl, p.z() - std::stod(value));
    ++checked;
  }
  EXPECT_EQ(checked, photos);
  EXPECT_GT(photos, 10);
  // The DSM pixel under a viewpoint, not the grid at 1.6 m: allow the DSM's relief within a cell.
  EXPECT_GE(lowest_agl, 4.0 - 0.5) << "lowest viewpoint above the DSM";
}

}  // namespace
}  // namespace nook
