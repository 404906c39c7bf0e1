// nook rehearse (apps/rehearsal.h) on the bundled assets, as issue #19 asks: COLMAP's CPU
// reconstruction of nook's rendered photos registers >= 95 % of them and puts the camera centres
// within 1 % of the camera distance of the plan, on the city wall's south face and on two rings
// of the 8-fold symmetric tower, which fold without the world-space detail (renderer/world_detail.h).
// Small on purpose (COLMAP on 2 cores, about 2 min each): 29 and 30 photos at 1024 px.
#include "apps/rehearsal.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "apps/stages.h"
#include "core/error.h"
#include "core/file_util.h"
#include "tests/test_support.h"

namespace nook::cli {
namespace {

namespace fs = std::filesystem;

bool HaveColmap() {
  std::string output;
  return testing::RunCommand("command -v colmap", &output) == 0;
}

// The asset's mission planned into a fresh folder; returns plan.json.
fs::path PlanAsset(const std::string& asset) {
  const fs::path dir = testing::MakeTempDir("rehearsal_" + asset);
  PlanStageOptions plan;
  plan.mission = testing::AssetsDir() / asset / "mission.json";
  plan.out_dir = dir / "plan";
  RunPlanStage(plan);
  return plan.out_dir / "plan.json";
}

RehearsalResult Rehearse(const std::string& asset, const std::vector<std::string>& strips, int max_images) {
  RehearsalOptions options;
  options.plan = PlanAsset(asset);
  options.out_dir = options.plan.parent_path().parent_path() / "rehearsal";
  options.strips = strips;
  options.max_images = max_images;
  options.width_px = 1024;
  options.threads = 2;
  const RehearsalResult result = RunRehearsalStage(options);
  std::printf("%s: %d of %d registered, centre error mean %.4f m (%.3f %%), max %.4f m, scale %.4f, "
              "reprojection %.3f px, track %.2f; planned poses: %d points, %.3f px, track %.2f; %.0f s\n",
              asset.c_str(), result.registered, result.images, result.centre_error_mean_m,
              100 * result.centre_error_mean_share, result.centre_error_max_m, result.scale,
              result.mapped.mean_reprojection_error_px, result.mapped.mean_track_length, result.known_poses.points,
              result.known_poses.mean_reprojection_error_px, result.known_poses.mean_track_length, result.seconds);
  // rehearsal.json holds the same figures.
  const nlohmann::json written = nlohmann::json::parse(ReadFile(options.out_dir / "rehearsal.json"));
  EXPECT_EQ(written["registered"], result.registered);
  EXPECT_EQ(written["passed"], result.passed);
  return result;
}

void ExpectHolds(const RehearsalResult& result) {
  EXPECT_GE(result.registered_share, 0.95);
  EXPECT_LT(result.centre_error_mean_share, 0.01);
  EXPECT_TRUE(result.passed);
  // The planned poses triangulate points with sub-pixel reprojection error, seen by several photos.
  EXPECT_GT(result.known_poses.points, 1000);
  EXPECT_LT(result.known_poses.mean_reprojection_error_px, 1.0);
  EXPECT_GT(result.known_poses.mean_track_length, 2.5);
}

TEST(RehearsalTest, CityWallSouthFaceHolds) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap not installed (apt-get install colmap)";
  // The two strips along the outer south face: 15 photos at the wall's mid-height, 14 along the
  // crenellation, 18.2 m from the wall.
  const RehearsalResult result = Rehearse("city_wall", {"o0_s00", "o6_s00"}, 30);
  EXPECT_EQ(result.images, 29);
  ExpectHolds(result);
  // Where nook predicts two views or more, COLMAP finds points: the wall's outer face agrees.
  bool found_wall = false;
  for (const auto& object : result.per_object) {
    if (object["group"] != "wall_outer") continue;
    found_wall = true;
    EXPECT_GT(object["agreement"].get<double>(), 0.5) << object.dump();
  }
  EXPECT_TRUE(found_wall) << result.per_object.dump();
}

TEST(RehearsalTest, TowerRingsDoNotFold) {
  if (!HaveColmap()) GTEST_SKIP() << "colmap not installed (apt-get install colmap)";
  // Every face of storey 1 (the whole ring, where a fold would show) and seven of storey 2, two
  // photos a face, 29.2 m from the tower.
  std::vector<std::string> strips;
  for (int face = 0; face < 8; ++face) strips.push_back("o1_s0" + std::to_string(face));
  for (int face = 0; face < 7; ++face) strips.push_back("o2_s0" + std::to_string(face));
  const RehearsalResult result = Rehearse("tower", strips, 30);
  EXPECT_EQ(result.images, 30);
  ExpectHolds(result);
  for (const auto& object : result.per_object) {
    if (object["group"] == "storey1_wall") {
      EXPECT_GT(object["agreement"].get<double>(), 0.5) << object.dump();
    }
  }
}

TEST(RehearsalTest, MissingColmapSaysHowToInstallIt) {
  RehearsalOptions options;
  options.plan = "unused.json";
  options.out_dir = testing::MakeTempDir("rehearsal_no_colmap");
  options.colmap = "/nonexistent/colmap";
  try {
    RunRehearsalStage(options);
    FAIL() << "no error without colmap";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("apt-get install colmap"), std::string::npos) << error.what();
  }
}

TEST(RehearsalTest, RefusesBadOptions) {
  RehearsalOptions options;
  options.max_images = -1;
  EXPECT_THROW(options.Check(), InputError);
  options.max_images = 0;
  options.threads = 0;
  EXPECT_THROW(options.Check(), InputError);
}

}  // namespace
}  // namespace nook::cli
