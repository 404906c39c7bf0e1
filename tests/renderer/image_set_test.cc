#include "renderer/image_set.h"

#include <gtest/gtest.h>

#include <exiv2/exiv2.hpp>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "core/error.h"
#include "core/pose.h"
#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;

class ImageSetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("image_set");
    // A 20 x 10 m wall facing south with a box in front of it.
    std::ofstream(dir_ / "wall.obj") << "v -10 10 0\nv 10 10 0\nv 10 10 10\nv -10 10 10\n"
                                        "v -2 6 0\nv 2 6 0\nv 2 6 4\nv -2 6 4\n"
                                        "f 1 2 3 4\nf 5 6 7 8\n";
    plan_.proxy.path = dir_ / "wall.obj";
    plan_.proxy.crs = "EPSG:32632";
    plan_.proxy.offset_m = Eigen::Vector3d(678050, 5403815, 370);
    plan_.camera = CameraPreset("dji_p4rtk");
    plan_.requirements.gsd_m = 0.005;
    plan_.stand_off_m = 18.24;
    plan_.mission = nlohmann::json::parse(R"({"flight": {"takeoff_m": [0, -20, 0]}})");
    for (int s = 0; s < 2; ++s) {
      Strip strip;
      strip.id = "o0_s0" + std::to_string(s);
      strip.object = 0;
      strip.kind = "facade";
      for (int k = 0; k < 3; ++k) {
        Viewpoint v;
        v.id = strip.id + "_v00" + std::to_string(k);
        v.position_m = Eigen::Vector3d(-4.0 + 4.0 * k, -8.0, 3.0 + 4.0 * s);
        v.heading_deg = 0;
        v.pitch_deg = s == 0 ? 0 : -10;
        v.target_m = v.position_m + 18 * ViewDirection(v.heading_deg, v.pitch_deg);
        v.distance_m = 18;
        strip.viewpoints.push_back(v);
      }
      plan_.strips.push_back(strip);
    }
  }

  ImageSetOptions Options(const std::string& name) const {
    ImageSetOptions options;
    options.out_dir = dir_ / name;
    options.width_px = 342;  // 1/16 of 5472
    options.render.backend = RenderBackend::kOsmesa;
    return options;
  }

  fs::path dir_;
  Plan plan_;
};

#define SKIP_WITHOUT_GL()                                                      \
  try {                                                                        \
    Renderer probe(Mesh{}, RenderOptions{RenderBackend::kOsmesa});             \
  } catch (const Error& error) {                                               \
    GTEST_SKIP() << "no OSMesa context: " << error.what();                     \
  }

