// World-space detail (renderer/world_detail.h): in two neighbouring planned photos of a bundled
// asset, SIFT matches that pass Lowe's ratio test must agree with the true geometry, which the
// tiling textures alone do not give (issue #19). Measured (1600 px, llvmpipe): city wall
// o0_s00_v004 -> v005 43.0 % of the ratio-test matches correct without the detail, 97.6 % with
// it; tower o1_s04_v000 -> v001 72.6 % and 97.2 %. The wrong ones are gross (hundreds of pixels):
// a third of them start outside the second photo's view.
#include "renderer/world_detail.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/mesh_io.h"
#include "core/plan.h"
#include "core/pose.h"
#include "renderer/image_set.h"
#include "renderer/renderer.h"
#include "tests/test_support.h"

namespace nook {
namespace {

namespace fs = std::filesystem;

constexpr int kWidthPx = 1600;        // the rehearsal's image width
constexpr double kRatio = 0.8;        // Lowe's ratio test
constexpr double kCorrectPx = 3.0;    // a match within this of the true reprojection is correct

// The asset's mission planned by the nook binary (nook plan), read back.
Plan PlanAsset(const std::string& asset) {
  const fs::path dir = testing::MakeTempDir("world_detail_" + asset);
  std::string output;
  const std::string command = testing::NookBinary().string() + " plan " +
                              (testing::AssetsDir() / asset / "mission.json").string() + " --out " +
                              (dir / "plan").string() + " --quiet";
  const int status = testing::RunCommand(command, &output);
  // Exit 1 or 2 still writes a plan (some object unflyable); only a missing plan is fatal.
  if (!fs::exists(dir / "plan" / "plan.json")) ADD_FAILURE() << command << " (" << status << "):\n" << output;
  return ReadPlan(dir / "plan" / "plan.json");
}

const Viewpoint& FindViewpoint(const Plan& plan, const std::string& id) {
  for (const Viewpoint* viewpoint : plan.Viewpoints()) {
    if (viewpoint->id == id) return *viewpoint;
  }
  throw std::runtime_error("viewpoint " + id + " not in the plan");
}

struct MatchFigures {
  int ratio_matches = 0;  // pass the ratio test with a surface under the first keypoint
  int correct = 0;        // ... and land within kCorrectPx of the true reprojection
  double CorrectShare() const { return ratio_matches ? static_cast<double>(correct) / ratio_matches : 0.0; }
};

cv::Mat Gray(const RenderedImage& image) {
  const cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.color.data()));
  cv::Mat gray;
  cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
  return gray;
}

// Renders photos a and b, matches SIFT features from a to b and checks each ratio-test match by
// reprojecting a's keypoint through a's rendered depth into b.
MatchFigures CheckMatches(const Plan& plan, const std::string& a_id, const std::string& b_id, bool world_detail) {
  const Mesh mesh = LoadMesh(plan.proxy.path, plan.proxy.LoadOptions());
  RenderOptions options;
  options.world_detail = world_detail;
  const Renderer renderer(mesh, options);
  ImageSetOptions size;
  size.width_px = kWidthPx;
  const Camera camera = ImageSetCamera(plan.camera, size);
  const Eigen::Isometry3d world_from_a = WorldFromCamera(FindViewpoint(plan, a_id).Pose());
  const Eigen::Isometry3d world_from_b = WorldFromCamera(FindViewpoint(plan, b_id).Pose());
  RenderRequest with_depth;
  with_depth.depth = true;
  const RenderedImage a = renderer.Render(camera, world_from_a, with_depth);
  const RenderedImage b = renderer.Render(camera, world_from_b);

  const cv::Ptr<cv::SIFT> sift = cv::SIFT::create(4096);
  std::vector<cv::KeyPoint> a_points, b_points;
  cv::Mat a_descriptors, b_descriptors;
  sift->detectAndCompute(Gray(a), cv::noArray(), a_points, a_descriptors);
  sift->detectAndCompute(Gray(b), cv::noArray(), b_points, b_descriptors);
  std::vector<std::vector<cv::DMatch>> candidates;
  cv::BFMatcher(cv::NORM_L2).knnMatch(a_descriptors, b_descriptors, candidates, 2);

  const Eigen::Isometry3d b_from_a = world_from_b.inverse() * world_from_a;
  MatchFigures figures;
  for (const std::vector<cv::DMatch>& pair : candidates) {
    if (pair.size() < 2 || pair[0].distance >= kRatio * pair[1].distance) continue;
    // OpenCV puts pixel centres at integers, nook (COLMAP) at +0.5.
    const cv::Point2f a_cv = a_points[pair[0].queryIdx].pt, b_cv = b_points[pair[0].trainIdx].pt;
    const Eigen::Vector2d a_pixel(a_cv.x + 0.5, a_cv.y + 0.5), b_pixel(b_cv.x + 0.5, b_cv.y + 0.5);
    const int column = std::clamp(static_cast<int>(a_pixel.x()), 0, a.width - 1);
    const int row = std::clamp(static_cast<int>(a_pixel.y()), 0, a.height - 1);
    const float depth = a.depth[static_cast<size_t>(row) * a.width + column];
    if (depth <= 0) continue;  // sky: nothing to check against
    const Eigen::Vector3d ray = camera.PixelRay(a_pixel);
    const Eigen::Vector3d in_b = b_from_a * (ray / ray.z() * depth);  // z-depth along a's axis
    ++figures.ratio_matches;
    if (in_b.z() > 0 && (camera.Project(in_b) - b_pixel).norm() <= kCorrectPx) ++figures.correct;
  }
  return figures;
}

