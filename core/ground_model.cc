#include "core/ground_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>

#include "core/error.h"

namespace nook {
namespace {

constexpr float kNoGeometry = std::numeric_limits<float>::infinity();

// Sutherland-Hodgman clip of a polygon (3D points, clipped in XY) to x >= bound (sign +1) or
// x <= bound (sign -1) on `axis`; z is interpolated along the cut edges, so the clipped polygon's
// lowest vertex is the exact minimum of the triangle's plane over the cell.
void ClipAxis(int axis, double bound, double sign, std::vector<Eigen::Vector3d>* polygon,
              std::vector<Eigen::Vector3d>* scratch) {
  scratch->clear();
  const size_t n = polygon->size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& a = (*polygon)[i];
    const Eigen::Vector3d& b = (*polygon)[(i + 1) % n];
    const double da = sign * (a[axis] - bound);
    const double db = sign * (b[axis] - bound);
    if (da >= 0) scratch->push_back(a);
    if ((da >= 0) != (db >= 0)) scratch->push_back(a + (b - a) * (da / (da - db)));
  }
  polygon->swap(*scratch);
}

}  // namespace

GroundModel::GroundModel(const Mesh& mesh, std::span<const Eigen::Vector3d> ground_points,
                         const GroundModelOptions& options) {
  NOOK_CHECK(options.cell_m > 0 && options.max_cells > 0 && options.overhang_radius_m >= 0);
  if (mesh.NumTriangles() == 0 && ground_points.empty()) return;

  // Extent: the mesh and the ground points, plus the margin.
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  double z_min = std::numeric_limits<double>::infinity();
  for (int i = 0; i < mesh.NumVertices(); ++i) {
    const Eigen::Vector3d v = mesh.Vertex(i);
    if (!v.allFinite()) continue;
    lo = lo.cwiseMin(v.head<2>());
    hi = hi.cwiseMax(v.head<2>());
    z_min = std::min(z_min, v.z());
  }
  for (const Eigen::Vector3d& p : ground_points) {
    if (!p.allFinite()) continue;
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
    z_min = std::min(z_min, p.z());
  }
  if (!std::isfinite(z_min)) return;
  lo -= Eigen::Vector2d::Constant(options.margin_m);
  hi += Eigen::Vector2d::Constant(options.margin_m);
  const Eigen::Vector2d size = hi - lo;
  cell_m_ = options.cell_m;
  const double cells = (size.x() / cell_m_ + 1) * (size.y() / cell_m_ + 1);
  if (cells > static_cast<double>(options.max_cells)) {
    cell_m_ *= std::sqrt(cells / static_cast<double>(options.max_cells)) * 1.01;
  }
  width_ = std::max(1, static_cast<int>(std::ceil(size.x() / cell_m_)) + 1);
  height_ = std::max(1, static_cast<int>(std::ceil(size.y() / cell_m_)) + 1);
  lo_ = lo;
  base_z_ = z_min;

  // 1. The lowest mesh point over each cell. Cell (ix, iy) covers its centre +- cell/2.
  std::vector<float> lowest(static_cast<size_t>(width_) * height_, kNoGeometry);
  std::vector<Eigen::Vector3d> polygon, scratch;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    Eigen::Vector3d a, b, c;
    mesh.TriangleCorners(t, &a, &b, &c);
    if (!a.allFinite() || !b.allFinite() || !c.allFinite()) continue;
    const Eigen::Vector2d t_lo = a.head<2>().cwiseMin(b.head<2>()).cwiseMin(c.head<2>());
    const Eigen::Vector2d t_hi = a.head<2>().cwiseMax(b.head<2>()).cwiseMax(c.head<2>());
    const int x0 = std::clamp(static_cast<int>(std::floor((t_lo.x() - lo_.x()) / cell_m_ + 0.5)), 0, width_ - 1);
    const int x1 = std::clamp(static_cast<int>(std::floor((t_hi.x() - lo_.x()) / cell_m_ + 0.5)), 0, width_ - 1);
    const int y0 = std::clamp(static_cast<int>(std::floor((t_lo.y() - lo_.y()) / cell_m_ + 0.5)), 0, height_ - 1);
    const int y1 = std::clamp(static_cast<int>(std::floor((t_hi.y() - lo_.y()) / cell_m_ + 0.5)), 0, height_ - 1);
    const double triangle_min_z = std::min({a.z(), b.z(), c.z()});
    for (int iy = y0; iy <= y1; ++iy) {
      for (int ix = x0; ix <= x1; ++ix) {
        float& cell = lowest[static_cast<size_t>(iy) * width_ + ix];
        const double relative_min = triangle_min_z - base_z_;
        if (cell <= relative_min) continue;  // nothing of this triangle can be lower
        const double cx = lo_.x() + ix * cell_m_, cy = lo_.y() + iy * cell_m_;
        const double half = 0.5 * cell_m_;
        polygon = {a, b, c};
        ClipAxis(0, cx - half, +1, &polygon, &scratch);
        if (!polygon.empty()) ClipAxis(0, cx + half, -1, &polygon, &scratch);
        if (!polygon.empty()) ClipAxis(1, cy - half, +1, &polygon, &scratch);
        if (!polygon.empty()) ClipAxis(1, cy + half, -1, &polygon, &scratch);
        if (polygon.empty()) continue;
        double z = std::numeric_limits<double>::infinity();
        for (const Eigen::Vector3d& p : polygon) z = std::min(z, p.z());
        cell = std::min(cell, static_cast<float>(z - base_z_));
      }
    }
  }

  // 2. Minimum within the overhang radius (separable: a square window, the conservative side).
  const int radius = static_cast<int>(std::ceil(options.overhang_radius_m / cell_m_));
  std::vector<float> row_min(lowest.size(), kNoGeometry);
  for (int iy = 0; iy < height_; ++iy) {
    for (int ix = 0; ix < width_; ++ix) {
      float best = kNoGeometry;
      for (int k = std::max(0, ix - radius); k <= std::min(width_ - 1, ix + radius); ++k) {
        best = std::min(best, lowest[static_cast<size_t>(iy) * width_ + k]);
      }
      row_min[static_cast<size_t>(iy) * width_ + ix] = best;
    }
  }
  heights_.assign(lowest.size(), kNoGeometry);
  for (int iy = 0; iy < height_; ++iy) {
    for (int ix = 0; ix < width_; ++ix) {
      float best = kNoGeometry;
      for (int k = std::max(0, iy - radius); k <= std::min(height_ - 1, iy + radius); ++k) {
        best = std::min(best, row_min[static_cast<size_t>(k) * width_ + ix]);
      }
      // Only cells with geometry: an eave's outer edge must not spread its own height outwards.
      const size_t i = static_cast<size_t>(iy) * width_ + ix;
      heights_[i] = lowest[i] == kNoGeometry ? kNoGeometry : best;
    }
  }

  // 4 (before 3, so that they spread): take-off sites stand on the ground.
  for (const Eigen::Vector3d& p : ground_points) {
    if (!p.allFinite()) continue;
    const int ix = std::clamp(static_cast<int>(std::lround((p.x() - lo_.x()) / cell_m_)), 0, width_ - 1);
    const int iy = std::clamp(static_cast<int>(std::lround((p.y() - lo_.y()) / cell_m_)), 0, height_ - 1);
    float& cell = heights_[static_cast<size_t>(iy) * width_ + ix];
    cell = std::min(cell, static_cast<float>(p.z() - base_z_));
  }

  // 3. Empty cells take their nearest filled neighbour's value (multi-source breadth-first
  // search in index order: deterministic).
  std::deque<int> queue;
  for (size_t i = 0; i < heights_.size(); ++i) {
    if (heights_[i] != kNoGeometry) queue.push_back(static_cast<int>(i));
  }
  if (queue.empty()) {
    heights_.clear();
    return;
  }
  while (!queue.empty()) {
    const int i = queue.front();
    queue.pop_front();
    const int ix = i % width_, iy = i / width_;
    const std::array<std::pair<int, int>, 4> neighbours = {{{ix - 1, iy}, {ix + 1, iy}, {ix, iy - 1}, {ix, iy + 1}}};
    for (const auto& [nx, ny] : neighbours) {
      if (nx < 0 || ny < 0 || nx >= width_ || ny >= height_) continue;
      float& value = heights_[static_cast<size_t>(ny) * width_ + nx];
      if (value != kNoGeometry) continue;
      value = heights_[i];
      queue.push_back(ny * width_ + nx);
    }
  }

  // Slope bound of the bilinear field: the largest difference between neighbouring cells.
  float max_step = 0.0f;
  for (int iy = 0; iy < height_; ++iy) {
    for (int ix = 0; ix < width_; ++ix) {
      const float h = heights_[static_cast<size_t>(iy) * width_ + ix];
      if (ix + 1 < width_) max_step = std::max(max_step, std::abs(h - heights_[static_cast<size_t>(iy) * width_ + ix + 1]));
      if (iy + 1 < height_) max_step = std::max(max_step, std::abs(h - heights_[static_cast<size_t>(iy + 1) * width_ + ix]));
    }
  }
  max_slope_ = max_step / cell_m_;
}

