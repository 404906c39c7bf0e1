#include "planner/transitions.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "core/error.h"

namespace nook::planner {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double TurnAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double na = a.norm(), nb = b.norm();
  if (na < 1e-9 || nb < 1e-9) return 0.0;
  return std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0));
}

}  // namespace

double PolylineCost(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& in_dir,
                    const Eigen::Vector3d& out_dir, const CostWeights& weights) {
  double cost = 0.0;
  Eigen::Vector3d previous = in_dir;
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    const Eigen::Vector3d d = points[i + 1] - points[i];
    if (d.norm() < 1e-3) continue;
    cost += weights.alpha * d.head<2>().norm() + weights.beta * std::abs(d.z()) +
            weights.gamma * TurnAngle(previous, d);
    previous = d;
  }
  return cost + weights.gamma * TurnAngle(previous, out_dir);
}

void TransitionOptions::Check() const {
  if (!(margin_m >= 0)) throw InputError("transitions: margin_m must be >= 0");
  if (!(voxel_m >= 0)) throw InputError("transitions: voxel_m must be >= 0");
  if (max_voxels < 1000) throw InputError("transitions: max_voxels must be >= 1000");
  if (!(climb_step_m > 0)) throw InputError("transitions: climb_step_m must be > 0");
}

// Free space on a regular grid: a cell is free when its centre keeps clearance + margin + half
// the cell diagonal, so the straight leg between two free neighbours keeps clearance + margin.
struct TransitionPlanner::Grid {
  Eigen::Vector3d origin_m;
  double h = 1.0;
  int nx = 0, ny = 0, nz = 0;
  std::vector<uint8_t> free;
  int Index(int x, int y, int z) const { return (z * ny + y) * nx + x; }
  Eigen::Vector3d Centre(int i) const {
    const int x = i % nx, y = (i / nx) % ny, z = i / (nx * ny);
    return origin_m + h * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5);
  }
};

TransitionPlanner::TransitionPlanner(const SafetyChecker& safety, const CostWeights& weights,
                                     const Eigen::Vector3d& region_min_m, const Eigen::Vector3d& region_max_m,
                                     const TransitionOptions& options)
    : safety_(safety), weights_(weights), region_min_m_(region_min_m), region_max_m_(region_max_m),
      options_(options) {
  options_.Check();
}

TransitionPlanner::~TransitionPlanner() = default;

const TransitionPlanner::Grid& TransitionPlanner::GetGrid() const {
  if (grid_) return *grid_;
  auto grid = std::make_unique<Grid>();
  Eigen::Vector3d lo = region_min_m_, hi = region_max_m_;
  lo.z() = std::max(lo.z(), safety_.MinZ());
  hi.z() = std::min(hi.z(), safety_.MaxZ());
  const Eigen::Vector3d size = (hi - lo).cwiseMax(Eigen::Vector3d::Constant(1e-3));
  double h = options_.voxel_m > 0 ? options_.voxel_m : std::max(1.0, safety_.clearance_m() / 2);
  while ((size / h).array().ceil().prod() > options_.max_voxels) h *= 1.25;
  grid->h = h;
  grid->origin_m = lo;
  grid->nx = std::max(1, static_cast<int>(std::ceil(size.x() / h)));
  grid->ny = std::max(1, static_cast<int>(std::ceil(size.y() / h)));
  grid->nz = std::max(1, static_cast<int>(std::ceil(size.z() / h)));
  const int cells = grid->nx * grid->ny * grid->nz;
  grid->free.assign(cells, 0);
  const double margin = options_.margin_m + h * std::sqrt(3.0) / 2;
  Grid* g = grid.get();
  tbb::parallel_for(0, cells, [&](int i) {
    // The margin on every term (proxy, no-fly, altitude), not just the proxy's.
    g->free[i] = safety_.FreeDistance(g->Centre(i)) >= margin ? 1 : 0;
  });
  grid_ = std::move(grid);
  return *grid_;
}

