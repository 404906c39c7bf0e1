// The ground beneath the drone: a height field over the scene, for the above-ground (AGL) rule.
//
// Distance to the mesh says nothing about being under the ground: a point 10 m below a road is
// far from every triangle, and holes in a terrain mesh open ways under it. So the ground is a
// height field, not a surface query:
//   1. lowest(cell) = the lowest point of the mesh over each grid cell (every triangle clipped to
//      the cell, exact for its plane), so terrain, building floors and wall bases all count;
//   2. ground(cell) = the minimum of lowest() within `overhang_radius_m`, for cells with geometry:
//      under an eave or a balcony the ground is the street beside the wall, not the eave;
//   3. cells with no geometry (holes, streets between buildings, the space around the model)
//      take the value of the nearest cell that has some (breadth-first, deterministic);
//   4. take-off sites are ground too: their cells are lowered to their height.
// HeightAt interpolates bilinearly between cell centres, so the field is continuous; segments are
// tested exactly (MinHeightAboveGround), not by sampling.
// A mesh query: the planner's safety rules and the independent preflight both read it.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "core/mesh.h"

namespace nook {

struct GroundModelOptions {
  double cell_m = 1.0;              // grid cell; grown when the scene would need more than max_cells
  double overhang_radius_m = 6.0;   // eaves, balconies and arcades up to this deep stand over street
  int64_t max_cells = int64_t{1} << 22;  // ~4M cells (16 MiB)
  double margin_m = 50.0;           // grid extends this far beyond the mesh and the extra points
};

class GroundModel {
 public:
  GroundModel() = default;  // empty: HeightAt is -infinity everywhere
  // Builds the field over `mesh` (proxy frame); `ground_points` (take-off sites) are ground too.
  explicit GroundModel(const Mesh& mesh, std::span<const Eigen::Vector3d> ground_points = {},
                       const GroundModelOptions& options = {});

  bool empty() const { return heights_.empty(); }
  // Ground height (proxy-frame z) beneath `xy`; beyond the grid, the height at its nearest edge.
  double HeightAt(const Eigen::Vector2d& xy) const;
  // Height of `point_m` above the ground beneath it (negative under the ground).
  double HeightAboveGround(const Eigen::Vector3d& point_m) const {
    return point_m.z() - HeightAt(point_m.head<2>());
  }
  // The lowest height above ground along the segment [a, b], exact for the bilinear field: the
  // segment is cut where it crosses the lines between cell centres, and on each piece the
  // height above ground is quadratic in the segment parameter. Cost: the cells it crosses.
  double MinHeightAboveGround(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  // Upper bound of the field's horizontal gradient (m per m).
  double MaxSlope() const { return max_slope_; }
  double cell_m() const { return cell_m_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  double CellValue(int ix, int iy) const;

  Eigen::Vector2d lo_ = Eigen::Vector2d::Zero();  // centre of cell (0, 0)
  double cell_m_ = 1.0;
  int width_ = 0, height_ = 0;
  std::vector<float> heights_;  // row-major, width_ x height_, relative to base_z_
  double base_z_ = 0.0;
  double max_slope_ = 0.0;
};

}  // namespace nook
