// End-to-end ortho products: a textured checkerboard at known CRS coordinates read back with
// gdalinfo, world files, checker edges, tiled vs single-pass renders, facades of real models.
#include "ortho/ortho.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "core/mesh_io.h"
#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;

// The plate: x in [10, 14], y in [20, 23] (proxy frame), z = 2; 0.5 m checks, the south-west
// check black; CRS EPSG:32632 with the proxy origin at (500000, 5400000, 0).
constexpr double kX0 = 10, kY0 = 20, kX1 = 14, kY1 = 23, kCheck = 0.5, kGsd = 0.01;
const Eigen::Vector3d kOffset(500000, 5400000, 0);

bool BlackCheck(double x, double y) {
  return (static_cast<int>(std::floor((x - kX0) / kCheck)) + static_cast<int>(std::floor((y - kY0) / kCheck))) % 2 == 0;
}

fs::path WriteCheckerboard(const fs::path& dir, const std::array<Eigen::Vector3d, 4>& corners = {
    Eigen::Vector3d(kX0, kY0, 2), Eigen::Vector3d(kX1, kY0, 2), Eigen::Vector3d(kX1, kY1, 2),
    Eigen::Vector3d(kX0, kY1, 2)}) {
  // 64 texels per check; texture row 0 is the top (north) edge, OBJ v is up.
  const int px = 64, cols = 8, rows = 6;
  cv::Mat texture(rows * px, cols * px, CV_8UC3);
  for (int r = 0; r < texture.rows; ++r) {
    for (int c = 0; c < texture.cols; ++c) {
      const int check_x = c / px, check_y = (texture.rows - 1 - r) / px;
      const uint8_t value = (check_x + check_y) % 2 == 0 ? 0 : 255;
      texture.at<cv::Vec3b>(r, c) = cv::Vec3b(value, value, value);
    }
  }
  cv::imwrite((dir / "checker.png").string(), texture);
  std::ofstream mtl(dir / "plate.mtl");
  mtl << "newmtl checker\nKd 1 1 1\nmap_Kd checker.png\n";
  std::ofstream obj(dir / "plate.obj");
  obj.precision(12);
  obj << "mtllib plate.mtl\nusemtl checker\n";
  for (const Eigen::Vector3d& p : corners) obj << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
  obj << "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n";
  return dir / "plate.obj";
}

bool HaveContext(std::string* why) {
  try {
    Renderer probe(Mesh{}, RenderOptions{});
    return true;
  } catch (const Error& error) {
    *why = error.what();
    return false;
  }
}

#define REQUIRE_GL()                                                      \
  {                                                                       \
    std::string why;                                                      \
    if (!HaveContext(&why)) GTEST_SKIP() << "no GL context: " << why;     \
  }

RgbaImage ReadWhole(const fs::path& path) {
  auto file = RasterFile::Open(path);
  return file->Read(0, 0, file->width_px(), file->height_px());
}

double Luma(const RgbaImage& image, int x, int y) {
  const uint8_t* p = image.Pixel(x, y);
  return 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
}