std::vector<Eigen::Vector3d> TransitionPlanner::ClimbOver(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  const double z0 = std::max(a.z(), b.z());
  for (double z = z0; z <= safety_.MaxZ() + 1e-9; z += options_.climb_step_m) {
    const Eigen::Vector3d a_up(a.x(), a.y(), z), b_up(b.x(), b.y(), z);
    if (!safety_.SegmentSafe(a_up, b_up, options_.margin_m)) continue;
    if (!safety_.SegmentSafe(a, a_up) || !safety_.SegmentSafe(b_up, b)) continue;
    std::vector<Eigen::Vector3d> points = {a};
    for (const Eigen::Vector3d& p : {a_up, b_up, b}) {
      if ((p - points.back()).norm() > 1e-6) points.push_back(p);
    }
    return points;
  }
  return {};
}

namespace {

// The free cell a point connects to with a safe straight leg (nearest first); cell -1 when none.
struct Attachment {
  int cell = -1;
  double cost = kInf;
};

Attachment AttachPoint(const TransitionPlanner::Grid& grid, const SafetyChecker& safety, const CostWeights& w,
                       const Eigen::Vector3d& p) {
  const Eigen::Vector3d rel = (p - grid.origin_m) / grid.h;
  const int cx = static_cast<int>(std::floor(rel.x())), cy = static_cast<int>(std::floor(rel.y())),
            cz = static_cast<int>(std::floor(rel.z()));
  std::vector<std::pair<double, int>> candidates;
  for (int r = 2, z = cz - r; z <= cz + r; ++z) {
    for (int y = cy - r; y <= cy + r; ++y) {
      for (int x = cx - r; x <= cx + r; ++x) {
        if (x < 0 || y < 0 || z < 0 || x >= grid.nx || y >= grid.ny || z >= grid.nz) continue;
        const int i = grid.Index(x, y, z);
        if (grid.free[i]) candidates.emplace_back((grid.Centre(i) - p).norm(), i);
      }
    }
  }
  std::sort(candidates.begin(), candidates.end());
  for (const auto& [distance, i] : candidates) {
    const Eigen::Vector3d c = grid.Centre(i);
    if (safety.SegmentSafe(p, c)) {
      const Eigen::Vector3d d = c - p;
      return {i, w.alpha * d.head<2>().norm() + w.beta * std::abs(d.z())};
    }
  }
  return {};
}

// Dijkstra (heuristic 0) or A* (target >= 0) over the free cells. Returns distances; parents.
void Search(const TransitionPlanner::Grid& grid, const CostWeights& w, int source, int target,
            const std::vector<int>& stop_cells, std::vector<float>* dist, std::vector<int>* parent) {
  const int cells = static_cast<int>(grid.free.size());
  dist->assign(cells, std::numeric_limits<float>::infinity());
  if (parent) parent->assign(cells, -1);
  const Eigen::Vector3d goal = target >= 0 ? grid.Centre(target) : Eigen::Vector3d::Zero();
  auto heuristic = [&](int i) {
    if (target < 0) return 0.0;
    const Eigen::Vector3d d = goal - grid.Centre(i);
    return w.alpha * d.head<2>().norm() + w.beta * std::abs(d.z());
  };
  std::vector<char> stop(cells, 0);
  int remaining = 0;
  for (int c : stop_cells) {
    if (c >= 0 && !stop[c]) stop[c] = 1, ++remaining;
  }
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  (*dist)[source] = 0;
  heap.emplace(heuristic(source), source);
  std::vector<char> done(cells, 0);
  while (!heap.empty()) {
    const int i = heap.top().second;
    heap.pop();
    if (done[i]) continue;
    done[i] = 1;
    if (i == target) return;
    if (stop[i] && --remaining == 0 && target < 0) return;
    const int x = i % grid.nx, y = (i / grid.nx) % grid.ny, z = i / (grid.nx * grid.ny);
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy && !dz) continue;
          const int X = x + dx, Y = y + dy, Z = z + dz;
          if (X < 0 || Y < 0 || Z < 0 || X >= grid.nx || Y >= grid.ny || Z >= grid.nz) continue;
          const int j = grid.Index(X, Y, Z);
          if (!grid.free[j] || done[j]) continue;
          const double step = grid.h * (w.alpha * std::sqrt(double(dx * dx + dy * dy)) + w.beta * std::abs(dz));
          const double value = (*dist)[i] + step;
          if (value < (*dist)[j]) {
            (*dist)[j] = static_cast<float>(value);
            if (parent) (*parent)[j] = i;
            heap.emplace(value + heuristic(j), j);
          }
        }
      }
    }
  }
}

}  // namespace

