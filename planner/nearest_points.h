// The k nearest neighbours of every point of a set, through a uniform grid over the points (cells
// holding about k points each), so that a flight path's leg tests grow with the number of strip
// ends instead of its square.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace nook::planner {

// Per point, the indices of its min(k, n - 1) nearest other points, nearest first (ties by
// index: deterministic).
std::vector<std::vector<int>> NearestPoints(const std::vector<Eigen::Vector3d>& points, int k);

}  // namespace nook::planner
