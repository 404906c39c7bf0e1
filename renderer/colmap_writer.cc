#include "renderer/colmap_writer.h"

#include <cstdio>
#include <sstream>

#include "core/file_util.h"

namespace nook {

std::string ColmapCameraParameters(const Camera& camera) {
  char buffer[512];
  if (camera.distortion.IsZero()) {
    std::snprintf(buffer, sizeof(buffer), "PINHOLE %d %d %.15g %.15g %.15g %.15g", camera.width_px,
                  camera.height_px, camera.FxPx(), camera.FyPx(), camera.cx_px, camera.cy_px);
  } else {
    // OPENCV has no k3: a k3 term would be dropped, so use FULL_OPENCV (k1 k2 p1 p2 k3 k4 k5 k6).
    const BrownDistortion& d = camera.distortion;
    if (d.k3 == 0) {
      std::snprintf(buffer, sizeof(buffer), "OPENCV %d %d %.15g %.15g %.15g %.15g %.15g %.15g %.15g %.15g",
                    camera.width_px, camera.height_px, camera.FxPx(), camera.FyPx(), camera.cx_px,
                    camera.cy_px, d.k1, d.k2, d.p1, d.p2);
    } else {
      std::snprintf(buffer, sizeof(buffer),
                    "FULL_OPENCV %d %d %.15g %.15g %.15g %.15g %.15g %.15g %.15g %.15g %.15g 0 0 0",
                    camera.width_px, camera.height_px, camera.FxPx(), camera.FyPx(), camera.cx_px,
                    camera.cy_px, d.k1, d.k2, d.p1, d.p2, d.k3);
    }
  }
  return buffer;
}

void WriteColmapModel(const std::filesystem::path& dir, const Camera& camera,
                      const std::vector<ColmapImage>& images) {
  WriteFileAtomically(dir / "cameras.txt",
                      "# Camera list with one line of data per camera:\n"
                      "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n# Number of cameras: 1\n1 " +
                          ColmapCameraParameters(camera) + "\n");
  std::ostringstream out;
  out << "# Image list with two lines of data per image:\n"
         "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
         "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
      << "# Number of images: " << images.size() << "\n";
  char line[512];
  for (size_t i = 0; i < images.size(); ++i) {
    // COLMAP stores camera_from_world: x_cam = R x_world + t, Hamilton quaternion w first.
    const Eigen::Isometry3d camera_from_world = images[i].world_from_camera.inverse();
    Eigen::Quaterniond q(camera_from_world.linear());
    q.normalize();
    if (q.w() < 0) q.coeffs() *= -1;  // canonical sign, deterministic output
    // + 0.0 turns -0 into 0 so equal poses print equally.
    const Eigen::Vector3d t = camera_from_world.translation().array() + 0.0;
    q.coeffs().array() += 0.0;
    std::snprintf(line, sizeof(line), "%zu %.15g %.15g %.15g %.15g %.15g %.15g %.15g 1 %s\n\n", i + 1, q.w(),
                  q.x(), q.y(), q.z(), t.x(), t.y(), t.z(), images[i].name.c_str());
    out << line;
  }
  WriteFileAtomically(dir / "images.txt", out.str());
  WriteFileAtomically(dir / "points3D.txt",
                      "# 3D point list with one line of data per point:\n"
                      "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
                      "# Number of points: 0, mean track length: 0\n");
}

}  // namespace nook
