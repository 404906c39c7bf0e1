#include "core/camera.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>

#include "core/error.h"

namespace nook {

Eigen::Vector2d BrownDistortion::Distort(const Eigen::Vector2d& xy) const {
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

Eigen::Vector2d BrownDistortion::Undistort(const Eigen::Vector2d& xy_distorted) const {
  if (IsZero()) return xy_distorted;
  // Newton iterations with a numerical Jacobian: converges in a few steps for real lenses.
  Eigen::Vector2d xy = xy_distorted;
  for (int iteration = 0; iteration < 50; ++iteration) {
    const Eigen::Vector2d residual = Distort(xy) - xy_distorted;
    if (residual.norm() < 1e-14) break;
    const double h = 1e-7;
    Eigen::Matrix2d jacobian;
    jacobian.col(0) = (Distort(xy + Eigen::Vector2d(h, 0)) - Distort(xy - Eigen::Vector2d(h, 0))) / (2 * h);
    jacobian.col(1) = (Distort(xy + Eigen::Vector2d(0, h)) - Distort(xy - Eigen::Vector2d(0, h))) / (2 * h);
    xy -= jacobian.inverse() * residual;
  }
  return xy;
}

Camera Camera::FromSensor(std::string name, double sensor_width_mm, double sensor_height_mm,
                          double focal_length_mm, int width_px, int height_px) {
  Camera camera;
  camera.name = std::move(name);
  camera.sensor_width_mm = sensor_width_mm;
  camera.sensor_height_mm = sensor_height_mm;
  camera.focal_length_mm = focal_length_mm;
  camera.width_px = width_px;
  camera.height_px = height_px;
  camera.cx_px = width_px / 2.0;
  camera.cy_px = height_px / 2.0;
  return camera;
}

double Camera::FocalPx() const { return std::min(FxPx(), FyPx()); }

Eigen::Vector2d Camera::FootprintAtDistance(double distance_m) const {
  const double gsd = GsdAtDistance(distance_m);
  return {gsd * width_px, gsd * height_px};
}

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = FxPx();
  k(1, 1) = FyPx();
  k(0, 2) = cx_px;
  k(1, 2) = cy_px;
  return k;
}

Eigen::Vector2d Camera::Project(const Eigen::Vector3d& point_in_camera) const {
  Eigen::Vector2d xy = point_in_camera.head<2>() / point_in_camera.z();
  if (!distortion.IsZero()) xy = distortion.Distort(xy);
  return {FxPx() * xy.x() + cx_px, FyPx() * xy.y() + cy_px};
}

Eigen::Vector3d Camera::PixelRay(const Eigen::Vector2d& pixel) const {
  Eigen::Vector2d xy((pixel.x() - cx_px) / FxPx(), (pixel.y() - cy_px) / FyPx());
  xy = distortion.Undistort(xy);
  return Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
}

bool Camera::InImage(const Eigen::Vector2d& pixel) const {
  return pixel.x() >= 0 && pixel.y() >= 0 && pixel.x() < width_px && pixel.y() < height_px;
}

Camera Camera::Scaled(int new_width_px, int new_height_px) const {
  Camera scaled = *this;
  const double sx = static_cast<double>(new_width_px) / width_px;
  const double sy = static_cast<double>(new_height_px) / height_px;
  // The sensor stays; pixels grow. f_mm is unchanged, so f_px scales through the pixel size.
  scaled.width_px = new_width_px;
  scaled.height_px = new_height_px;
  scaled.cx_px = cx_px * sx;
  scaled.cy_px = cy_px * sy;
  return scaled;
}

Eigen::Matrix4d Camera::OpenGlProjection(double near_m, double far_m) const {
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  const double w = width_px, h = height_px;
  p(0, 0) = 2 * FxPx() / w;
  p(0, 2) = 1 - 2 * cx_px / w;
  p(1, 1) = -2 * FyPx() / h;
  p(1, 2) = 1 - 2 * cy_px / h;
  p(2, 2) = (far_m + near_m) / (near_m - far_m);
  p(2, 3) = 2 * far_m * near_m / (near_m - far_m);
  p(3, 2) = -1;
  return p;
}

void Camera::Validate() const {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw InputError("camera: " + what);
  };
  require(std::isfinite(sensor_width_mm) && sensor_width_mm > 0, "sensor_width_mm must be > 0");
  require(std::isfinite(sensor_height_mm) && sensor_height_mm > 0, "sensor_height_mm must be > 0");
  require(std::isfinite(focal_length_mm) && focal_length_mm > 0, "focal_length_mm must be > 0");
  require(width_px > 0, "width_px must be > 0");
  require(height_px > 0, "height_px must be > 0");
}

namespace {
const std::map<std::string, Camera>& Presets() {
  // Vendor specifications (formats.md). Photogrammetric calibration replaces these in practice.
  static const std::map<std::string, Camera> presets = {
      {"dji_p4rtk", Camera::FromSensor("dji_p4rtk", 13.2, 8.8, 8.8, 5472, 3648)},
      {"dji_p4p", Camera::FromSensor("dji_p4p", 13.2, 8.8, 8.8, 5472, 3648)},
      {"dji_m3e", Camera::FromSensor("dji_m3e", 17.3, 13.0, 12.29, 5280, 3956)},
      {"dji_p1_35mm", Camera::FromSensor("dji_p1_35mm", 35.9, 24.0, 35.0, 8192, 5460)},
      {"dji_p1_24mm", Camera::FromSensor("dji_p1_24mm", 35.9, 24.0, 24.0, 8192, 5460)},
      {"dji_mavic3_wide", Camera::FromSensor("dji_mavic3_wide", 17.3, 13.0, 12.29, 5280, 3956)},
  };
  return presets;
}
}  // namespace

std::vector<std::string> CameraPresetNames() {
  std::vector<std::string> names;
  for (const auto& [name, camera] : Presets()) names.push_back(name);
  return names;
}

Camera CameraPreset(const std::string& name) {
  const auto& presets = Presets();
  auto it = presets.find(name);
  if (it == presets.end()) {
    std::string known;
    for (const auto& [preset, camera] : presets) known += (known.empty() ? "" : ", ") + preset;
    throw InputError("unknown camera preset \"" + name + "\" (known: " + known + ")");
  }
  return it->second;
}

}  // namespace nook
