// COLMAP text model of a rendered image set (formats.md): cameras.txt, images.txt, points3D.txt.
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "core/camera.h"

namespace nook {

struct ColmapImage {
  std::string name;                     // file name relative to images/
  Eigen::Isometry3d world_from_camera;  // proxy frame, OpenCV camera axes
};

// One camera (PINHOLE, or OPENCV with distortion) shared by every image; written atomically into
// `dir`. Image ids count from 1 in the given order.
void WriteColmapModel(const std::filesystem::path& dir, const Camera& camera,
                      const std::vector<ColmapImage>& images);

// The COLMAP camera line's model and parameters ("PINHOLE 1368 912 912 912 684 456").
std::string ColmapCameraParameters(const Camera& camera);

}  // namespace nook