double GroundModel::CellValue(int ix, int iy) const {
  ix = std::clamp(ix, 0, width_ - 1);
  iy = std::clamp(iy, 0, height_ - 1);
  return heights_[static_cast<size_t>(iy) * width_ + ix];
}

double GroundModel::HeightAt(const Eigen::Vector2d& xy) const {
  if (heights_.empty()) return -std::numeric_limits<double>::infinity();
  if (!xy.allFinite()) return base_z_ + CellValue(0, 0);
  const double gx = std::clamp((xy.x() - lo_.x()) / cell_m_, 0.0, static_cast<double>(width_ - 1));
  const double gy = std::clamp((xy.y() - lo_.y()) / cell_m_, 0.0, static_cast<double>(height_ - 1));
  const int ix = std::min(static_cast<int>(gx), width_ - 1);
  const int iy = std::min(static_cast<int>(gy), height_ - 1);
  const double fx = gx - ix, fy = gy - iy;
  const double h00 = CellValue(ix, iy), h10 = CellValue(ix + 1, iy);
  const double h01 = CellValue(ix, iy + 1), h11 = CellValue(ix + 1, iy + 1);
  const double h = (1 - fy) * ((1 - fx) * h00 + fx * h10) + fy * ((1 - fx) * h01 + fx * h11);
  return base_z_ + h;
}