TEST(Ortho, CheckerboardDomIsGeoreferencedToTheHundredthOfAPixel) {
  REQUIRE_GL();
  const fs::path dir = testing::MakeTempDir("ortho_checker");
  const Mesh mesh = LoadMesh(WriteCheckerboard(dir));
  OrthoOptions options;
  options.gsd_m = kGsd;
  options.out_dir = dir / "out";
  const OrthoSummary summary = RunOrtho(mesh, "EPSG:32632", kOffset, options);
  ASSERT_EQ(summary.images.size(), 1u);
  EXPECT_TRUE(summary.georeferenced);
  const OrthoImageResult& dom = summary.images[0];
  EXPECT_EQ(dom.width_px, 400);
  EXPECT_EQ(dom.height_px, 300);

  // What gdalinfo reads back.
  std::string output;
  ASSERT_EQ(testing::RunCommand("gdalinfo -json '" + dom.image.string() + "' 2>/dev/null", &output), 0) << output;
  const nlohmann::json info = nlohmann::json::parse(output);
  const std::vector<double> gt = info.at("geoTransform").get<std::vector<double>>();
  ASSERT_EQ(gt.size(), 6u);
  EXPECT_NE(info.dump().find("32632"), std::string::npos) << "CRS missing";
  EXPECT_EQ(info.at("bands").size(), 4u);
  EXPECT_EQ(info["bands"][3].value("colorInterpretation", ""), "Alpha");
  double worst_px = 0;
  for (int r = 0; r < dom.height_px; r += 37) {
    for (int c = 0; c < dom.width_px; c += 41) {
      const double x = gt[0] + (c + 0.5) * gt[1] + (r + 0.5) * gt[2];
      const double y = gt[3] + (c + 0.5) * gt[4] + (r + 0.5) * gt[5];
      const double x_expected = kOffset.x() + kX0 + (c + 0.5) * kGsd;
      const double y_expected = kOffset.y() + kY1 - (r + 0.5) * kGsd;
      worst_px = std::max({worst_px, std::abs(x - x_expected) / kGsd, std::abs(y - y_expected) / kGsd});
    }
  }
  std::printf("gdalinfo geotransform: %.6f %.6f %.1f %.6f %.1f %.6f; worst pixel-centre error %.2e px\n", gt[0], gt[1],
              gt[2], gt[3], gt[4], gt[5], worst_px);
  EXPECT_LT(worst_px, 0.01);

  // The world file: the centre of the upper-left pixel.
  std::ifstream world(dom.world_file);
  double a, d, b, e, cc, f;
  ASSERT_TRUE(world >> a >> d >> b >> e >> cc >> f) << dom.world_file;
  EXPECT_NEAR(a, kGsd, 1e-12);
  EXPECT_NEAR(e, -kGsd, 1e-12);
  EXPECT_NEAR(d, 0, 1e-15);
  EXPECT_NEAR(b, 0, 1e-15);
  EXPECT_LT(std::abs(cc - (kOffset.x() + kX0 + 0.5 * kGsd)) / kGsd, 0.01);
  EXPECT_LT(std::abs(f - (kOffset.y() + kY1 - 0.5 * kGsd)) / kGsd, 0.01);

  // Every check has the right colour at its centre (north up, not mirrored) ...
  const RgbaImage image = ReadWhole(dom.image);
  for (int iy = 0; iy < 6; ++iy) {
    for (int ix = 0; ix < 8; ++ix) {
      const double x = kX0 + (ix + 0.5) * kCheck, y = kY0 + (iy + 0.5) * kCheck;
      const int c = static_cast<int>((x - kX0) / kGsd), r = static_cast<int>((kY1 - y) / kGsd);
      EXPECT_EQ(Luma(image, c, r) < 128, BlackCheck(x, y)) << "check " << ix << "," << iy;
      EXPECT_EQ(image.Pixel(c, r)[3], 255);
    }
  }
  // ... and every check edge lies within 0.5 px of x = 10 + k/2 (the 50 % crossing along rows).
  double worst_edge = 0;
  int edges = 0;
  for (int r = 25; r < dom.height_px; r += 50) {
    for (int c = 0; c + 1 < dom.width_px; ++c) {
      const double l0 = Luma(image, c, r), l1 = Luma(image, c + 1, r);
      if ((l0 < 128) == (l1 < 128)) continue;
      const double crossing = c + 0.5 + (128 - l0) / (l1 - l0);  // in pixel coordinates (corner = 0)
      const double expected = std::round(crossing / (kCheck / kGsd)) * (kCheck / kGsd);
      worst_edge = std::max(worst_edge, std::abs(crossing - expected));
      ++edges;
    }
  }
  std::printf("%d vertical check edges, worst offset %.3f px\n", edges, worst_edge);
  EXPECT_EQ(edges, 6 * 7);
  EXPECT_LT(worst_edge, 0.5);
}