std::vector<std::vector<double>> TransitionPlanner::GridCosts(const std::vector<Eigen::Vector3d>& sources,
                                                              const std::vector<Eigen::Vector3d>& targets,
                                                              const std::vector<std::vector<int>>* wanted) const {
  std::vector<std::vector<double>> costs(sources.size(), std::vector<double>(targets.size(), kInf));
  if (!options_.use_grid) return costs;
  const Grid& grid = GetGrid();
  std::vector<Attachment> source_cells(sources.size()), target_cells(targets.size());
  tbb::parallel_for(size_t{0}, sources.size(), [&](size_t s) {
    source_cells[s] = AttachPoint(grid, safety_, weights_, sources[s]);
  });
  tbb::parallel_for(size_t{0}, targets.size(), [&](size_t t) {
    target_cells[t] = AttachPoint(grid, safety_, weights_, targets[t]);
  });
  tbb::parallel_for(size_t{0}, sources.size(), [&](size_t s) {
    if (source_cells[s].cell < 0) return;
    std::vector<int> wanted_targets;
    if (wanted) {
      wanted_targets = (*wanted)[s];
    } else {
      for (size_t t = 0; t < targets.size(); ++t) wanted_targets.push_back(static_cast<int>(t));
    }
    std::vector<int> stop_cells;
    for (int t : wanted_targets) {
      if (target_cells[t].cell >= 0) stop_cells.push_back(target_cells[t].cell);
    }
    if (stop_cells.empty()) return;
    std::vector<float> dist;
    Search(grid, weights_, source_cells[s].cell, -1, stop_cells, &dist, nullptr);
    for (int t : wanted_targets) {
      if (target_cells[t].cell < 0) continue;
      const double d = dist[target_cells[t].cell];
      if (std::isfinite(d)) costs[s][t] = source_cells[s].cost + d + target_cells[t].cost;
    }
  });
  return costs;
}

std::vector<Eigen::Vector3d> TransitionPlanner::GridPath(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  if (!options_.use_grid) return {};
  const Grid& grid = GetGrid();
  const Attachment from = AttachPoint(grid, safety_, weights_, a);
  const Attachment to = AttachPoint(grid, safety_, weights_, b);
  if (from.cell < 0 || to.cell < 0) return {};
  std::vector<float> dist;
  std::vector<int> parent;
  Search(grid, weights_, from.cell, to.cell, {}, &dist, &parent);
  if (!std::isfinite(dist[to.cell])) return {};
  std::vector<Eigen::Vector3d> raw = {b};
  for (int c = to.cell; c >= 0; c = parent[c]) raw.push_back(grid.Centre(c));
  raw.push_back(a);
  std::reverse(raw.begin(), raw.end());
  // String pulling: from each kept point, the farthest later point reachable by a safe leg.
  std::vector<Eigen::Vector3d> path = {raw.front()};
  size_t i = 0;
  while (i + 1 < raw.size()) {
    size_t j = i + 1;
    while (j + 1 < raw.size() && safety_.SegmentSafe(raw[i], raw[j + 1], 0.5 * options_.margin_m)) ++j;
    path.push_back(raw[j]);
    i = j;
  }
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    if (!safety_.SegmentSafe(path[k], path[k + 1])) return {};
  }
  return path;
}

Transition TransitionPlanner::Plan(const Eigen::Vector3d& a, const Eigen::Vector3d& in_dir, const Eigen::Vector3d& b,
                                   const Eigen::Vector3d& out_dir) const {
  Transition result;
  if (safety_.SegmentSafe(a, b)) {
    result.points = {a, b};
    result.kind = "straight";
  } else {
    const std::vector<Eigen::Vector3d> climb = ClimbOver(a, b);
    const std::vector<Eigen::Vector3d> around = GridPath(a, b);
    const double climb_cost = climb.empty() ? kInf : PolylineCost(climb, in_dir, out_dir, weights_);
    const double around_cost = around.empty() ? kInf : PolylineCost(around, in_dir, out_dir, weights_);
    if (climb.empty() && around.empty()) {
      result.kind = "none";
      return result;
    }
    result.points = climb_cost <= around_cost ? climb : around;
    result.kind = climb_cost <= around_cost ? "climb" : "around";
  }
  result.feasible = true;
  result.cost = PolylineCost(result.points, in_dir, out_dir, weights_);
  return result;
}

}  // namespace nook::planner