double GroundModel::MinHeightAboveGround(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  if (heights_.empty()) return std::numeric_limits<double>::infinity();
  auto f = [&](double u) { return HeightAboveGround(a + u * (b - a)); };
  if (!a.allFinite() || !b.allFinite()) return -std::numeric_limits<double>::infinity();
  // Break points: where the segment crosses a grid line x = centre_k or y = centre_k (inside the
  // grid; beyond it the field is constant along the clamped axis).
  std::vector<double> cuts = {0.0, 1.0};
  for (int axis = 0; axis < 2; ++axis) {
    const double g0 = (a[axis] - lo_[axis]) / cell_m_, g1 = (b[axis] - lo_[axis]) / cell_m_;
    const int last = (axis == 0 ? width_ : height_) - 1;
    if (std::abs(g1 - g0) < 1e-12) continue;
    const double lo_g = std::max(0.0, std::min(g0, g1)), hi_g = std::min<double>(last, std::max(g0, g1));
    for (int k = static_cast<int>(std::ceil(lo_g)); k <= static_cast<int>(std::floor(hi_g)); ++k) {
      cuts.push_back((k - g0) / (g1 - g0));
    }
  }
  std::sort(cuts.begin(), cuts.end());
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double u0 = std::clamp(cuts[i], 0.0, 1.0), u1 = std::clamp(cuts[i + 1], 0.0, 1.0);
    const double f0 = f(u0), f1 = f(u1);
    best = std::min({best, f0, f1});
    if (u1 - u0 < 1e-12) continue;
    // The quadratic through (u0, f0), (um, fm), (u1, f1); its vertex when it is a minimum inside.
    const double um = 0.5 * (u0 + u1), fm = f(um);
    const double curvature = 2.0 * (f0 - 2.0 * fm + f1);  // second difference / (h^2 / 4) scaled
    if (curvature > 1e-12) {
      const double h = 0.5 * (u1 - u0);
      const double slope = (f1 - f0) / (2.0 * h);
      const double second = (f0 - 2.0 * fm + f1) / (h * h);
      const double u = std::clamp(um - slope / second, u0, u1);
      best = std::min(best, f(u));
    }
  }
  return best;
}

}  // namespace nook