TEST(Ortho, WithoutCrsWritesALocalGeoTiffAndSaysSo) {
  REQUIRE_GL();
  const fs::path dir = testing::MakeTempDir("ortho_local");
  const Mesh mesh = LoadMesh(WriteCheckerboard(dir));
  OrthoOptions options;
  options.gsd_m = 0.05;
  options.out_dir = dir / "out";
  const OrthoSummary summary = RunOrtho(mesh, "", Eigen::Vector3d::Zero(), options);
  EXPECT_FALSE(summary.georeferenced);
  EXPECT_NE(summary.message.find("local"), std::string::npos);
  ASSERT_EQ(summary.images.size(), 1u);
  EXPECT_TRUE(fs::exists(summary.images[0].world_file));
  EXPECT_EQ(fs::path(summary.images[0].world_file).extension(), ".tfw");
  const std::array<double, 6> gt = RasterFile::Open(summary.images[0].image)->GeoTransform();
  EXPECT_NEAR(gt[0], kX0, 1e-9);
  EXPECT_NEAR(gt[3], kY1, 1e-9);
}

TEST(Ortho, TiledAndSinglePassRendersAreIdentical) {
  REQUIRE_GL();
  const fs::path dir = testing::MakeTempDir("ortho_tiles");
  const Mesh mesh = LoadMesh(WriteCheckerboard(dir));
  // A 0.0137 m grid puts check edges at arbitrary sub-pixel positions (anti-aliased pixels).
  const OrthoGrid grid = MakeDomGrid(mesh, kOffset, 0.0137, PlaneExtent{9.7, 19.8, 14.3, 23.1});
  const Renderer renderer(mesh, RenderOptions{RenderBackend::kAuto, false});
  const RgbaImage single = RenderOrthoImage(renderer, grid, 4096);
  ASSERT_EQ(single.width, grid.width_px);
  for (int tile : {64, 100, 257}) {
    const RgbaImage tiled = RenderOrthoImage(renderer, grid, tile);
    size_t differing = 0;
    int worst = 0;
    for (size_t i = 0; i < single.rgba.size(); ++i) {
      const int diff = std::abs(int(single.rgba[i]) - int(tiled.rgba[i]));
      differing += diff != 0;
      worst = std::max(worst, diff);
    }
    std::printf("tile %d px: %zu of %zu samples differ (max %d)\n", tile, differing, single.rgba.size(), worst);
    EXPECT_EQ(differing, 0u) << "tile " << tile;
  }
  // Through the whole pipeline with Wallis dodging: files identical pixel for pixel.
  OrthoOptions options;
  options.gsd_m = 0.0137;
  options.dodge.method = DodgeMethod::kWallis;
  options.out_dir = dir / "single";
  const OrthoSummary a = RunOrtho(mesh, "EPSG:32632", kOffset, options);
  options.tile_px = 96;
  options.out_dir = dir / "tiled";
  const OrthoSummary b = RunOrtho(mesh, "EPSG:32632", kOffset, options);
  const RgbaImage ia = ReadWhole(a.images[0].image), ib = ReadWhole(b.images[0].image);
  ASSERT_EQ(ia.width, ib.width);
  EXPECT_TRUE(ia.rgba == ib.rgba);
}

TEST(Ortho, OutputsWiderThanTheGlLimitAreTiledExactly) {
  REQUIRE_GL();
  const fs::path dir = testing::MakeTempDir("ortho_wide");
  const Mesh mesh = LoadMesh(WriteCheckerboard(dir));
  OrthoOptions options;
  options.gsd_m = 0.0002;                                // 20000 px across the 4 m plate
  options.extent = PlaneExtent{kX0, 21.6, kX1, 21.7};  // a 500 px high strip inside a row of checks
  options.out_dir = dir / "out";
  const OrthoSummary summary = RunOrtho(mesh, "EPSG:32632", kOffset, options);
  ASSERT_EQ(summary.images.size(), 1u);
  ASSERT_EQ(summary.images[0].width_px, 20000);
  ASSERT_EQ(summary.images[0].height_px, 500);
  auto file = RasterFile::Open(summary.images[0].image);
  const RgbaImage row = file->Read(0, 250, 20000, 1);
  // Check edges every 2500 px (0.5 m), exact to half a pixel, none elsewhere (tile seams included).
  // A texel spans 39 px here and GL filters in linear light: find the 50 % crossing of linear
  // intensity. The outer 50 px are left out: the texture wraps (GL_REPEAT) in its last half texel.
  auto linear = [&](int c) {
    const double v = Luma(row, c, 0) / 255.0;
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
  };
  int edges = 0;
  for (int c = 50; c + 1 < row.width - 50; ++c) {
    const double l0 = linear(c), l1 = linear(c + 1);
    if ((l0 < 0.5) == (l1 < 0.5)) continue;
    const double crossing = c + 0.5 + (0.5 - l0) / (l1 - l0);
    EXPECT_NEAR(crossing, std::round(crossing / 2500) * 2500, 0.5) << "column " << c;
    ++edges;
  }
  EXPECT_EQ(edges, 7);
  for (int c = 0; c < row.width; c += 997) EXPECT_EQ(row.Pixel(c, 0)[3], 255) << c;
}

