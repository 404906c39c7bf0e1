// Outward orientation (core/orientation.h): faces wound inwards are turned round, everything else
// keeps its winding; the real Ingolstadt LoD3 walls that the source winds inwards come out facing
// the street.
#include "core/orientation.h"

#include <gtest/gtest.h>

#include "core/mesh_io.h"
#include "tests/box_mesh.h"
#include "tests/test_support.h"

namespace nook {
namespace {

using testing::AddBox;

bool FacesAwayFrom(const Mesh& mesh, int t, const Eigen::Vector3d& centre) {
  return mesh.FaceNormal(t).dot(mesh.TriangleCentroid(t) - centre) > 0;
}

TEST(OrientFacesOutward, TurnsRoundExactlyTheFacesWoundInwards) {
  Mesh mesh = testing::EmptyBoxMesh();
  AddBox(&mesh, {0, 0, 0}, {10, 6, 4});
  for (int t : {1, 4, 9}) std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
  const double wrong_area = mesh.TriangleArea(1) + mesh.TriangleArea(4) + mesh.TriangleArea(9);
  const RayCaster caster(mesh);
  const OrientationReport report = OrientFacesOutward(&mesh, caster);
  EXPECT_EQ(report.flipped, 3);
  EXPECT_NEAR(report.flipped_area_m2, wrong_area, 1e-9);
  for (int t = 0; t < mesh.NumTriangles(); ++t) EXPECT_TRUE(FacesAwayFrom(mesh, t, {5, 3, 2})) << t;
  // Idempotent: a second pass finds nothing.
  EXPECT_EQ(OrientFacesOutward(&mesh, caster).flipped, 0);
}

TEST(OrientFacesOutward, KeepsOpenAndEnclosedFacesAsTheyAre) {
  Mesh mesh = testing::EmptyBoxMesh();
  AddBox(&mesh, {0, 0, 0}, {20, 20, 20});
  // A box inside the closed one: both its sides see only the inside of the outer box.
  AddBox(&mesh, {8, 8, 8}, {12, 12, 12});
  // An inner face wound "inwards": closed on both sides, so it keeps its winding.
  std::swap(mesh.triangles[12][1], mesh.triangles[12][2]);
  // A free-standing wall, open on both sides, wound either way.
  const int first = mesh.NumVertices();
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(30, 0, 0), Eigen::Vector3d(40, 0, 0), Eigen::Vector3d(40, 0, 10)}) {
    mesh.positions.push_back((p - mesh.origin_m).cast<float>());
  }
  mesh.triangles.emplace_back(first, first + 2, first + 1);
  mesh.triangle_material.push_back(0);
  mesh.triangle_group.push_back(0);
  const std::vector<Eigen::Vector3i> before = mesh.triangles;
  const RayCaster caster(mesh);
  EXPECT_EQ(OrientFacesOutward(&mesh, caster).flipped, 0);
  EXPECT_EQ(mesh.triangles, before);
}

// A sloping ground that runs through a building open at the bottom (walls and roof, as city
// models and the generalisation suite build them): the ground cell inside is closed above (the
// building) while rays from under it escape below the walls. It is terrain and keeps facing up.
TEST(OrientFacesOutward, GroundThroughABuildingKeepsFacingUp) {
  Mesh mesh = testing::EmptyBoxMesh();
  auto add = [&mesh](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    const int first = mesh.NumVertices();
    for (const Eigen::Vector3d& p : {a, b, c}) mesh.positions.push_back((p - mesh.origin_m).cast<float>());
    mesh.triangles.emplace_back(first, first + 1, first + 2);
    mesh.triangle_material.push_back(0);
    mesh.triangle_group.push_back(0);
    return mesh.NumTriangles() - 1;
  };
  auto ground = [](double x, double y) { return Eigen::Vector3d(x, y, 0.05 * x); };
  std::vector<int> ground_triangles;
  const double cells[4] = {-40, -40.0 / 3, 40.0 / 3, 40};  // the middle cell lies inside the building
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double x0 = cells[i], x1 = cells[i + 1], y0 = cells[j], y1 = cells[j + 1];
      ground_triangles.push_back(add(ground(x0, y0), ground(x1, y0), ground(x1, y1)));
      ground_triangles.push_back(add(ground(x0, y0), ground(x1, y1), ground(x0, y1)));
    }
  }
  // Walls from below the ground to 10 m, outward, and a roof; no floor.
  const Eigen::Vector2d corners[4] = {{-15, -15}, {15, -15}, {15, 15}, {-15, 15}};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d a = corners[k], b = corners[(k + 1) % 4];
    add({a.x(), a.y(), -3}, {b.x(), b.y(), -3}, {b.x(), b.y(), 10});
    add({a.x(), a.y(), -3}, {b.x(), b.y(), 10}, {a.x(), a.y(), 10});
  }
  add({-15, -15, 10}, {15, -15, 10}, {15, 15, 10});
  add({-15, -15, 10}, {15, 15, 10}, {-15, 15, 10});
  const RayCaster caster(mesh);
  EXPECT_EQ(OrientFacesOutward(&mesh, caster).flipped, 0);
  for (int t : ground_triangles) EXPECT_GT(mesh.FaceNormal(t).z(), 0.99) << t;
}

TEST(OrientFacesOutward, IngolstadtWallsFaceTheStreetAfterLoading) {
  NOOK_REQUIRE_SHARED_DATA();
  const auto obj = testing::SharedDataDir() / "ingolstadt_lod3" / "4018115" / "4018115.obj";
  MeshLoadOptions as_is;
  as_is.orient_outward = false;
  const Mesh raw = LoadMesh(obj, as_is);
  const Mesh oriented = LoadMesh(obj);
  ASSERT_EQ(raw.NumTriangles(), oriented.NumTriangles());
  // Share of the WallSurface area whose front side looks out into open space along its normal.
  auto open_wall_share = [](const Mesh& mesh) {
    const RayCaster caster(mesh);
    const auto wall = std::find(mesh.groups.begin(), mesh.groups.end(), "WallSurface") - mesh.groups.begin();
    double open = 0, total = 0;
    for (int t = 0; t < mesh.NumTriangles(); ++t) {
      const Eigen::Vector3d n = mesh.FaceNormal(t);
      if (mesh.triangle_group[t] != wall || std::abs(n.z()) > 0.3) continue;
      total += mesh.TriangleArea(t);
      if (!caster.Occluded({mesh.TriangleCentroid(t) + 0.005 * n, n, 0.0, 1e9})) open += mesh.TriangleArea(t);
    }
    return open / total;
  };
  const double before = open_wall_share(raw), after = open_wall_share(oriented);
  std::printf("Ingolstadt 4018115: WallSurface area looking out along its normal %.1f %% -> %.1f %%\n", 100 * before,
              100 * after);
  EXPECT_LT(before, 0.5);  // the source winds most of its walls inwards
  EXPECT_GT(after, 0.85);  // the rest look into reveals and corners, not into the house
}

}  // namespace
}  // namespace nook
