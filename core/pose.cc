#include "core/pose.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace nook {

Eigen::Vector3d ViewDirection(double heading_deg, double pitch_deg) {
  const double h = DegToRad(heading_deg), p = DegToRad(pitch_deg);
  return {std::sin(h) * std::cos(p), std::cos(h) * std::cos(p), std::sin(p)};
}

double WrapHeadingDeg(double heading_deg) {
  double wrapped = std::fmod(heading_deg, 360.0);
  if (wrapped < 0) wrapped += 360.0;
  if (wrapped >= 360.0) wrapped = 0.0;
  return wrapped;
}

void HeadingPitchFromDirection(const Eigen::Vector3d& direction, double* heading_deg,
                               double* pitch_deg) {
  const Eigen::Vector3d d = direction.normalized();
  *pitch_deg = RadToDeg(std::asin(std::clamp(d.z(), -1.0, 1.0)));
  const double horizontal = std::hypot(d.x(), d.y());
  *heading_deg = horizontal < 1e-12 ? 0.0 : WrapHeadingDeg(RadToDeg(std::atan2(d.x(), d.y())));
}

Eigen::Isometry3d WorldFromCamera(const CameraPose& pose) {
  const double h = DegToRad(pose.heading_deg);
  const Eigen::Vector3d forward = ViewDirection(pose.heading_deg, pose.pitch_deg);
  const Eigen::Vector3d right(std::cos(h), -std::sin(h), 0.0);
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix3d rotation;
  rotation.col(0) = right;
  rotation.col(1) = down;
  rotation.col(2) = forward;
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  world_from_camera.linear() = rotation;
  world_from_camera.translation() = pose.position_m;
  return world_from_camera;
}

CameraPose PoseFromWorldFromCamera(const Eigen::Isometry3d& world_from_camera) {
  const Eigen::Matrix3d rotation = world_from_camera.linear();
  const Eigen::Vector3d right = rotation.col(0);
  const Eigen::Vector3d forward = rotation.col(2);
  NOOK_CHECK(std::abs(right.z()) < 1e-6) << "camera has roll (x axis z = " << right.z() << ")";
  CameraPose pose;
  pose.position_m = world_from_camera.translation();
  pose.pitch_deg = RadToDeg(std::asin(std::clamp(forward.z(), -1.0, 1.0)));
  pose.heading_deg = WrapHeadingDeg(RadToDeg(std::atan2(-right.y(), right.x())));
  return pose;
}

Eigen::Matrix4d OpenGlView(const Eigen::Isometry3d& world_from_camera) {
  Eigen::Matrix4d flip = Eigen::Matrix4d::Identity();
  flip(1, 1) = -1;
  flip(2, 2) = -1;
  return flip * world_from_camera.inverse().matrix();
}

}  // namespace nook
