// The ground height field against closed-form scenes: a flat ground with a hole, a building
// without terrain and with an eave, a slope (exact segment minimum), take-off sites as ground.
#include "core/ground_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/box_mesh.h"

namespace nook {
namespace {

// A w x h grid of 1 m squares at height z(x, y), minus the squares whose lower corner lies in
// the hole [hole_lo, hole_hi).
template <typename Height>
Mesh MakeGround(int w, int h, Height z, Eigen::Vector2i hole_lo = {0, 0}, Eigen::Vector2i hole_hi = {0, 0}) {
  Mesh mesh = testing::EmptyBoxMesh();
  for (int y = 0; y <= h; ++y) {
    for (int x = 0; x <= w; ++x) mesh.positions.emplace_back(x, y, static_cast<float>(z(x, y)));
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (x >= hole_lo.x() && x < hole_hi.x() && y >= hole_lo.y() && y < hole_hi.y()) continue;
      const int i = y * (w + 1) + x;
      mesh.triangles.emplace_back(i, i + 1, i + w + 2);
      mesh.triangles.emplace_back(i, i + w + 2, i + w + 1);
      mesh.triangle_material.insert(mesh.triangle_material.end(), 2, 0);
      mesh.triangle_group.insert(mesh.triangle_group.end(), 2, 0);
    }
  }
  return mesh;
}

TEST(GroundModel, FlatGroundWithAHoleKeepsItsHeightOverTheHole) {
  // 60 x 60 m at z = 5 with a 20 x 20 m hole in the middle: the hole does not open a way under.
  const Mesh mesh = MakeGround(60, 60, [](int, int) { return 5.0; }, {20, 20}, {40, 40});
  const GroundModel ground(mesh);
  EXPECT_NEAR(ground.HeightAt({10, 10}), 5.0, 1e-5);
  EXPECT_NEAR(ground.HeightAt({30, 30}), 5.0, 1e-5);  // the middle of the hole
  EXPECT_NEAR(ground.HeightAboveGround({30, 30, -5}), -10.0, 1e-5);
  EXPECT_NEAR(ground.HeightAt({500, -300}), 5.0, 1e-5);  // beyond the grid: its edge
  EXPECT_NEAR(ground.MaxSlope(), 0.0, 1e-6);
  EXPECT_NEAR(ground.MinHeightAboveGround({0, 30, 10}, {60, 30, -10}), -15.0, 1e-4);
}

TEST(GroundModel, BuildingWithoutTerrainStandsOnItsBaseAndEavesOverTheStreet) {
  // A 10 x 10 x 8 m block on z = 2 with a 1.5 m deep, 0.3 m thick eave slab at 6 m all round.
  Mesh mesh = testing::EmptyBoxMesh();
  testing::AddBox(&mesh, {0, 0, 2}, {10, 10, 10});
  testing::AddBox(&mesh, {-1.5, -1.5, 8}, {11.5, 11.5, 8.3});
  const GroundModel ground(mesh);
  EXPECT_NEAR(ground.HeightAt({5, 5}), 2.0, 1e-5);    // the floor of the block
  EXPECT_NEAR(ground.HeightAt({-1, 5}), 2.0, 1e-5);   // under the eave: the street, not the eave
  EXPECT_NEAR(ground.HeightAt({-40, 5}), 2.0, 1e-5);  // far away: the nearest ground
  EXPECT_LT(ground.HeightAboveGround({-1, 5, 1}), 0.0);
}

TEST(GroundModel, SlopeIsExactAlongSegments) {
  // z = 0.2 x over 100 x 20 m.
  const Mesh mesh = MakeGround(100, 20, [](int x, int) { return 0.2 * x; });
  GroundModelOptions options;
  options.overhang_radius_m = 0.0;  // the plain lowest surface
  const GroundModel ground(mesh, {}, options);
  // A cell holds the lowest point over it (+-0.5 m): 0.2 x 49.5 at the cell centred on x = 50.
  EXPECT_NEAR(ground.HeightAt({50, 10}), 9.9, 1e-4);
  EXPECT_NEAR(ground.HeightAt({50.5, 10}), 10.0, 1e-4);  // bilinear between cell centres
  // A level segment at z = 15 from x = 10 to 90: lowest above ground at x = 90 (15 - 18).
  const double minimum = ground.MinHeightAboveGround({10, 10, 15}, {90, 10, 15});
  EXPECT_NEAR(minimum, ground.HeightAboveGround({90, 10, 15}), 1e-9);
  EXPECT_NEAR(minimum, -3.0, 0.25);
  EXPECT_NEAR(ground.MaxSlope(), 0.2, 0.05);
}

TEST(GroundModel, TakeoffSitesAreGroundAndTheResultIsDeterministic) {
  Mesh mesh = testing::EmptyBoxMesh();
  testing::AddBox(&mesh, {0, 0, 20}, {10, 10, 30});
  const Eigen::Vector3d takeoff(-100, 5, 0);
  const GroundModel ground(mesh, std::span<const Eigen::Vector3d>(&takeoff, 1));
  EXPECT_NEAR(ground.HeightAt({-100, 5}), 0.0, 1e-5);
  EXPECT_NEAR(ground.HeightAt({5, 5}), 20.0, 1e-5);
  const GroundModel again(mesh, std::span<const Eigen::Vector3d>(&takeoff, 1));
  for (double x = -120; x < 40; x += 3.7) {
    EXPECT_EQ(ground.HeightAt({x, 5}), again.HeightAt({x, 5}));
  }
}

TEST(GroundModel, EmptySceneHasNoGround) {
  const GroundModel ground(testing::EmptyBoxMesh());
  EXPECT_TRUE(ground.empty());
  EXPECT_TRUE(std::isinf(ground.HeightAt({0, 0})));
  EXPECT_GT(ground.HeightAboveGround({0, 0, -1e6}), 0.0);
}

}  // namespace
}  // namespace nook
