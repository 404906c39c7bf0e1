// A tiny software rasteriser and PNG encoder for the report's pictures: orthographic views of the
// proxy with flat per-face colours, so report.html needs no GL renderer and no image library.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace nook::evaluation {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // row-major, top row first
};

// An orthographic view: pixel = ((p . right - right_min) * scale + margin, (up_max - p . up) * scale + margin).
struct OrthoView {
  Eigen::Vector3d direction, up, right;  // direction: from the viewer into the scene
  double right_min = 0, up_max = 0, scale = 1, margin = 0;
  int width = 0, height = 0;
  Eigen::Vector2d Pixel(const Eigen::Vector3d& p) const {
    return {(p.dot(right) - right_min) * scale + margin, (up_max - p.dot(up)) * scale + margin};
  }
};

// Fits the view to the mesh and the extra points (e.g. viewpoints) within max_size_px. With a
// non-empty `framed_triangles` (one flag per triangle) only those triangles' corners frame the
// view: a report frames the plan's target, the rest of a city model is drawn only where it falls
// inside.
OrthoView FitOrthoView(const Mesh& mesh, const std::vector<Eigen::Vector3d>& extra_points, const Eigen::Vector3d& direction,
                       const Eigen::Vector3d& up, int max_size_px, const std::vector<uint8_t>& framed_triangles = {});

// Z-buffered flat-shaded rendering (double-sided; shade 0.55 + 0.45 |n . direction|); faces smaller
// than a pixel are splatted at their centroid so that fine meshes show no holes. White background.
RgbImage RenderOrtho(const Mesh& mesh, const std::vector<std::array<uint8_t, 3>>& face_rgb, const OrthoView& view);

// PNG (8-bit RGB), deflate-compressed with zlib when it is built in, stored blocks otherwise.
std::string EncodePng(const RgbImage& image);
std::string Base64(const std::string& bytes);

}  // namespace nook::evaluation
