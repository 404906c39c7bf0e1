#include "planner/nearest_points.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>

namespace nook::planner {
namespace {

// Shells of cells searched around a point before it is compared with every point instead.
constexpr int64_t kMaxShells = 6;

}  // namespace

std::vector<std::vector<int>> NearestPoints(const std::vector<Eigen::Vector3d>& points, int k) {
  const int n = static_cast<int>(points.size());
  std::vector<std::vector<int>> nearest(n);
  const int want = std::min(k, n - 1);
  if (want <= 0) return nearest;
  Eigen::Vector3d lo = points[0], hi = points[0];
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Cells of about `want` points for points spread through the box; at least a thousandth of its
  // longest side (points on a plane or a line), and a millimetre.
  const Eigen::Vector3d extent = (hi - lo).cwiseMax(1e-3);
  const double volume = extent.prod();
  const double cell = std::max({std::cbrt(volume * want / n), extent.maxCoeff() / 1000.0, 1e-3});
  using Key = std::array<int64_t, 3>;
  auto key_of = [&](const Eigen::Vector3d& p) {
    return Key{static_cast<int64_t>(std::floor((p.x() - lo.x()) / cell)),
               static_cast<int64_t>(std::floor((p.y() - lo.y()) / cell)),
               static_cast<int64_t>(std::floor((p.z() - lo.z()) / cell))};
  };
  std::map<Key, std::vector<int>> grid;
  for (int i = 0; i < n; ++i) grid[key_of(points[i])].push_back(i);
  const Key last = key_of(hi);
  const int64_t max_shell = std::max({last[0], last[1], last[2]}) + 1;

  tbb::parallel_for(0, n, [&](int i) {
    const Key centre = key_of(points[i]);
    std::vector<std::pair<double, int>> found;  // (squared distance, index)
    for (int64_t shell = 0; shell <= max_shell; ++shell) {
      // Far from the rest (a strip across the site from all others): every point, once.
      if (shell > kMaxShells) {
        found.clear();
        for (int j = 0; j < n; ++j) {
          if (j != i) found.emplace_back((points[j] - points[i]).squaredNorm(), j);
        }
        break;
      }
      // The cells at Chebyshev distance `shell` from the point's own.
      for (int64_t dx = -shell; dx <= shell; ++dx) {
        for (int64_t dy = -shell; dy <= shell; ++dy) {
          for (int64_t dz = -shell; dz <= shell; ++dz) {
            if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != shell) continue;
            const auto it = grid.find(Key{centre[0] + dx, centre[1] + dy, centre[2] + dz});
            if (it == grid.end()) continue;
            for (int j : it->second) {
              if (j != i) found.emplace_back((points[j] - points[i]).squaredNorm(), j);
            }
          }
        }
      }
      if (static_cast<int>(found.size()) < want) continue;
      // Cells beyond this shell lie at least `shell` cells away: done once the k-th is nearer.
      std::nth_element(found.begin(), found.begin() + (want - 1), found.end());
      const double reach = static_cast<double>(shell) * cell;
      if (found[want - 1].first <= reach * reach) break;
    }
    std::sort(found.begin(), found.end());
    found.resize(std::min<size_t>(found.size(), want));
    for (const auto& [distance, j] : found) nearest[i].push_back(j);
  });
  return nearest;
}

}  // namespace nook::planner
