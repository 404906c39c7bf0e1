#include "core/polygon_triangulation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace nook {
namespace {

using Ring2 = std::vector<Eigen::Vector2d>;

// Sum of the triangles' signed areas over the rings' points numbered in order; every triangle
// must turn the way `sign` says and have an area.
double TriangulatedArea(const std::vector<Ring2>& rings, const PolygonTriangulation& result, double sign) {
  std::vector<Eigen::Vector2d> points;
  for (const Ring2& ring : rings) points.insert(points.end(), ring.begin(), ring.end());
  double area = 0;
  for (const Eigen::Vector3i& t : result.triangles) {
    const Eigen::Vector2d a = points[t[0]], b = points[t[1]], c = points[t[2]];
    const double twice = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    EXPECT_GT(sign * twice, 0) << t.transpose();
    area += twice / 2;
  }
  return sign * area;
}

Ring2 Square(double x0, double y0, double side) {
  return {{x0, y0}, {x0 + side, y0}, {x0 + side, y0 + side}, {x0, y0 + side}};
}

TEST(PolygonTriangulationTest, ConvexAndConcaveRings) {
  const std::vector<Ring2> square = {Square(0, 0, 2)};
  const PolygonTriangulation quad = TriangulatePolygon(square);
  EXPECT_EQ(quad.triangles.size(), 2u);
  EXPECT_NEAR(TriangulatedArea(square, quad, 1), 4.0, 1e-12);
  // An L of area 3, clockwise: the triangles keep the ring's winding.
  const std::vector<Ring2> l_shape = {{{0, 0}, {0, 2}, {1, 2}, {1, 1}, {2, 1}, {2, 0}}};
  const PolygonTriangulation l = TriangulatePolygon(l_shape);
  EXPECT_EQ(l.triangles.size(), 4u);
  EXPECT_NEAR(TriangulatedArea(l_shape, l, -1), 3.0, 1e-12);
  EXPECT_EQ(l.forced_clips, 0);
}

TEST(PolygonTriangulationTest, HolesAreCutOut) {
  // 10 x 10 with a 4 x 4 hole (written counter-clockwise too: windings are normalised) and a
  // triangular one: 100 - 16 - 2 = 82.
  const std::vector<Ring2> rings = {Square(0, 0, 10), Square(1, 1, 4), {{7, 7}, {9, 7}, {9, 9}}};
  const PolygonTriangulation result = TriangulatePolygon(rings);
  EXPECT_NEAR(TriangulatedArea(rings, result, 1), 82.0, 1e-9);
  EXPECT_EQ(result.holes_dropped, 0);
  EXPECT_EQ(result.forced_clips, 0);
  // n corners in all and h holes make n - 2 + 2 h triangles.
  EXPECT_EQ(result.triangles.size(), 11u - 2 + 2 * 2);
}

TEST(PolygonTriangulationTest, DegenerateRingsGiveNothing) {
  EXPECT_TRUE(TriangulatePolygon(std::vector<Ring2>{{{0, 0}, {1, 1}, {2, 2}}}).triangles.empty());  // collinear
  EXPECT_TRUE(TriangulatePolygon(std::vector<Ring2>{{{0, 0}, {1, 0}, {1, 0}, {0, 0}}}).triangles.empty());
  // Repeated corners and a closing corner equal to the first are dropped, not triangulated.
  const std::vector<Ring2> closed = {{{0, 0}, {1, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}}};
  const PolygonTriangulation result = TriangulatePolygon(closed);
  EXPECT_EQ(result.triangles.size(), 2u);
  EXPECT_NEAR(TriangulatedArea(closed, result, 1), 1.0, 1e-12);
  // A hole of no area is dropped and counted.
  const std::vector<Ring2> flat_hole = {Square(0, 0, 4), {{1, 1}, {2, 2}, {3, 3}}};
  const PolygonTriangulation with_flat_hole = TriangulatePolygon(flat_hole);
  EXPECT_EQ(with_flat_hole.holes_dropped, 1);
  EXPECT_NEAR(TriangulatedArea(flat_hole, with_flat_hole, 1), 16.0, 1e-12);
}

TEST(PolygonTriangulationTest, NewellNormalAndSpacePolygons) {
  // A 3 x 2 wall facing -y (counter-clockwise seen from -y) at LV95 coordinates.
  const Eigen::Vector3d base(2683000.25, 1247000.5, 410.0);
  const std::vector<Eigen::Vector3d> wall = {base, base + Eigen::Vector3d(0, 0, 2), base + Eigen::Vector3d(-3, 0, 2),
                                             base + Eigen::Vector3d(-3, 0, 0)};
  const Eigen::Vector3d normal = NewellNormal(wall);
  EXPECT_NEAR(normal.norm() / 2, 6.0, 1e-6);
  EXPECT_NEAR(normal.normalized().y(), -1.0, 1e-9);
  const PolygonTriangulation result = TriangulatePolygon(std::vector<std::vector<Eigen::Vector3d>>{wall});
  ASSERT_EQ(result.triangles.size(), 2u);
  double area = 0;
  for (const Eigen::Vector3i& t : result.triangles) {
    const Eigen::Vector3d n = (wall[t[1]] - wall[t[0]]).cross(wall[t[2]] - wall[t[0]]);
    EXPECT_LT(n.y(), 0);  // wound like the ring
    area += n.norm() / 2;
  }
  EXPECT_NEAR(area, 6.0, 1e-6);
}

TEST(PolygonTriangulationTest, ManyCornersWithHoles) {
  // A 64-gon (radius 10) with 8 small square holes on a circle: area by formula.
  const int n = 64;
  std::vector<Ring2> rings(1);
  for (int k = 0; k < n; ++k) {
    const double angle = 2 * M_PI * k / n;
    rings[0].emplace_back(10 * std::cos(angle), 10 * std::sin(angle));
  }
  double expected = 0.5 * n * 100 * std::sin(2 * M_PI / n);
  for (int h = 0; h < 8; ++h) {
    const double angle = 2 * M_PI * h / 8 + 0.1;
    rings.push_back(Square(6 * std::cos(angle) - 0.5, 6 * std::sin(angle) - 0.5, 1.0));
    expected -= 1.0;
  }
  const PolygonTriangulation result = TriangulatePolygon(rings);
  EXPECT_NEAR(TriangulatedArea(rings, result, 1), expected, 1e-9);
  EXPECT_EQ(result.forced_clips, 0);
  EXPECT_EQ(result.triangles.size(), static_cast<size_t>(n + 8 * 4 - 2 + 2 * 8));
}

}  // namespace
}  // namespace nook
