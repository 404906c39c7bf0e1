// Dodging on real photo textures (issue #20): every real textured model of ../shared/data
// (tests/ortho/real_textured_models.h), rendered on every built backend, dodged with the default
// Wallis and MASK settings (and Wallis with the grey edge-preserving output). Measured over all
// images of a model together (ortho/dodging.h DodgeMeasures):
// - the block-mean std (uneven light) falls by at least 40 %;
// - the mean |Laplacian| (high-frequency energy) grows by at most 1.3 x over the whole image and
//   by at most 2 x over the textured quarter that was flattest before dodging; constant-colour
//   surfaces gain at most 0.5 grey levels of |Laplacian| (8-bit rounding of a smooth correction);
// - the edges stay where they were: gradient-magnitude correlation before / after >= 0.9.
// The old defaults (b = 1, c = 0.94, gain cap 4) break the Laplacian bounds on PLATEAU: checked
// too, so the bounds can fail.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "renderer/backend.h"
#include "tests/ortho/real_textured_models.h"
#include "tests/test_support.h"

namespace nook {
namespace {
using real_textures::RealTexturedModel;

struct Case {
  RenderBackend backend;
  RealTexturedModel model;
};

std::vector<Case> Cases() {
  std::vector<Case> cases;
  for (RenderBackend backend : {RenderBackend::kEgl, RenderBackend::kOsmesa}) {
    for (const RealTexturedModel& model : real_textures::Models()) cases.push_back({backend, model});
  }
  return cases;
}

class RealDodging : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    NOOK_REQUIRE_SHARED_DATA();
    try {
      Renderer probe(Mesh{}, RenderOptions{GetParam().backend});
    } catch (const Error& error) {
      GTEST_SKIP() << RenderBackendName(GetParam().backend) << " context cannot be created: " << error.what();
    }
  }
};

DodgeMeasures Measure(const std::vector<RgbaImage>& images, const DodgeOptions& options) {
  const std::vector<RgbaImage> dodged = DodgeImages(images, options);
  DodgeMeasures measures;
  for (size_t i = 0; i < images.size(); ++i) measures.Add(images[i], dodged[i]);
  return measures;
}

TEST_P(RealDodging, EvensTheLightWithoutInventingTexture) {
  const Case& c = GetParam();
  const std::vector<RgbaImage> images = real_textures::RenderModel(c.model, testing::SharedDataDir(), c.backend);
  ASSERT_FALSE(images.empty()) << c.model.name;
  struct Variant {
    std::string name;
    DodgeOptions options;
  };
  std::vector<Variant> variants(3);
  variants[0].name = "wallis", variants[0].options.method = DodgeMethod::kWallis;
  variants[1].name = "mask", variants[1].options.method = DodgeMethod::kMask;
  variants[2].name = "wallis+grey", variants[2].options.method = DodgeMethod::kWallis, variants[2].options.grey = true;
  for (const Variant& v : variants) {
    const DodgeMeasures m = Measure(images, v.options);
    std::printf("%s %s %s (%zu images, %d blocks): %s\n", RenderBackendName(c.backend), c.model.name.c_str(),
                v.name.c_str(), images.size(), m.Blocks(), m.Brief().c_str());
    ASSERT_GE(m.Blocks(), 4) << c.model.name;
    ASSERT_GT(m.BlockMeanStdBefore(), 1.0) << c.model.name << ": nothing uneven to even";
    EXPECT_LE(m.BlockMeanStdAfter(), 0.6 * m.BlockMeanStdBefore()) << c.model.name << " " << v.name;
    EXPECT_LE(m.LaplacianAfter(), 1.3 * m.LaplacianBefore()) << c.model.name << " " << v.name;
    EXPECT_LE(m.FlatLaplacianAfter(), 2.0 * m.FlatLaplacianBefore()) << c.model.name << " " << v.name;
    // Constant-colour materials (Ingolstadt's) stay constant but for 8-bit rounding of the smooth
    // correction (0.5: a 1-level step in a quarter of their pixels).
    EXPECT_LE(m.UntexturedLaplacianAfter(), m.UntexturedLaplacianBefore() + 0.5) << c.model.name << " " << v.name;
    EXPECT_GE(m.EdgeCorrelation(), v.options.grey ? 0.85 : 0.9) << c.model.name << " " << v.name;
  }
  if (c.model.name == "plateau_facades") {
    // The old defaults stretched the dark walls into noise: the same measures catch it.
    DodgeOptions old;
    old.method = DodgeMethod::kWallis;
    old.brightness = 1.0, old.contrast = 0.94, old.max_gain = 4.0;
    const DodgeMeasures m = Measure(images, old);
    std::printf("%s %s wallis, old defaults: %s\n", RenderBackendName(c.backend), c.model.name.c_str(), m.Brief().c_str());
    EXPECT_GT(m.LaplacianAfter(), 1.3 * m.LaplacianBefore());
    EXPECT_GT(m.FlatLaplacianAfter(), 2.0 * m.FlatLaplacianBefore());
  }
}

INSTANTIATE_TEST_SUITE_P(Models, RealDodging, ::testing::ValuesIn(Cases()), [](const auto& info) {
  return std::string(RenderBackendName(info.param.backend)) + "_" + info.param.model.name;
});

