// A point cloud as read from LAS, PLY points or 3D Tiles pnts (core/point_cloud_io.h), before it is
// turned into a proxy surface (core/surface_reconstruction.h).
//
// Frames as in core/mesh.h: positions in float relative to `origin_m` (double), in the proxy frame
// (Z up, metres), so a cloud at UTM coordinates keeps sub-millimetre steps.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace nook {

struct PointCloud {
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3f> positions;  // relative to origin_m
  std::vector<Eigen::Vector3f> normals;    // unit, pointing out of the surface; empty or positions.size()
  std::vector<Eigen::Vector3f> colors;     // linear RGB in [0, 1]; empty or positions.size()

  int NumPoints() const { return static_cast<int>(positions.size()); }
  bool HasNormals() const { return !normals.empty(); }
  // Point i in the proxy frame (double).
  Eigen::Vector3d Point(int i) const { return origin_m + positions[i].cast<double>(); }
};

}  // namespace nook
