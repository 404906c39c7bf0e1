// Dodging on a synthetic illumination gradient (closed-form scene: a checkerboard whose 64 x 64
// blocks all have the same mean, lit by a linear gradient), grids, views and world files.
#include "ortho/dodging.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "ortho/ortho_view.h"
#include "ortho/raster_io.h"

namespace nook {
namespace {

// 16 px checks of luma 50 / 200 with a faint texture, times gain(x, y) = 0.45 .. 1.0.
void MakeScene(int size, RgbaImage* unlit, RgbaImage* lit) {
  *unlit = RgbaImage(size, size);
  *lit = RgbaImage(size, size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const double base = ((x / 16 + y / 16) % 2 ? 200.0 : 50.0) + 6.0 * std::sin(0.9 * x) * std::cos(0.7 * y);
      const double gain = 0.45 + 0.55 * (x + y) / (2.0 * (size - 1));
      for (int c = 0; c < 3; ++c) {
        unlit->Pixel(x, y)[c] = static_cast<uint8_t>(std::lround(base));
        lit->Pixel(x, y)[c] = static_cast<uint8_t>(std::lround(base * gain));
      }
      unlit->Pixel(x, y)[3] = lit->Pixel(x, y)[3] = 255;
    }
  }
}

class DodgingTest : public ::testing::TestWithParam<DodgeMethod> {};

TEST_P(DodgingTest, RemovesIlluminationGradientAndKeepsEdges) {
  RgbaImage unlit, lit;
  MakeScene(1024, &unlit, &lit);
  DodgeOptions options;
  options.method = GetParam();
  const ImageStatistics before = ComputeStatistics(lit);
  const RgbaImage dodged = DodgeImage(lit, options);
  const ImageStatistics after = ComputeStatistics(dodged);
  const double reduction = 1.0 - after.block_mean_std / before.block_mean_std;
  const double correlation = GradientMagnitudeCorrelation(dodged, unlit);
  std::printf("%s: block-mean std %.2f -> %.2f (-%.1f %%), gradient energy %.1f -> %.1f, "
              "gradient correlation with unlit %.4f (lit: %.4f)\n",
              DodgeMethodName(GetParam()), before.block_mean_std, after.block_mean_std, 100 * reduction,
              before.gradient_energy, after.gradient_energy, correlation, GradientMagnitudeCorrelation(lit, unlit));
  EXPECT_GT(before.block_mean_std, 10.0);
  // b evens the block means by b: the default (0.75) takes out about three quarters; b = 1 all.
  EXPECT_GE(reduction, 0.9 * options.brightness);
  EXPECT_GT(correlation, 0.9);
  const double expected_mean = options.brightness * options.target_mean + (1 - options.brightness) * before.mean_luminance;
  EXPECT_NEAR(after.mean_luminance, expected_mean, 5.0);
  options.brightness = 1.0;
  const ImageStatistics full = ComputeStatistics(DodgeImage(lit, options));
  std::printf("%s, b = 1: block-mean std %.2f -> %.2f\n", DodgeMethodName(GetParam()), before.block_mean_std,
              full.block_mean_std);
  EXPECT_LE(full.block_mean_std, 0.2 * before.block_mean_std);
  EXPECT_NEAR(full.mean_luminance, options.target_mean, 5.0);
}

TEST(Dodging, GainIsCappedAndBalancingMovesTheBrightnessOnly) {
  // A dark, nearly flat block (luma 20 +- 2): the old form stretched it by up to c / (1 - c).
  RgbaImage dark(128, 128);
  for (int y = 0; y < 128; ++y) {
    for (int x = 0; x < 128; ++x) {
      uint8_t* p = dark.Pixel(x, y);
      p[0] = p[1] = p[2] = static_cast<uint8_t>(20 + ((x + y) % 2 ? 2 : -2));
      p[3] = 255;
    }
  }
  DodgeOptions options;
  options.method = DodgeMethod::kWallis;
  LuminanceGrid grid(128, 128);
  grid.Add(0, 0, dark);
  const Dodger dodger(options, grid, 2.0);
  EXPECT_NEAR(dodger.max_multiplier(), options.max_gain, 1e-6);  // capped, and the gain 2 is not in it
  RgbaImage out = dark;
  dodger.Apply(0, 0, &out);
  const int step = int(out.Pixel(1, 0)[0]) - int(out.Pixel(0, 0)[0]);
  EXPECT_NEAR(step, 4 * options.max_gain, 1.0);  // the 4-level checker grows by max_gain at most
  // Mean: b m_t + (1 - b) g m_l = 0.75 * 127 + 0.25 * 2 * 20 = 105.25.
  EXPECT_NEAR(ComputeStatistics(out).mean_luminance, 105.25, 1.0);
}

TEST_P(DodgingTest, TilesMatchTheWholeImage) {
  RgbaImage unlit, lit;
  MakeScene(300, &unlit, &lit);
  DodgeOptions options;
  options.method = GetParam();
  const RgbaImage whole = DodgeImage(lit, options);
  LuminanceGrid grid(lit.width, lit.height);
  grid.Add(0, 0, lit);
  const Dodger dodger(options, grid);
  const int tile = 70;  // not a multiple of the cells: coefficients come from the global grid
  for (int y0 = 0; y0 < lit.height; y0 += tile) {
    for (int x0 = 0; x0 < lit.width; x0 += tile) {
      RgbaImage part(std::min(tile, lit.width - x0), std::min(tile, lit.height - y0));
      for (int y = 0; y < part.height; ++y) std::copy_n(lit.Pixel(x0, y0 + y), 4 * part.width, part.Pixel(0, y));
      dodger.Apply(x0, y0, &part);
      for (int y = 0; y < part.height; ++y) {
        ASSERT_TRUE(std::equal(part.Pixel(0, y), part.Pixel(0, y) + 4 * part.width, whole.Pixel(x0, y0 + y)))
            << "tile " << x0 << "," << y0 << " row " << y;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, DodgingTest, ::testing::Values(DodgeMethod::kWallis, DodgeMethod::kMask),
                         [](const auto& info) { return std::string(DodgeMethodName(info.param)); });

TEST(Dodging, TransparentPixelsStayTransparentAndOptionsAreChecked) {
  RgbaImage image(64, 64);
  for (int x = 0; x < 32; ++x) {
    for (int y = 0; y < 64; ++y) image.Pixel(x, y)[0] = image.Pixel(x, y)[1] = image.Pixel(x, y)[2] = 90, image.Pixel(x, y)[3] = 255;
  }
  DodgeOptions options;
  options.method = DodgeMethod::kWallis;
  const RgbaImage out = DodgeImage(image, options);
  EXPECT_EQ(out.Pixel(40, 10)[0], 0);
  EXPECT_EQ(out.Pixel(40, 10)[3], 0);
  options.contrast = 1.5;
  EXPECT_THROW(options.Validate(), InputError);
  EXPECT_THROW(ParseDodgeMethod("gauss"), InputError);
}

TEST(Dodging, BalanceGainsEqualiseImageMeans) {
  RgbaImage dark(32, 32), bright(32, 32);
  for (size_t i = 0; i < dark.rgba.size(); i += 4) {
    dark.rgba[i] = dark.rgba[i + 1] = dark.rgba[i + 2] = 60, dark.rgba[i + 3] = 255;
    bright.rgba[i] = bright.rgba[i + 1] = bright.rgba[i + 2] = 120, bright.rgba[i + 3] = 255;
  }
  LuminanceGrid a(32, 32), b(32, 32);
  a.Add(0, 0, dark);
  b.Add(0, 0, bright);
  const std::vector<double> gains = BalanceGains({&a, &b}, DodgeOptions{});
  EXPECT_NEAR(gains[0] * 60, 90, 0.5);
  EXPECT_NEAR(gains[1] * 120, 90, 0.5);
}

TEST(OrthoView, ParsesViews) {
  EXPECT_EQ(OrthoViewSpec::Parse("dom").kind, OrthoViewKind::kDom);
  EXPECT_EQ(OrthoViewSpec::Parse("facades").kind, OrthoViewKind::kFacades);
  const OrthoViewSpec facade = OrthoViewSpec::Parse("facade:-90");
  EXPECT_EQ(facade.kind, OrthoViewKind::kFacade);
  EXPECT_DOUBLE_EQ(facade.azimuth_deg, 270.0);
  EXPECT_THROW(OrthoViewSpec::Parse("facade:east"), InputError);
  EXPECT_THROW(OrthoViewSpec::Parse("top"), InputError);
}

// A 10 x 6 x 8 m box: four walls facing N, E, S, W.
Mesh Box() {
  Mesh mesh;
  mesh.origin_m = Eigen::Vector3d(500000, 5400000, 100);
  mesh.materials.push_back(Material{"wall"});
  mesh.groups = {"box"};
  const double x0 = 2, x1 = 12, y0 = 3, y1 = 9, z0 = 0, z1 = 8;
  auto quad = [&](Eigen::Vector3d a, Eigen::Vector3d b, Eigen::Vector3d c, Eigen::Vector3d d) {
    const int base = mesh.NumVertices();
    for (const Eigen::Vector3d& p : {a, b, c, d}) mesh.positions.push_back(p.cast<float>());
    mesh.triangles.push_back({base, base + 1, base + 2});
    mesh.triangles.push_back({base, base + 2, base + 3});
    mesh.triangle_material.insert(mesh.triangle_material.end(), 2, 0);
    mesh.triangle_group.insert(mesh.triangle_group.end(), 2, 0);
  };
  using V = Eigen::Vector3d;
  quad(V(x0, y0, z0), V(x1, y0, z0), V(x1, y0, z1), V(x0, y0, z1));  // south wall, normal -Y
  quad(V(x1, y0, z0), V(x1, y1, z0), V(x1, y1, z1), V(x1, y0, z1));  // east, +X
  quad(V(x1, y1, z0), V(x0, y1, z0), V(x0, y1, z1), V(x1, y1, z1));  // north, +Y
  quad(V(x0, y1, z0), V(x0, y0, z0), V(x0, y0, z1), V(x0, y1, z1));  // west, -X
  quad(V(x0, y0, z1), V(x1, y0, z1), V(x1, y1, z1), V(x0, y1, z1));  // roof
  return mesh;
}

TEST(OrthoView, DetectsTheFourWallsOfABox) {
  const std::vector<FacadePlane> planes = DetectFacadePlanes(Box());
  ASSERT_EQ(planes.size(), 4u);
  EXPECT_NEAR(planes[0].area_m2, 80.0, 1e-3);  // the long walls first
  EXPECT_NEAR(planes[1].area_m2, 80.0, 1e-3);
  std::vector<double> facing;
  for (const FacadePlane& p : planes) facing.push_back(std::lround(p.facing_deg) % 360);
  std::sort(facing.begin(), facing.end());
  EXPECT_EQ(facing, (std::vector<double>{0, 90, 180, 270}));
  for (const FacadePlane& p : planes) {
    const OrthoGrid grid = MakeFacadePlaneGrid(p, Eigen::Vector3d(0, 0, 0), 0.02, 1.0, 20.0);
    const double length = std::abs(p.facing_deg - 90) < 1 || std::abs(p.facing_deg - 270) < 1 ? 6.0 : 10.0;
    EXPECT_EQ(grid.width_px, std::lround(length / 0.02)) << p.facing_deg;
    EXPECT_EQ(grid.height_px, std::lround(8.0 / 0.02));
    EXPECT_NEAR(grid.n_axis().dot(p.normal), 1.0, 1e-9);  // looking at the facade from outside
  }
}

TEST(OrthoView, GridsAreSnappedAndWorldFilesUsePixelCentres) {
  const Mesh box = Box();
  const OrthoGrid dom = MakeDomGrid(box, Eigen::Vector3d(1000.003, 2000, 0), 0.05,
                                    PlaneExtent{500001.98, 5400002.51, 500012.02, 5400009.0});
  // CRS x0 = 501001.983 -> 501001.95, x1 = 501012.023 -> 501012.05: 202 columns.
  EXPECT_NEAR(dom.u0_m, 501001.95, 1e-9);
  EXPECT_EQ(dom.width_px, 202);
  EXPECT_NEAR(dom.v1_m, 5402009.0, 1e-9);
  EXPECT_EQ(dom.height_px, 130);
  EXPECT_NEAR(std::remainder(dom.u0_m, 0.05), 0.0, 1e-6);
  // The renderer's pixel (0, 0) corner is the geotransform's corner.
  const OrthographicView view = dom.View();
  EXPECT_NEAR(view.corner_m.x() + 1000.003, dom.u0_m, 1e-9);
  EXPECT_NEAR(view.corner_m.y() + 2000, dom.v1_m, 1e-9);
  const std::string world = WorldFileText(dom.GeoTransform());
  double a, d, b, e, c, f;
  ASSERT_EQ(std::sscanf(world.c_str(), "%lf %lf %lf %lf %lf %lf", &a, &d, &b, &e, &c, &f), 6);
  EXPECT_DOUBLE_EQ(a, 0.05);
  EXPECT_DOUBLE_EQ(e, -0.05);
  EXPECT_NEAR(c, 501001.975, 1e-9);
  EXPECT_NEAR(f, 5402008.975, 1e-9);
  // Facade 0 (looking north) sees the south wall: u = east, v = up.
  const OrthoGrid facade = MakeFacadeGrid(box, Eigen::Vector3d::Zero(), 0.0, 0.1);
  EXPECT_NEAR(facade.u_axis.x(), 1.0, 1e-12);
  EXPECT_NEAR(facade.n_axis().y(), -1.0, 1e-12);
  EXPECT_EQ(facade.width_px, 100);
  EXPECT_EQ(facade.height_px, 80);
  EXPECT_NEAR(facade.v1_m, 108.0, 1e-9);  // CRS height of the roof
}

}  // namespace
}  // namespace nook