TEST(Ortho, JpegInTiffWithOverviewsAndAMask) {
  REQUIRE_GL();
  const fs::path dir = testing::MakeTempDir("ortho_jpeg");
  const Mesh mesh = LoadMesh(WriteCheckerboard(dir));
  OrthoOptions options;
  options.gsd_m = 0.005;
  options.extent = PlaneExtent{9, 19, 15, 24};  // 1 m of nothing around the plate
  options.tiff.compression = TiffCompression::kJpeg;
  options.overviews = true;
  options.out_dir = dir / "out";
  const OrthoSummary summary = RunOrtho(mesh, "EPSG:32632", kOffset, options);
  ASSERT_EQ(summary.images.size(), 1u);
  std::string output;
  ASSERT_EQ(testing::RunCommand("gdalinfo -json '" + summary.images[0].image.string() + "' 2>/dev/null", &output), 0);
  const nlohmann::json info = nlohmann::json::parse(output);
  EXPECT_EQ(info["metadata"]["IMAGE_STRUCTURE"].value("COMPRESSION", ""), "YCbCr JPEG");
  EXPECT_EQ(info["bands"].size(), 3u);
  EXPECT_GE(info["bands"][0]["overviews"].size(), 3u);
  EXPECT_EQ(info["bands"][0]["mask"]["flags"][0], "PER_DATASET");
  const RgbaImage image = ReadWhole(summary.images[0].image);
  EXPECT_EQ(image.Pixel(10, 10)[3], 0);    // outside the plate
  EXPECT_EQ(image.Pixel(600, 500)[3], 255);  // on it
}

TEST(Ortho, CommandLineWritesTheProducts) {
  REQUIRE_GL();
  const fs::path binary = testing::NookBinary();
  if (binary.empty() || !fs::exists(binary)) GTEST_SKIP() << "nook binary not built";
  const fs::path dir = testing::MakeTempDir("ortho_cli");
  WriteCheckerboard(dir);
  std::ofstream(dir / "mission.json") << R"({
    "proxy": {"path": "plate.obj", "offset_m": [500000, 5400000, 0], "crs": "EPSG:32632"},
    "camera": {"preset": "dji_p4rtk"}, "requirements": {"gsd_m": 0.02}, "objects": [{"type": "auto"}],
    "ortho": {"dodge": {"method": "mask"}}})";
  std::string output;
  ASSERT_EQ(testing::RunCommand(binary.string() + " ortho '" + (dir / "mission.json").string() + "' --out '" +
                                    (dir / "out").string() + "' --gsd 0.01 --tile-px 128",
                                &output),
            0)
      << output;
  EXPECT_TRUE(fs::exists(dir / "out/dom.tif")) << output;
  EXPECT_TRUE(fs::exists(dir / "out/dom.tfw"));
  const nlohmann::json sidecar = nlohmann::json::parse(ReadFile(dir / "out/dom.json"));
  EXPECT_EQ(sidecar["dodge"]["method"], "mask");
  EXPECT_EQ(sidecar["width_px"], 400);
  EXPECT_NE(testing::RunCommand(binary.string() + " ortho '" + (dir / "mission.json").string() + "' --out '" +
                                    (dir / "bad").string() + "' --view top",
                                &output),
            0);
  EXPECT_NE(output.find("--view"), std::string::npos) << output;
}

