// Camera poses in the drone's terms (position, heading, gimbal pitch) and as rigid transforms.
//
// Conventions (docs/ARCHITECTURE.md): world = proxy frame, local ENU, Z up, +Y north.
// heading_deg: clockwise from north (+Y); 0 north, 90 east. pitch_deg: 0 horizon, -90 nadir,
// positive up. Roll is zero (a gimbal keeps the horizon level). Camera frame: OpenCV, x right,
// y down, z forward (the optical axis).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace nook {

struct CameraPose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double heading_deg = 0.0;
  double pitch_deg = 0.0;
};

// Rigid transform world_from_camera: point_in_world = R * point_in_camera + t.
Eigen::Isometry3d WorldFromCamera(const CameraPose& pose);

// Pose of a level camera (zero roll) from world_from_camera. Heading is taken from the camera's x
// axis, so it stays defined at nadir. Throws nook::InternalError when the rotation has roll
// (|x_axis.z| > 1e-6).
CameraPose PoseFromWorldFromCamera(const Eigen::Isometry3d& world_from_camera);

// Optical axis (unit) for a heading and pitch.
Eigen::Vector3d ViewDirection(double heading_deg, double pitch_deg);

// Heading and pitch (degrees) of a view direction; heading is 0 for a vertical direction.
void HeadingPitchFromDirection(const Eigen::Vector3d& direction, double* heading_deg,
                               double* pitch_deg);

// Heading wrapped to [0, 360).
double WrapHeadingDeg(double heading_deg);

// OpenGL view matrix of a camera: diag(1,-1,-1,1) * camera_from_world (formats.md).
Eigen::Matrix4d OpenGlView(const Eigen::Isometry3d& world_from_camera);

constexpr double kPi = 3.14159265358979323846;
inline double DegToRad(double deg) { return deg * kPi / 180.0; }
inline double RadToDeg(double rad) { return rad * 180.0 / kPi; }

}  // namespace nook
