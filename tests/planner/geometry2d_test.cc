// Closed-form checks of the planar helpers: hull, minimum-area rectangle, Douglas-Peucker, bands.
#include "planner/geometry2d.h"

#include <gtest/gtest.h>

#include <cmath>

namespace nook::planner {
namespace {

TEST(Geometry2d, ConvexHullIsCounterClockwiseWithoutInteriorPoints) {
  const Polygon2 hull = ConvexHull({{0, 0}, {4, 0}, {4, 3}, {0, 3}, {2, 1}, {2, 0}, {1, 2}});
  ASSERT_EQ(hull.size(), 4u);
  EXPECT_NEAR(SignedArea(hull), 12.0, 1e-12);
}

TEST(Geometry2d, MinimumAreaRectangleOfARotatedRectangle) {
  // A 10 x 4 rectangle turned by 30 degrees.
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  Polygon2 rectangle;
  for (const auto& [x, y] : {std::pair{-5.0, -2.0}, {5.0, -2.0}, {5.0, 2.0}, {-5.0, 2.0}}) {
    rectangle.emplace_back(c * x - s * y + 7, s * x + c * y - 3);
  }
  const OrientedRectangle best = MinimumAreaRectangle(rectangle);
  EXPECT_NEAR(best.length_m, 10.0, 1e-9);
  EXPECT_NEAR(best.width_m, 4.0, 1e-9);
  EXPECT_NEAR(std::abs(best.long_axis.dot(Eigen::Vector2d(c, s))), 1.0, 1e-9);
  EXPECT_NEAR((best.center - Eigen::Vector2d(7, -3)).norm(), 0.0, 1e-9);
}

TEST(Geometry2d, DouglasPeuckerKeepsCornersDropsNoise) {
  std::vector<Eigen::Vector2d> polyline;
  for (int i = 0; i <= 10; ++i) polyline.emplace_back(i, (i % 2) * 0.01);  // a noisy straight run
  for (int i = 1; i <= 10; ++i) polyline.emplace_back(10, i);             // then a corner
  const std::vector<int> kept = DouglasPeucker(polyline, 0.05);
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_EQ(kept[0], 0);
  EXPECT_EQ(kept[1], 10);
  EXPECT_EQ(kept[2], 20);
  const std::vector<int> ring = DouglasPeuckerClosed({{0, 0}, {1, 0.001}, {2, 0}, {2, 2}, {1, 2.001}, {0, 2}}, 0.01);
  EXPECT_EQ(ring.size(), 4u);
}

TEST(Geometry2d, BandExtentOfATriangle) {
  // Triangle (0,0) (10,0) (0,10): the band y in [4, 6] spans x in [0, 6].
  double lo = 0, hi = 0;
  ASSERT_TRUE(BandExtent({{0, 0}, {10, 0}, {0, 10}}, Eigen::Vector2d::UnitX(), Eigen::Vector2d::UnitY(), 4, 6, &lo, &hi));
  EXPECT_NEAR(lo, 0.0, 1e-12);
  EXPECT_NEAR(hi, 6.0, 1e-12);
  EXPECT_FALSE(BandExtent({{0, 0}, {10, 0}, {0, 10}}, Eigen::Vector2d::UnitX(), Eigen::Vector2d::UnitY(), 11, 12, &lo, &hi));
}

TEST(Geometry2d, PointInPolygon) {
  const Polygon2 l_shape = {{0, 0}, {30, 0}, {30, 10}, {12, 10}, {12, 25}, {0, 25}};
  EXPECT_TRUE(PointInPolygon({5, 20}, l_shape));
  EXPECT_FALSE(PointInPolygon({20, 20}, l_shape));
}

}  // namespace
}  // namespace nook::planner