TEST(Ortho, VerticalCheckerboardFacadeIsExactInFacadeCoordinates) {
  REQUIRE_GL();
  // The same 4 x 3 m board standing upright, facing azimuth 120 deg: u runs along U = Z x n.
  const double facing = 120 * M_PI / 180;
  const Eigen::Vector3d n(std::sin(facing), std::cos(facing), 0), up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d u_dir = up.cross(n), a(10, 20, 5);
  const fs::path dir = testing::MakeTempDir("ortho_vertical");
  const Mesh mesh = LoadMesh(WriteCheckerboard(dir, {a, a + 4 * u_dir, a + 4 * u_dir + 3 * up, a + 3 * up}));
  OrthoOptions options;
  options.gsd_m = kGsd;
  options.view = OrthoViewSpec::Parse("facades");
  options.out_dir = dir / "out";
  const OrthoSummary summary = RunOrtho(mesh, "EPSG:32632", kOffset, options);
  ASSERT_EQ(summary.images.size(), 1u);
  const OrthoImageResult& facade = summary.images[0];
  EXPECT_EQ(facade.width_px, 400);
  EXPECT_EQ(facade.height_px, 300);
  const nlohmann::json sidecar = nlohmann::json::parse(ReadFile(facade.sidecar));
  EXPECT_NEAR(sidecar["plane"]["facing_deg"].get<double>(), 120.0, 1e-5);  // float32 vertices
  EXPECT_NEAR(sidecar["plane"]["u_axis"][0].get<double>(), u_dir.x(), 1e-7);
  EXPECT_NEAR(sidecar["plane"]["origin_crs_m"][0].get<double>(), kOffset.x() + a.x(), 1e-6);
  // World file (pixel centres) in facade metres: u from the left end, v = CRS height.
  std::ifstream world(facade.world_file);
  double wa, wd, wb, we, wc, wf;
  ASSERT_TRUE(world >> wa >> wd >> wb >> we >> wc >> wf);
  EXPECT_NEAR(wc, 0.5 * kGsd, 1e-12);
  EXPECT_NEAR(wf, 8.0 - 0.5 * kGsd, 1e-9);
  const cv::Mat png = cv::imread(facade.image.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(png.cols, 400);
  auto luma = [&](int c, int r) {
    const cv::Vec4b p = png.at<cv::Vec4b>(r, c);  // BGRA
    return 0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2];
  };
  for (int iv = 0; iv < 6; ++iv) {
    for (int iu = 0; iu < 8; ++iu) {
      const double u = (iu + 0.5) * kCheck, v = 5 + (iv + 0.5) * kCheck;
      const int c = static_cast<int>((u - (wc - 0.5 * wa)) / wa), r = static_cast<int>((v - (wf - 0.5 * we)) / we);
      EXPECT_EQ(luma(c, r) < 128, (iu + iv) % 2 == 0) << "check " << iu << "," << iv;
    }
  }
  double worst = 0;
  int edges = 0;
  for (int r = 25; r < 300; r += 50) {
    for (int c = 0; c + 1 < 400; ++c) {
      const double l0 = luma(c, r), l1 = luma(c + 1, r);
      if ((l0 < 128) == (l1 < 128)) continue;
      const double crossing = c + 0.5 + (128 - l0) / (l1 - l0);
      worst = std::max(worst, std::abs(crossing - std::round(crossing / 50) * 50));
      ++edges;
    }
  }
  std::printf("vertical facade: %d check edges, worst offset %.3f px\n", edges, worst);
  EXPECT_EQ(edges, 42);
  EXPECT_LT(worst, 0.5);
}