void ExpectDetailHolds(const std::string& asset, const std::string& a_id, const std::string& b_id) {
  const Plan plan = PlanAsset(asset);
  const MatchFigures tiling = CheckMatches(plan, a_id, b_id, false);
  const MatchFigures detailed = CheckMatches(plan, a_id, b_id, true);
  std::printf("%s %s -> %s: tiling textures %d of %d ratio-test matches correct (%.1f %%), "
              "with world detail %d of %d (%.1f %%)\n",
              asset.c_str(), a_id.c_str(), b_id.c_str(), tiling.correct, tiling.ratio_matches,
              100 * tiling.CorrectShare(), detailed.correct, detailed.ratio_matches, 100 * detailed.CorrectShare());
  EXPECT_GE(detailed.ratio_matches, 300) << "too few matches to judge";
  EXPECT_GE(detailed.CorrectShare(), 0.95);
  // The detail is what makes the difference: the tiling textures alone fall clearly short.
  EXPECT_LT(tiling.CorrectShare(), detailed.CorrectShare() - 0.05);
}

TEST(WorldDetailTest, BundledTexturesAskForIt) {
  for (const char* texture : {"city_wall/brick.jpg", "city_wall/pavement.jpg", "tower/stone.jpg",
                              "tower/wood_lattice.jpg", "courtyard/roof_tiles.jpg"}) {
    EXPECT_TRUE(TextureAsksForWorldDetail(testing::AssetsDir() / texture)) << texture;
  }
}

TEST(WorldDetailTest, OtherFilesDoNot) {
  const fs::path dir = testing::MakeTempDir("world_detail_marker");
  auto write = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir / name, std::ios::binary) << bytes;
    return dir / name;
  };
  const std::string marker = kWorldDetailMarker;
  const std::string length = {'\0', static_cast<char>(marker.size() + 2)};
  EXPECT_TRUE(TextureAsksForWorldDetail(write("marked.jpg", "\xFF\xD8\xFF\xFE" + length + marker + "\xFF\xDA")));
  EXPECT_FALSE(TextureAsksForWorldDetail(dir / "missing.jpg"));
  EXPECT_FALSE(TextureAsksForWorldDetail(write("empty.jpg", "")));
  EXPECT_FALSE(TextureAsksForWorldDetail(write("png.png", "\x89PNG\r\n\x1a\n")));
  // The comment after the image data starts does not count; nor does another comment.
  EXPECT_FALSE(TextureAsksForWorldDetail(write("late.jpg", std::string("\xFF\xD8\xFF\xDA\0\x02", 6) + marker)));
  EXPECT_FALSE(TextureAsksForWorldDetail(write("other.jpg", std::string("\xFF\xD8\xFF\xFE\0\x07", 6) + "camera\xFF\xDA")));
  // A segment longer than the file ends the search without reading past it.
  EXPECT_FALSE(TextureAsksForWorldDetail(write("truncated.jpg", "\xFF\xD8\xFF\xFE\xFF\xF0nook")));
}

TEST(WorldDetailTest, CityWallNeighboursMatchTrueGeometry) {
  ExpectDetailHolds("city_wall", "o0_s00_v004", "o0_s00_v005");
}

TEST(WorldDetailTest, TowerNeighboursMatchTrueGeometry) {
  ExpectDetailHolds("tower", "o1_s04_v000", "o1_s04_v001");
}

}  // namespace
}  // namespace nook
