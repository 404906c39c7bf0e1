#include "apps/procedural/textures.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"

namespace nook::procedural {

RgbImage RenderTexture(int size_px, double tile_m,
                       const std::function<Eigen::Vector3f(double u_m, double v_m)>& shade) {
  NOOK_CHECK(size_px > 0 && tile_m > 0) << size_px << " px, " << tile_m << " m";
  RgbImage image;
  image.width = size_px;
  image.height = size_px;
  image.rgb.resize(static_cast<size_t>(size_px) * size_px * 3);
  const double pixel_m = tile_m / size_px;
  for (int y = 0; y < size_px; ++y) {
    const double v_m = (size_px - y - 0.5) * pixel_m;  // row 0 is the top of the tile
    for (int x = 0; x < size_px; ++x) {
      const Eigen::Vector3f colour = shade((x + 0.5) * pixel_m, v_m);
      float* out = &image.rgb[(static_cast<size_t>(y) * size_px + x) * 3];
      for (int c = 0; c < 3; ++c) out[c] = colour[c];
    }
  }
  return image;
}

namespace {

// Inserts a COM segment after SOI and, when present, the JFIF APP0 segment that must follow SOI.
std::string WithComment(std::string jpeg, const std::string& comment) {
  NOOK_CHECK(comment.size() <= 65533) << "JPEG comment of " << comment.size() << " bytes";
  NOOK_CHECK(jpeg.size() >= 4 && static_cast<uint8_t>(jpeg[0]) == 0xFF && static_cast<uint8_t>(jpeg[1]) == 0xD8);
  size_t at = 2;
  if (static_cast<uint8_t>(jpeg[2]) == 0xFF && static_cast<uint8_t>(jpeg[3]) == 0xE0 && jpeg.size() >= 6) {
    at += 2 + ((static_cast<uint8_t>(jpeg[4]) << 8) | static_cast<uint8_t>(jpeg[5]));
  }
  const size_t length = comment.size() + 2;
  std::string segment = {'\xFF', '\xFE', static_cast<char>(length >> 8), static_cast<char>(length & 0xFF)};
  segment += comment;
  jpeg.insert(std::min(at, jpeg.size()), segment);
  return jpeg;
}

}  // namespace

std::string EncodeJpeg(const RgbImage& image, int quality, const std::string& comment) {
  NOOK_CHECK(image.width > 0 && image.height > 0 &&
             image.rgb.size() == static_cast<size_t>(image.width) * image.height * 3);
  cv::Mat bgr(image.height, image.width, CV_8UC3);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const float* in = &image.rgb[(static_cast<size_t>(y) * image.width + x) * 3];
      cv::Vec3b& out = bgr.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) {
        out[2 - c] = static_cast<uint8_t>(std::lround(std::clamp(in[c], 0.0f, 1.0f) * 255.0f));
      }
    }
  }
  std::vector<uchar> bytes;
  const std::vector<int> params = {cv::IMWRITE_JPEG_QUALITY, std::clamp(quality, 1, 100),
                                   cv::IMWRITE_JPEG_OPTIMIZE, 1};
  NOOK_CHECK(cv::imencode(".jpg", bgr, bytes, params)) << "JPEG encoding failed";
  std::string jpeg(bytes.begin(), bytes.end());
  return comment.empty() ? jpeg : WithComment(std::move(jpeg), comment);
}

}  // namespace nook::procedural
