// Off-screen rendering of the proxy as the planned camera would photograph it.
//
// Exact camera model: intrinsics in the COLMAP pixel convention (formats.md), the OpenCV camera
// frame, optional Brown distortion applied by resampling a pinhole render (straight edges bend as
// in a real lens). Geometry is rendered relative to the camera in double precision, so models at
// UTM coordinates render as at the origin. No GL, EGL or OSMesa type appears here.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/mesh.h"
#include "renderer/backend.h"

namespace nook {

struct RenderOptions {
  RenderBackend backend = RenderBackend::kAuto;
  bool shading = true;                              // sun + ambient; false renders albedo
  Eigen::Vector3d sun_direction{0.4, -0.5, 0.77};   // toward the sun (proxy frame), normalized
  double ambient = 0.35;                            // ambient share of the light, [0, 1]
  Eigen::Vector3f background_rgb{0.55f, 0.62f, 0.72f};  // sRGB [0,1]
  int msaa_samples = 4;                             // colour only; 0/1 disables
  // World-space detail (world_detail.h) on the materials whose texture asks for it; false renders
  // every texture as it is.
  bool world_detail = true;
  double world_detail_contrast = 0.5;               // amplitude of each of its 8 octaves, [0, 1]
  double near_m = 0.05;
  double far_m = 5000.0;
};

// What one render produces; each image is row-major, top row first, width x height.
struct RenderedImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> color;        // RGB8 sRGB, 3 per pixel (empty when not requested)
  std::vector<float> depth;          // z-depth along the optical axis in metres, 0 where no surface
  std::vector<uint32_t> triangle_id; // triangle index + 1, 0 where no surface (never MSAA-resolved)
  std::vector<float> normal;         // unit world normal, 3 per pixel (flat per triangle), 0 where none
};

struct RenderRequest {
  bool color = true;
  bool depth = false;
  bool triangle_id = false;
  bool normal = false;  // derived from triangle_id (exact face normals)
};

// An orthographic view (DOM, facade): parallel rays along `forward`, image axes `right` (columns)
// and `down` (rows), square pixels of `pixel_size_m`. `corner_m` is the top-left corner of the
// top-left pixel on the image plane; pixel (c, r) covers corner + [c, c+1) * size * right +
// [r, r+1) * size * down. Depth is measured along `forward` from the image plane, which must lie in
// front of (outside) the model: surfaces behind the plane (negative depth) are clipped.
struct OrthographicView {
  Eigen::Vector3d corner_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d right = Eigen::Vector3d::UnitX();
  Eigen::Vector3d down = -Eigen::Vector3d::UnitY();
  double pixel_size_m = 0.01;
  int width_px = 0;
  int height_px = 0;
  double depth_range_m = 1000.0;  // visible depth beyond the plane

  Eigen::Vector3d forward() const { return right.cross(down); }
  // A top-down view (forward = -Z, north up) of the XY rectangle [x0, x1] x [y0, y1] from height z.
  static OrthographicView TopDown(double x0, double y0, double x1, double y1, double z, double pixel_size_m);
};

class Renderer {
 public:
  // Creates the context and uploads the mesh with its textures (missing textures fall back to the
  // material colour, with a warning). Throws nook::Error when no context can be created.
  Renderer(const Mesh& mesh, const RenderOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Renders the view of `camera` (its width_px x height_px) from `world_from_camera` (proxy frame,
  // OpenCV camera axes). Throws nook::Error on GL failure or when the size exceeds GL limits.
  RenderedImage Render(const Camera& camera, const Eigen::Isometry3d& world_from_camera,
                       const RenderRequest& request = {}) const;
  // The same into `image`, reusing its buffers: a loop over many photos of one size allocates and
  // touches its pixel memory once (20 MP is 60 MB of RGB). Outputs not requested come back empty.
  void Render(const Camera& camera, const Eigen::Isometry3d& world_from_camera, const RenderRequest& request,
              RenderedImage* image) const;

  // Renders an orthographic view (the same passes and outputs as Render). Throws nook::Error when
  // the size exceeds GL limits (tile larger outputs).
  RenderedImage RenderOrthographic(const OrthographicView& view, const RenderRequest& request = {}) const;

  // Backend actually used and a description ("OSMesa llvmpipe (LLVM 15.0.6, 256 bits)").
  RenderBackend backend() const;
  std::string Description() const;
  // Largest renderbuffer side this context supports.
  int MaxImageSize() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nook
