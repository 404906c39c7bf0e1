// Pinhole camera with optional Brown distortion: the photogrammetric quantities of the method.
//
// Pixel convention: COLMAP/OpenGL, the top-left image corner at (0,0) and the centre of the first
// pixel at (0.5,0.5); principal point (cx_px, cy_px) in that convention.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace nook {

// Brown-Conrady distortion as in OpenCV/COLMAP's OPENCV_FULL order (k1, k2, p1, p2, k3), applied to
// normalized camera coordinates.
struct BrownDistortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  bool IsZero() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
  // Distorted normalized coordinates of undistorted ones.
  Eigen::Vector2d Distort(const Eigen::Vector2d& xy) const;
  // Inverse of Distort by fixed-point iteration (converges for realistic lenses).
  Eigen::Vector2d Undistort(const Eigen::Vector2d& xy_distorted) const;
};

struct Camera {
  std::string name;            // preset name or "custom"
  double sensor_width_mm = 0;  // along width_px
  double sensor_height_mm = 0;
  double focal_length_mm = 0;
  int width_px = 0;
  int height_px = 0;
  double cx_px = 0;  // principal point, COLMAP convention; width_px/2 for a centred one
  double cy_px = 0;
  BrownDistortion distortion;

  // Camera from sensor and lens, principal point at the image centre.
  static Camera FromSensor(std::string name, double sensor_width_mm, double sensor_height_mm,
                           double focal_length_mm, int width_px, int height_px);

  double PixelWidthMm() const { return sensor_width_mm / width_px; }
  double PixelHeightMm() const { return sensor_height_mm / height_px; }
  // Focal length in pixels: f_mm / pixel size. fx along x, fy along y (equal for square pixels).
  double FxPx() const { return focal_length_mm * width_px / sensor_width_mm; }
  double FyPx() const { return focal_length_mm * height_px / sensor_height_mm; }
  // The f_px of the paper's d = f_px * GSD: the smaller of fx, fy, so the coarser axis meets the GSD.
  double FocalPx() const;

  // Facing (fronto-parallel) GSD at distance d: d / f_px. And its inverse.
  double GsdAtDistance(double distance_m) const { return distance_m / FocalPx(); }
  double DistanceForGsd(double gsd_m) const { return gsd_m * FocalPx(); }
  // Footprint of a facing image at distance d: (W, H) = GSD * (width_px, height_px), metres.
  Eigen::Vector2d FootprintAtDistance(double distance_m) const;

  // Intrinsic matrix K (COLMAP pixel convention).
  Eigen::Matrix3d K() const;
  // Pixel of a point in the camera frame (OpenCV: x right, y down, z forward), distortion included.
  // Undefined for z <= 0: check in front first.
  Eigen::Vector2d Project(const Eigen::Vector3d& point_in_camera) const;
  // Unit ray direction in the camera frame through a pixel (distortion removed).
  Eigen::Vector3d PixelRay(const Eigen::Vector2d& pixel) const;
  // True when the pixel lies inside [0,width) x [0,height).
  bool InImage(const Eigen::Vector2d& pixel) const;

  // The same camera at another image size (renders at reduced size): scales f and c.
  Camera Scaled(int width_px, int height_px) const;

  // OpenGL projection for this camera (formats.md): clip = P * diag(1,-1,-1,1) * camera_from_world.
  // Rows come out top-down from glReadPixels unflipped; the winding is mirrored (glFrontFace(GL_CW)).
  Eigen::Matrix4d OpenGlProjection(double near_m, double far_m) const;

  // Throws nook::InputError ("camera: <what>") for non-positive sizes or focal length.
  void Validate() const;
};

// Known camera presets by name ("dji_p4rtk", "dji_m3e", "dji_p1_35mm", ...). Throws nook::InputError
// naming the unknown preset and the known ones.
Camera CameraPreset(const std::string& name);
std::vector<std::string> CameraPresetNames();

}  // namespace nook
