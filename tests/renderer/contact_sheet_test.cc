// The contact sheet of an image set stays bounded: a district's 10,000 photos are shown every
// k-th, at most kMaxContactSheetThumbnails (renderer/overview.h), so the JPEG stays under its
// 65,535 px limit and the thumbnails fit in memory.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "renderer/overview.h"
#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;

std::vector<fs::path> WriteImages(const fs::path& dir, int count) {
  std::vector<fs::path> paths;
  for (int i = 0; i < count; ++i) {
    const fs::path path = dir / ("img_" + std::to_string(i) + ".jpg");
    cv::Mat image(48, 64, CV_8UC3, cv::Scalar(i % 256, 128, 255 - i % 256));
    EXPECT_TRUE(cv::imwrite(path.string(), image));
    paths.push_back(path);
  }
  return paths;
}

TEST(ContactSheet, ShowsEverySmallSetWhole) {
  const fs::path dir = testing::MakeTempDir("contact_small");
  EXPECT_EQ(WriteContactSheet(WriteImages(dir, 10), dir / "sheet.jpg", 32, 4), 10);
  const cv::Mat sheet = cv::imread((dir / "sheet.jpg").string());
  EXPECT_EQ(sheet.cols, 4 * (32 + 4) + 4);
}

TEST(ContactSheet, ShowsEveryKthOfALargeSet) {
  const fs::path dir = testing::MakeTempDir("contact_large");
  const std::vector<fs::path> images = WriteImages(dir, 1001);
  const int shown = WriteContactSheet(images, dir / "sheet.jpg", 32, 8);
  // k = ceil(1001 / 400) = 3: images 0, 3, ..., 999.
  EXPECT_EQ(shown, 334);
  EXPECT_LE(static_cast<size_t>(shown), kMaxContactSheetThumbnails);
  const cv::Mat sheet = cv::imread((dir / "sheet.jpg").string());
  ASSERT_FALSE(sheet.empty());
  EXPECT_LT(sheet.rows, 65535);
}

}  // namespace
}  // namespace nook
