// Dodging on the real textured models of ../shared/data (issue #20): renders each model's ortho
// images undodged (tests/ortho/real_textured_models.h), dodges them with the old defaults (the
// baseline: b = 1, c = 0.94, gain cap 4), the new Wallis and MASK defaults and Wallis + grey, and
// prints the measures before / after (ortho/dodging.h DodgeMeasures) and the dodging speed.
//
// usage: bench_dodging [--backend egl|osmesa|auto] [--images DIR]
//   --images DIR writes the before / after pictures of docs/ortho.md and the README there:
//   the darkest PLATEAU facade and a Rotterdam facade, before, with the old Wallis defaults, and
//   with the new ones (colour and grey), as small JPEGs (crops of at most 900 x 220 px).
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "renderer/backend.h"
#include "tests/ortho/real_textured_models.h"

namespace nook {
namespace {
namespace fs = std::filesystem;

#ifndef NOOK_BENCH_SHARED_DATA_DIR
#define NOOK_BENCH_SHARED_DATA_DIR "../shared/data"
#endif

struct Variant {
  const char* name;
  DodgeOptions options;
};

std::vector<Variant> Variants() {
  std::vector<Variant> v(4);
  v[0].name = "wallis, old defaults";
  v[0].options.method = DodgeMethod::kWallis;
  v[0].options.brightness = 1.0, v[0].options.contrast = 0.94, v[0].options.max_gain = 4.0;
  v[1].name = "wallis";
  v[1].options.method = DodgeMethod::kWallis;
  v[2].name = "mask";
  v[2].options.method = DodgeMethod::kMask;
  v[3].name = "wallis + grey";
  v[3].options.method = DodgeMethod::kWallis;
  v[3].options.grey = true;
  return v;
}

// A crop of at most max_w x max_h px around the image centre, opaque pixels on white, as JPEG.
void WriteCrop(const RgbaImage& image, const fs::path& path, int max_w, int max_h) {
  const int w = std::min(max_w, image.width), h = std::min(max_h, image.height);
  const int x0 = (image.width - w) / 2, y0 = (image.height - h) / 2;
  cv::Mat bgr(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const uint8_t* p = image.Pixel(x0 + x, y0 + y);
      const bool on = p[3] != 0;
      bgr.at<cv::Vec3b>(y, x) = on ? cv::Vec3b(p[2], p[1], p[0]) : cv::Vec3b(255, 255, 255);
    }
  }
  cv::imwrite(path.string(), bgr, {cv::IMWRITE_JPEG_QUALITY, 85});
  std::printf("  wrote %s (%d x %d px)\n", path.string().c_str(), w, h);
}

// The image of `images` with the lowest mean luma among those at least 600 px wide.
size_t Darkest(const std::vector<RgbaImage>& images) {
  size_t best = 0;
  double best_mean = 1e9;
  for (size_t i = 0; i < images.size(); ++i) {
    if (images[i].width < 600) continue;
    const double mean = ComputeStatistics(images[i]).mean_luminance;
    if (mean < best_mean) best_mean = mean, best = i;
  }
  return best;
}

int Main(int argc, char** argv) {
  RenderBackend backend = RenderBackend::kAuto;
  fs::path images_dir;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--backend") && i + 1 < argc) backend = ParseRenderBackend(argv[++i]);
    else if (!std::strcmp(argv[i], "--images") && i + 1 < argc) images_dir = argv[++i];
    else {
      std::fprintf(stderr, "usage: bench_dodging [--backend egl|osmesa|auto] [--images DIR]\n");
      return 2;
    }
  }
  const fs::path data = NOOK_BENCH_SHARED_DATA_DIR;
  if (!fs::is_directory(data)) {
    std::printf("skipped: %s not found\n", data.string().c_str());
    return 0;
  }
  if (!images_dir.empty()) fs::create_directories(images_dir);
  std::printf("measures pooled over each model's images: block-mean std (uneven light, goal -40 %% or more), "
              "mean |Laplacian| (goal x1.3 at most), over the flat quarter (goal x2 at most), "
              "over constant-colour surfaces, edge correlation\n");
  for (const real_textures::RealTexturedModel& model : real_textures::Models()) {
    const std::vector<RgbaImage> images = real_textures::RenderModel(model, data, backend);
    double mpx = 0;
    for (const RgbaImage& image : images) mpx += 1e-6 * image.width * image.height;
    std::printf("%s (%s at %.0f mm, %zu images, %.2f Mpx)\n", model.name.c_str(), model.view.c_str(),
                1000 * model.gsd_m, images.size(), mpx);
    for (const Variant& v : Variants()) {
      const auto start = std::chrono::steady_clock::now();
      const std::vector<RgbaImage> dodged = DodgeImages(images, v.options);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      DodgeMeasures m;
      for (size_t i = 0; i < images.size(); ++i) m.Add(images[i], dodged[i]);
      std::printf("  %-21s %s; %.0f Mpx/s\n", v.name, m.Brief().c_str(), mpx / std::max(seconds, 1e-9));
      if (images_dir.empty() || (model.name != "plateau_facades" && model.name != "rotterdam_facades")) continue;
      const size_t k = model.name == "plateau_facades" ? Darkest(images) : 0;
      const std::string stem = model.name == "plateau_facades" ? "dodge_plateau" : "dodge_rotterdam";
      const std::string suffix = v.name == std::string("wallis") ? "wallis" : v.name == std::string("mask") ? "mask"
                                 : v.options.grey ? "grey" : "wallis_old";
      if (v.name == Variants()[0].name) WriteCrop(images[k], images_dir / (stem + "_before.jpg"), 900, 220);
      WriteCrop(dodged[k], images_dir / (stem + "_" + suffix + ".jpg"), 900, 220);
    }
  }
  return 0;
}

}  // namespace
}  // namespace nook

int main(int argc, char** argv) {
  try {
    return nook::Main(argc, argv);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "bench_dodging: %s\n", error.what());
    return 1;
  }
}
