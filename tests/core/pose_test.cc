#include "core/pose.h"

#include <gtest/gtest.h>

#include "core/camera.h"

namespace nook {
namespace {

void ExpectVectorNear(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected, double tolerance) {
  EXPECT_NEAR((actual - expected).norm(), 0.0, tolerance) << actual.transpose() << " vs " << expected.transpose();
}

TEST(PoseTest, NadirLooksDownWithImageTopTowardNorth) {
  const Eigen::Isometry3d world_from_camera = WorldFromCamera({{0, 0, 50}, 0.0, -90.0});
  const Eigen::Matrix3d r = world_from_camera.linear();
  ExpectVectorNear(r.col(2), {0, 0, -1}, 1e-12);  // optical axis down
  ExpectVectorNear(r.col(0), {1, 0, 0}, 1e-12);   // image x toward east
  ExpectVectorNear(r.col(1), {0, -1, 0}, 1e-12);  // image y (down the image) toward south: top = north
}

TEST(PoseTest, HeadingNinetyLooksEast) {
  const Eigen::Matrix3d r = WorldFromCamera({{0, 0, 0}, 90.0, 0.0}).linear();
  ExpectVectorNear(r.col(2), {1, 0, 0}, 1e-12);
  ExpectVectorNear(r.col(1), {0, 0, -1}, 1e-12);  // image down = world down
  ExpectVectorNear(r.col(0), {0, -1, 0}, 1e-12);  // image right = south when facing east
}

TEST(PoseTest, RotationIsProperAndOrthonormal) {
  for (double heading : {0.0, 33.0, 181.0, 359.0}) {
    for (double pitch : {-90.0, -45.0, 0.0, 25.0}) {
      const Eigen::Matrix3d r = WorldFromCamera({{1, 2, 3}, heading, pitch}).linear();
      EXPECT_NEAR((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
      EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
    }
  }
}

TEST(PoseTest, PoseMatrixRoundTrip) {
  for (double heading : {0.0, 12.5, 90.0, 200.0, 359.5}) {
    for (double pitch : {-90.0, -60.0, -10.0, 0.0, 30.0}) {
      const CameraPose pose{{678001.25, 5403815.5, 412.0}, heading, pitch};
      const CameraPose back = PoseFromWorldFromCamera(WorldFromCamera(pose));
      EXPECT_NEAR(back.heading_deg, heading, 1e-9);
      EXPECT_NEAR(back.pitch_deg, pitch, 1e-9);
      ExpectVectorNear(back.position_m, pose.position_m, 1e-9);
    }
  }
}

TEST(PoseTest, DirectionRoundTrip) {
  double heading, pitch;
  HeadingPitchFromDirection(ViewDirection(237.0, -33.0), &heading, &pitch);
  EXPECT_NEAR(heading, 237.0, 1e-9);
  EXPECT_NEAR(pitch, -33.0, 1e-9);
  HeadingPitchFromDirection({0, 0, -2}, &heading, &pitch);
  EXPECT_NEAR(pitch, -90.0, 1e-9);
  EXPECT_EQ(WrapHeadingDeg(-90.0), 270.0);
  EXPECT_EQ(WrapHeadingDeg(720.0), 0.0);
}

TEST(PoseTest, KnownPointProjectsToKRtX) {
  Camera camera = CameraPreset("dji_p4rtk");
  camera.cx_px = 2741.3;
  camera.cy_px = 1819.9;
  const CameraPose pose{{678000.0, 5403800.0, 20.0}, 30.0, -20.0};
  const Eigen::Isometry3d world_from_camera = WorldFromCamera(pose);
  const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
  const Eigen::Vector3d point(678003.0, 5403810.0, 16.5);
  // K [R | t] X by hand with R, t of camera_from_world.
  const Eigen::Matrix3d rotation = camera_from_world.linear();
  const Eigen::Vector3d t = camera_from_world.translation();
  const Eigen::Vector3d homogeneous = camera.K() * (rotation * point + t);
  const Eigen::Vector2d expected = homogeneous.head<2>() / homogeneous.z();
  const Eigen::Vector2d actual = camera.Project(camera_from_world * point);
  EXPECT_NEAR(actual.x(), expected.x(), 1e-6);
  EXPECT_NEAR(actual.y(), expected.y(), 1e-6);
  // The target straight ahead lands on the principal point.
  const Eigen::Vector3d ahead = pose.position_m + 10 * ViewDirection(pose.heading_deg, pose.pitch_deg);
  const Eigen::Vector2d centre = camera.Project(camera_from_world * ahead);
  EXPECT_NEAR(centre.x(), camera.cx_px, 1e-6);
  EXPECT_NEAR(centre.y(), camera.cy_px, 1e-6);
}

TEST(PoseTest, PointAboveTheAxisLandsInTheUpperHalf) {
  const Camera camera = CameraPreset("dji_p4rtk");
  const Eigen::Isometry3d camera_from_world = WorldFromCamera({{0, 0, 10}, 0.0, 0.0}).inverse();
  // Looking north: a point up and to the east is up-right in the image.
  const Eigen::Vector2d pixel = camera.Project(camera_from_world * Eigen::Vector3d(1, 10, 11));
  EXPECT_GT(pixel.x(), camera.cx_px);
  EXPECT_LT(pixel.y(), camera.cy_px);
}

TEST(PoseTest, OpenGlViewFlipsYAndZ) {
  const Eigen::Isometry3d world_from_camera = WorldFromCamera({{5, 6, 7}, 45.0, -30.0});
  const Eigen::Matrix4d view = OpenGlView(world_from_camera);
  const Eigen::Vector3d in_front = Eigen::Vector3d(5, 6, 7) + 3 * ViewDirection(45.0, -30.0);
  const Eigen::Vector4d eye = view * in_front.homogeneous();
  EXPECT_NEAR(eye.z(), -3.0, 1e-12);  // GL looks down -Z
  EXPECT_NEAR(eye.x(), 0.0, 1e-12);
  EXPECT_NEAR(eye.y(), 0.0, 1e-12);
}

}  // namespace
}  // namespace nook