// Facade images of real models are metres / gsd wide and high, facing the right way.
void CheckFacades(const fs::path& model, double gsd) {
  const Mesh mesh = LoadMesh(model);
  const fs::path dir = testing::MakeTempDir("ortho_facades_" + model.stem().string());
  OrthoOptions options;
  options.gsd_m = gsd;
  options.view = OrthoViewSpec::Parse("facades");
  options.out_dir = dir;
  options.grid_m = 1.0;
  options.scale_bar = true;
  options.dodge.method = DodgeMethod::kWallis;
  const std::vector<FacadePlane> planes = DetectFacadePlanes(mesh, options.facades);
  ASSERT_GE(planes.size(), 2u) << model;
  const OrthoSummary summary = RunOrtho(mesh, "", Eigen::Vector3d::Zero(), options);
  ASSERT_EQ(summary.images.size(), planes.size());
  for (size_t i = 0; i < planes.size(); ++i) {
    const OrthoImageResult& image = summary.images[i];
    const double width_m = planes[i].u_max_m - planes[i].u_min_m, height_m = planes[i].z_max_m - planes[i].z_min_m;
    std::printf("%s %s: facing %.1f deg, offset %.2f m, %.1f m2, %.2f x %.2f m -> %d x %d px\n",
                model.stem().c_str(), image.name.c_str(), planes[i].facing_deg, planes[i].normal.dot(planes[i].point_m),
                planes[i].area_m2, width_m, height_m, image.width_px, image.height_px);
    // The extent snaps outwards to the pixel grid (so the geotransform holds exactly): each side
    // holds metres / gsd pixels, plus less than one at each end.
    EXPECT_GE(image.width_px, width_m / gsd - 1e-6) << image.name;
    EXPECT_LT(image.width_px, width_m / gsd + 2.0) << image.name;
    EXPECT_GE(image.height_px, height_m / gsd - 1e-6) << image.name;
    EXPECT_LT(image.height_px, height_m / gsd + 2.0) << image.name;
    const cv::Mat png = cv::imread(image.image.string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(png.cols, image.width_px);
    ASSERT_EQ(png.rows, image.height_px);
    EXPECT_EQ(png.channels(), 4);
    EXPECT_TRUE(fs::exists(image.world_file)) << image.world_file;
    const nlohmann::json sidecar = nlohmann::json::parse(ReadFile(image.sidecar));
    EXPECT_DOUBLE_EQ(sidecar.at("pixel_size_m").get<double>(), gsd);
    EXPECT_NEAR(sidecar["plane"]["facing_deg"].get<double>(), planes[i].facing_deg, 1e-6);
    // The facade's own triangles show (nothing in front of the image plane hides them).
    std::vector<cv::Mat> channels;
    cv::split(png, channels);
    const double opaque_m2 = cv::countNonZero(channels[3]) * gsd * gsd;
    EXPECT_GT(opaque_m2, 0.9 * planes[i].area_m2) << image.name;
  }
  // The whole-model elevation looking north: projected extent / gsd.
  options.view = OrthoViewSpec::Parse("facade:0");
  options.grid_m = 0;
  options.scale_bar = false;
  const OrthoSummary north = RunOrtho(mesh, "", Eigen::Vector3d::Zero(), options);
  Eigen::Vector3d lo, hi;
  MeshBounds(mesh, &lo, &hi);
  EXPECT_LE(std::abs(north.images[0].width_px - (hi.x() - lo.x()) / gsd), 1.0);
  EXPECT_LE(std::abs(north.images[0].height_px - (hi.z() - lo.z()) / gsd), 1.0);
}

TEST(Ortho, FacadesOfRotterdamTwoBuildings) {
  NOOK_REQUIRE_SHARED_DATA();
  REQUIRE_GL();
  CheckFacades(testing::SharedDataDir() / "rotterdam_textured/specs_twobuildings/two-buildings-textures/twobuildings_t.obj",
               0.05);
}

TEST(Ortho, FacadesOfAnIngolstadtHouse) {
  NOOK_REQUIRE_SHARED_DATA();
  REQUIRE_GL();
  CheckFacades(testing::SharedDataDir() / "ingolstadt_lod3/4018115/4018115.obj", 0.02);
}

}  // namespace
}  // namespace nook
