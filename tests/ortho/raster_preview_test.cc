// Previews of large rasters (issue #15): RasterFile::ReadDecimated reads a GeoTIFF scaled down
// through its overviews, so the report's preview of a 400 Mpx DOM costs the preview's memory.
#include <gtest/gtest.h>

#include "ortho/raster_io.h"
#include "tests/test_support.h"

namespace nook {
namespace {

TEST(RasterPreview, DecimatedReadAveragesAndKeepsAlpha) {
  const std::filesystem::path path = testing::MakeTempDir("raster_preview") / "big.tif";
  constexpr int kWidth = 3000, kHeight = 1500;
  {
    std::unique_ptr<RasterFile> file = RasterFile::CreateGeoTiff(path, kWidth, kHeight, GeoTiffOptions{});
    // Left half red and opaque, right half nothing seen; rows of 100 px written block by block.
    for (int y0 = 0; y0 < kHeight; y0 += 100) {
      RgbaImage rows(kWidth, 100);
      for (int y = 0; y < 100; ++y) {
        for (int x = 0; x < kWidth / 2; ++x) {
          uint8_t* p = rows.Pixel(x, y);
          p[0] = 255;
          p[3] = 255;
        }
      }
      file->Write(0, y0, rows);
    }
    file->BuildOverviews();
    file->Close();
  }
  const RgbaImage preview = RasterFile::Open(path)->ReadDecimated(300);
  ASSERT_EQ(preview.width, 300);
  ASSERT_EQ(preview.height, 150);
  const uint8_t* left = preview.Pixel(40, 75);
  EXPECT_EQ(left[0], 255);
  EXPECT_EQ(left[1], 0);
  EXPECT_EQ(left[3], 255);
  EXPECT_EQ(preview.Pixel(260, 75)[3], 0);
  // Already small: read as it is.
  const RgbaImage same = RasterFile::Open(path)->ReadDecimated(5000);
  EXPECT_EQ(same.width, kWidth);
  EXPECT_EQ(same.height, kHeight);
}

}  // namespace
}  // namespace nook