TEST_F(ImageSetTest, WritesImagesModelAndMetadata) {
  SKIP_WITHOUT_GL();
  ImageSetOptions options = Options("set");
  options.depth = options.triangle_id = options.normal = true;
  const ImageSetSummary summary = RenderImageSet(plan_, options);
  EXPECT_EQ(summary.rendered, 6);
  EXPECT_EQ(summary.width_px, 342);
  EXPECT_EQ(summary.height_px, 228);
  const fs::path image = options.out_dir / "images" / "o0_s01_v002.jpg";
  ASSERT_TRUE(fs::exists(image));
  const cv::Mat color = cv::imread(image.string());
  EXPECT_EQ(color.cols, 342);
  const cv::Mat depth = cv::imread((options.out_dir / "depth" / "o0_s00_v001.tiff").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_32FC1);
  // The centre pixel of the middle camera of the lower strip sees the box face at y = 6: 14 m ahead.
  EXPECT_NEAR(depth.at<float>(114, 171), 14.0f, 0.01f);
  const cv::Mat ids = cv::imread((options.out_dir / "id" / "o0_s00_v001.tiff").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(ids.type(), CV_32SC1);
  EXPECT_GE(ids.at<int>(114, 171), 3);  // triangles 2, 3 (ids 3, 4) are the box

  // COLMAP text model: the camera at the rendered size, two lines per image.
  std::ifstream cameras(options.out_dir / "colmap" / "cameras.txt");
  std::string line, camera_line;
  while (std::getline(cameras, line)) if (!line.empty() && line[0] != '#') camera_line = line;
  EXPECT_EQ(camera_line.rfind("1 PINHOLE 342 228 228 228 171 114", 0), 0u) << camera_line;
  std::ifstream images(options.out_dir / "colmap" / "images.txt");
  int data_lines = 0;
  while (std::getline(images, line)) if (!line.empty() && line[0] != '#') ++data_lines;
  EXPECT_EQ(data_lines, 6);

  // EXIF GPS and DJI XMP, read back with exiv2.
  auto metadata = Exiv2::ImageFactory::open(image.string());
  metadata->readMetadata();
  Exiv2::XmpData& xmp = metadata->xmpData();
  EXPECT_EQ(xmp["Xmp.drone-dji.GimbalPitchDegree"].toString(), "-10.00");
  EXPECT_EQ(xmp["Xmp.drone-dji.GimbalYawDegree"].toString(), "+0.00");
  EXPECT_EQ(xmp["Xmp.drone-dji.RelativeAltitude"].toString(), "+7.000");
  EXPECT_NEAR(std::stod(xmp["Xmp.drone-dji.CalibratedFocalLength"].toString()), 228.0, 1e-3);
  const double latitude = std::stod(xmp["Xmp.drone-dji.GpsLatitude"].toString());
  EXPECT_NEAR(latitude, 48.7618, 1e-3);
  Exiv2::ExifData& exif = metadata->exifData();
  EXPECT_EQ(exif["Exif.GPSInfo.GPSLatitudeRef"].toString(), "N");
  EXPECT_EQ(exif["Exif.GPSInfo.GPSLatitude"].count(), 3u);

  EXPECT_TRUE(fs::exists(options.out_dir / "cameras.json"));
  EXPECT_TRUE(fs::exists(options.out_dir / "contact_sheet.jpg"));
  EXPECT_TRUE(fs::exists(options.out_dir / "overview.jpg"));
}

TEST_F(ImageSetTest, ResumesAndShards) {
  SKIP_WITHOUT_GL();
  ImageSetOptions options = Options("shards");
  options.overview = options.contact_sheet = false;
  options.shard_count = 2;
  options.shard_index = 1;
  EXPECT_EQ(RenderImageSet(plan_, options).rendered, 3);
  options.shard_index = 0;
  EXPECT_EQ(RenderImageSet(plan_, options).rendered, 3);
  // Everything is there now: a full run renders nothing.
  options.shard_count = 1;
  const ImageSetSummary again = RenderImageSet(plan_, options);
  EXPECT_EQ(again.rendered, 0);
  EXPECT_EQ(again.skipped, 6);
  int files = 0;
  for (const auto& entry : fs::directory_iterator(options.out_dir / "images")) {
    EXPECT_EQ(entry.path().filename().string().front(), 'o') << "temporary left behind: " << entry.path();
    ++files;
  }
  EXPECT_EQ(files, 6);
}

TEST_F(ImageSetTest, ColmapReadsTheModel) {
  SKIP_WITHOUT_GL();
  std::string output;
  if (testing::RunCommand("command -v colmap", &output) != 0) GTEST_SKIP() << "colmap not installed";
  ImageSetOptions options = Options("colmap");
  options.overview = options.contact_sheet = false;
  RenderImageSet(plan_, options);
  const fs::path converted = dir_ / "converted";
  fs::create_directories(converted);
  ASSERT_EQ(testing::RunCommand("colmap model_converter --input_path " + (options.out_dir / "colmap").string() +
                                    " --output_path " + converted.string() + " --output_type BIN",
                                &output), 0) << output;
  EXPECT_TRUE(fs::exists(converted / "images.bin"));
  // And back to text: the camera centres survive (C = -R^T t).
  const fs::path text = dir_ / "text";
  fs::create_directories(text);
  ASSERT_EQ(testing::RunCommand("colmap model_converter --input_path " + converted.string() + " --output_path " +
                                    text.string() + " --output_type TXT", &output), 0) << output;
  std::ifstream images(text / "images.txt");
  std::string line;
  int checked = 0;
  while (std::getline(images, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    int id;
    double qw, qx, qy, qz, tx, ty, tz;
    fields >> id >> qw >> qx >> qy >> qz >> tx >> ty >> tz;
    const Eigen::Matrix3d r = Eigen::Quaterniond(qw, qx, qy, qz).toRotationMatrix();
    const Eigen::Vector3d centre = -r.transpose() * Eigen::Vector3d(tx, ty, tz);
    std::string camera_id, name;
    fields >> camera_id >> name;
    const Viewpoint* match = nullptr;
    for (const Viewpoint* v : plan_.Viewpoints()) if (v->id + ".jpg" == name) match = v;
    ASSERT_NE(match, nullptr) << name;
    EXPECT_LT((centre - match->position_m).norm(), 1e-6);
    ++checked;
    std::getline(images, line);  // the points line
  }
  EXPECT_EQ(checked, 6);
}

TEST_F(ImageSetTest, BadOptionsAreNamed) {
  ImageSetOptions options = Options("bad");
  options.shard_index = 3;
  options.shard_count = 2;
  EXPECT_THROW(options.Validate(), InputError);
  options = Options("bad");
  options.strip = "no_such_strip";
  try {
    RenderImageSet(plan_, options);
    FAIL();
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("--strip no_such_strip"), std::string::npos);
  }
}

}  // namespace
}  // namespace nook