// The grey filter tile by tile with its halo gives the pixels of the whole image (a real
// Rotterdam facade, 80 px tiles); through RunOrtho the facades come out grey and the sidecar
// carries every effective dodging parameter.
TEST(RealDodgingPipeline, GreyFacadesAreSeamlessAndTheSidecarSaysHow) {
  NOOK_REQUIRE_SHARED_DATA();
  try {
    Renderer probe(Mesh{}, RenderOptions{RenderBackend::kAuto});
  } catch (const Error& error) {
    GTEST_SKIP() << "no GL context: " << error.what();
  }
  const RealTexturedModel rotterdam = real_textures::Models()[2];
  const std::vector<RgbaImage> images = real_textures::RenderModel(rotterdam, testing::SharedDataDir(), RenderBackend::kAuto);
  ASSERT_FALSE(images.empty());
  const RgbaImage& image = images[0];
  ASSERT_GT(image.width, 240);
  DodgeOptions options;
  options.method = DodgeMethod::kWallis;
  options.grey = true;
  const RgbaImage whole = DodgeImage(image, options);
  LuminanceGrid grid(image.width, image.height);
  grid.Add(0, 0, image);
  const Dodger dodger(options, grid);
  const int tile = 80, halo = options.HaloPx();
  ASSERT_EQ(halo, 4);
  size_t differ = 0, grey = 0, opaque = 0;
  for (int y0 = 0; y0 < image.height; y0 += tile) {
    for (int x0 = 0; x0 < image.width; x0 += tile) {
      const int hx0 = std::max(0, x0 - halo), hy0 = std::max(0, y0 - halo);
      const int hx1 = std::min(image.width, x0 + tile + halo), hy1 = std::min(image.height, y0 + tile + halo);
      RgbaImage wide(hx1 - hx0, hy1 - hy0);
      for (int y = 0; y < wide.height; ++y) std::copy_n(image.Pixel(hx0, hy0 + y), 4 * wide.width, wide.Pixel(0, y));
      dodger.Apply(hx0, hy0, &wide);
      for (int y = y0; y < std::min(image.height, y0 + tile); ++y) {
        for (int x = x0; x < std::min(image.width, x0 + tile); ++x) {
          const uint8_t* p = wide.Pixel(x - hx0, y - hy0);
          differ += !std::equal(p, p + 4, whole.Pixel(x, y));
          if (!p[3]) continue;
          ++opaque;
          grey += p[0] == p[1] && p[1] == p[2];
        }
      }
    }
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_GT(opaque, 10000u);
  EXPECT_EQ(grey, opaque);
  // Without the halo the tile edges would differ: the check can fail.
  RgbaImage part(tile, tile);
  for (int y = 0; y < tile; ++y) std::copy_n(image.Pixel(tile, tile + y), 4 * tile, part.Pixel(0, y));
  dodger.Apply(tile, tile, &part);
  size_t edge_differ = 0;
  for (int y = 0; y < tile; ++y) edge_differ += !std::equal(part.Pixel(0, y), part.Pixel(0, y) + 4, whole.Pixel(tile, tile + y));
  EXPECT_GT(edge_differ, 0u);

  const Mesh mesh = LoadMesh(testing::SharedDataDir() / rotterdam.path);
  OrthoOptions ortho;
  ortho.view = OrthoViewSpec::Parse("facades");
  ortho.facades.max_planes = 1;
  ortho.gsd_m = 0.02;
  ortho.dodge = options;
  ortho.tile_px = 100;
  ortho.out_dir = testing::MakeTempDir("real_dodging_grey");
  const OrthoSummary summary = RunOrtho(mesh, "", Eigen::Vector3d::Zero(), ortho);
  ASSERT_EQ(summary.images.size(), 1u);
  const RgbaImage written = RasterFile::Open(summary.images[0].image)->Read(0, 0, summary.images[0].width_px,
                                                                            summary.images[0].height_px);
  size_t written_grey = 0, written_opaque = 0;
  for (size_t p = 0; p < written.rgba.size(); p += 4) {
    if (!written.rgba[p + 3]) continue;
    ++written_opaque;
    written_grey += written.rgba[p] == written.rgba[p + 1] && written.rgba[p + 1] == written.rgba[p + 2];
  }
  EXPECT_GT(written_opaque, 10000u);
  EXPECT_EQ(written_grey, written_opaque);
  const nlohmann::json sidecar = nlohmann::json::parse(ReadFile(summary.images[0].sidecar));
  const nlohmann::json& d = sidecar.at("dodge");
  EXPECT_EQ(d.at("method"), "wallis");
  EXPECT_EQ(d.at("grey"), true);
  EXPECT_DOUBLE_EQ(d.at("brightness").get<double>(), DodgeOptions{}.brightness);
  EXPECT_DOUBLE_EQ(d.at("contrast").get<double>(), DodgeOptions{}.contrast);
  EXPECT_DOUBLE_EQ(d.at("max_gain").get<double>(), DodgeOptions{}.max_gain);
  EXPECT_DOUBLE_EQ(d.at("grey_sigma_px").get<double>(), DodgeOptions{}.grey_sigma_px);
  EXPECT_EQ(d.at("window_px"), 64);
  EXPECT_LE(d.at("multiplier_range").at(1).get<double>(), DodgeOptions{}.max_gain + 1e-6);
  EXPECT_DOUBLE_EQ(sidecar.at("gsd_m").get<double>(), 0.02);
  EXPECT_EQ(sidecar.at("settings").at("tile_px"), 100);
}

}  // namespace
}  // namespace nook
