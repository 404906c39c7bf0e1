// Planar helpers of the planner: polygons in the XY plane of the proxy frame (footprints, regions,
// tops), the minimum-area enclosing rectangle (paper 3.3: tops are divided along its short side)
// and Douglas-Peucker simplification of cross-sections (paper 3.3).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace nook::planner {

using Polygon2 = std::vector<Eigen::Vector2d>;

// Shoelace area, positive for counter-clockwise polygons.
double SignedArea(const Polygon2& polygon);
// Even-odd test; points on the boundary may go either way.
bool PointInPolygon(const Eigen::Vector2d& point, const Polygon2& polygon);
// Distance from `point` to the polygon's boundary (its nearest edge), inside or out.
double DistanceToBoundary(const Eigen::Vector2d& point, const Polygon2& polygon);
// Convex hull (Andrew's monotone chain), counter-clockwise, collinear points dropped. Fewer than
// 3 distinct points give what there is.
Polygon2 ConvexHull(std::vector<Eigen::Vector2d> points);

// Minimum-area rectangle enclosing a convex polygon (rotating calipers over the hull's edges).
struct OrientedRectangle {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d long_axis = Eigen::Vector2d::UnitX();  // unit, along the longer side
  double length_m = 0.0;                                 // along long_axis
  double width_m = 0.0;                                  // across (<= length_m)
};
OrientedRectangle MinimumAreaRectangle(const Polygon2& convex_polygon);

// Douglas-Peucker: indices of the kept points of an open polyline (first and last always kept),
// every dropped point within `tolerance_m` of the simplified polyline.
std::vector<int> DouglasPeucker(const std::vector<Eigen::Vector2d>& polyline, double tolerance_m);
// The same for a closed ring (no repeated first point): splits at the two farthest-apart points.
std::vector<int> DouglasPeuckerClosed(const std::vector<Eigen::Vector2d>& ring, double tolerance_m);

// Extent along `axis` (through `origin`) of the part of `polygon` whose coordinate along `across`
// lies in [lo, hi]: the chord range a structure line at that band must cover. False when the band
// misses the polygon.
bool BandExtent(const Polygon2& polygon, const Eigen::Vector2d& axis, const Eigen::Vector2d& across,
                double lo, double hi, double* min_along, double* max_along);

}  // namespace nook::planner
