#include "core/camera.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace nook {
namespace {

TEST(CameraTest, P4RtkPresetHasTheVendorGeometry) {
  const Camera camera = CameraPreset("dji_p4rtk");
  EXPECT_DOUBLE_EQ(camera.sensor_width_mm, 13.2);
  EXPECT_DOUBLE_EQ(camera.sensor_height_mm, 8.8);
  EXPECT_EQ(camera.width_px, 5472);
  EXPECT_EQ(camera.height_px, 3648);
  EXPECT_NEAR(camera.FocalPx(), 3648.0, 1e-9);
  EXPECT_NEAR(camera.FxPx(), camera.FyPx(), 1e-9);
  EXPECT_DOUBLE_EQ(camera.cx_px, 2736.0);
  EXPECT_DOUBLE_EQ(camera.cy_px, 1824.0);
}

TEST(CameraTest, GsdAndDistanceAreInverse) {
  const Camera camera = CameraPreset("dji_p4rtk");
  // formats.md: GSD 2.74 cm at 100 m, 1.37 mm at 5 m; the paper's d = f_px * GSD.
  EXPECT_NEAR(camera.GsdAtDistance(100.0), 0.0274, 5e-5);
  EXPECT_NEAR(camera.GsdAtDistance(5.0), 0.00137, 5e-6);
  EXPECT_NEAR(camera.DistanceForGsd(0.005), 18.24, 1e-9);
  for (double d : {1.0, 7.5, 42.0}) EXPECT_NEAR(camera.DistanceForGsd(camera.GsdAtDistance(d)), d, 1e-12);
  const Eigen::Vector2d footprint = camera.FootprintAtDistance(18.24);
  EXPECT_NEAR(footprint.x(), 0.005 * 5472, 1e-9);
  EXPECT_NEAR(footprint.y(), 0.005 * 3648, 1e-9);
}

TEST(CameraTest, OtherPresets) {
  const Camera m3e = CameraPreset("dji_m3e");
  EXPECT_NEAR(m3e.FxPx(), 12.29 / (17.3 / 5280), 1e-9);
  const Camera p1 = CameraPreset("dji_p1_35mm");
  EXPECT_EQ(p1.width_px, 8192);
  EXPECT_NEAR(p1.FxPx(), 35.0 / (35.9 / 8192), 1e-9);
}

TEST(CameraTest, UnknownPresetNamesTheKnownOnes) {
  try {
    CameraPreset("dji_p5");
    FAIL() << "no throw";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("dji_p5"), std::string::npos);
    EXPECT_NE(std::string(error.what()).find("dji_p4rtk"), std::string::npos);
  }
}

TEST(CameraTest, ProjectionAndPixelRayRoundTrip) {
  Camera camera = CameraPreset("dji_p4rtk");
  camera.cx_px = 2700.25;
  camera.cy_px = 1850.75;
  camera.distortion = {-0.12, 0.05, 0.001, -0.0007, -0.01};
  for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(2736, 1824),
                                      Eigen::Vector2d(5471.5, 3647.5), Eigen::Vector2d(100, 3000)}) {
    const Eigen::Vector3d ray = camera.PixelRay(pixel);
    EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
    const Eigen::Vector2d back = camera.Project(ray * 13.0);
    EXPECT_NEAR(back.x(), pixel.x(), 1e-6);
    EXPECT_NEAR(back.y(), pixel.y(), 1e-6);
  }
}

TEST(CameraTest, PrincipalPointIsWhereTheAxisLands) {
  Camera camera = CameraPreset("dji_m3e");
  camera.cx_px = 2600.5;
  const Eigen::Vector2d pixel = camera.Project(Eigen::Vector3d(0, 0, 10));
  EXPECT_DOUBLE_EQ(pixel.x(), 2600.5);
  EXPECT_DOUBLE_EQ(pixel.y(), camera.cy_px);
}

TEST(CameraTest, ScaledKeepsTheFieldOfView) {
  const Camera camera = CameraPreset("dji_p4rtk");
  const Camera half = camera.Scaled(1368, 912);
  EXPECT_NEAR(half.FxPx(), camera.FxPx() / 4, 1e-9);
  EXPECT_NEAR(half.cx_px, 684.0, 1e-12);
  // The same ray lands on the same relative image position.
  const Eigen::Vector3d point(1.2, -0.7, 9.0);
  EXPECT_NEAR(half.Project(point).x() * 4, camera.Project(point).x(), 1e-9);
}

TEST(CameraTest, OpenGlProjectionMatchesK) {
  Camera camera = Camera::FromSensor("test", 6.4, 4.8, 4.0, 640, 480);
  camera.cx_px = 300.25;
  camera.cy_px = 250.5;
  const Eigen::Matrix4d projection = camera.OpenGlProjection(0.1, 100.0);
  // A camera-frame point (OpenCV) -> GL eye frame (y, z flipped) -> NDC -> pixel with rows top-down.
  const Eigen::Vector3d point(0.8, -0.3, 7.0);
  const Eigen::Vector4d eye(point.x(), -point.y(), -point.z(), 1.0);
  const Eigen::Vector4d clip = projection * eye;
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  const Eigen::Vector2d pixel((ndc.x() + 1) / 2 * 640, (ndc.y() + 1) / 2 * 480);  // row 0 = top
  const Eigen::Vector2d expected = camera.Project(point);
  EXPECT_NEAR(pixel.x(), expected.x(), 1e-9);
  EXPECT_NEAR(pixel.y(), expected.y(), 1e-9);
  EXPECT_GT(ndc.z(), -1.0);
  EXPECT_LT(ndc.z(), 1.0);
}

TEST(CameraTest, ValidateRejectsNonPositive) {
  Camera camera = CameraPreset("dji_p4rtk");
  camera.focal_length_mm = 0;
  EXPECT_THROW(camera.Validate(), InputError);
}

}  // namespace
}  // namespace nook
