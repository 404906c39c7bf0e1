// Exposure (evaluation/exposure.h): surface that no camera anywhere can see is not target. A box
// closed inside another box is wholly unexposed, a box outside wholly exposed, a column standing
// half inside a wall exactly half; an underside only where a camera fits under it; EvaluatePlan
// leaves the unexposed triangles out of the target and says how much it left out.
#include "evaluation/exposure.h"

#include <gtest/gtest.h>

#include <array>

#include "evaluation/evaluate.h"
#include "tests/box_mesh.h"
#include "tests/evaluation/synthetic_scenes.h"

namespace nook {
namespace {

using testing::AddBox;

// Per triangle, the exposed share of its elements at `elements_per_m2`.
std::vector<float> ExposedFractionsOf(const Mesh& mesh, double elements_per_m2,
                                      const evaluation::ExposureOptions& options = {}) {
  const RayCaster caster(mesh);
  evaluation::SurfaceModel model = evaluation::BuildSurfaceModel(mesh, elements_per_m2);
  model.exposed = evaluation::ExposedElements(model, caster, options);
  return evaluation::ExposedFractions(model);
}

TEST(Exposure, EnclosedSurfaceIsUnexposedAndOpenSurfaceExposed) {
  Mesh mesh = testing::EmptyBoxMesh();
  const int outer = AddBox(&mesh, {0, 0, 0}, {20, 20, 20});
  const int inner = AddBox(&mesh, {8, 8, 8}, {12, 12, 12});
  const int outside = AddBox(&mesh, {30, 0, 0}, {34, 4, 4});
  const std::vector<float> exposed = ExposedFractionsOf(mesh, 4.0);
  ASSERT_EQ(exposed.size(), static_cast<size_t>(mesh.NumTriangles()));
  // Faces 0-1 of a box are its bottom: with nothing under them, the base of the model (no
  // camera flies beneath it).
  for (int t = outer; t < outer + 12; ++t) EXPECT_FLOAT_EQ(exposed[t], t < outer + 2 ? 0.0f : 1.0f) << t;
  for (int t = inner; t < inner + 12; ++t) EXPECT_FLOAT_EQ(exposed[t], 0.0f) << t;
  for (int t = outside; t < outside + 12; ++t) EXPECT_FLOAT_EQ(exposed[t], t < outside + 2 ? 0.0f : 1.0f) << t;
}

TEST(Exposure, UndersidesAreOpenWhereACameraFitsUnderThem) {
  Mesh mesh = testing::EmptyBoxMesh();
  AddBox(&mesh, {-50, -50, -1}, {50, 50, 0});           // the ground
  const int high = AddBox(&mesh, {0, 0, 6}, {10, 10, 7});   // a slab 6 m up (an eave, a balcony)
  const int low = AddBox(&mesh, {20, 0, 1.5}, {30, 10, 2});  // a bench 1.5 m up: no room
  const int sitting = AddBox(&mesh, {0, 20, 0}, {10, 30, 4});  // a block on the ground
  const std::vector<float> exposed = ExposedFractionsOf(mesh, 4.0);
  EXPECT_FLOAT_EQ(exposed[high], 1.0f);
  EXPECT_FLOAT_EQ(exposed[high + 1], 1.0f);
  EXPECT_FLOAT_EQ(exposed[low], 0.0f);
  EXPECT_FLOAT_EQ(exposed[low + 1], 0.0f);
  EXPECT_FLOAT_EQ(exposed[sitting], 0.0f);
  EXPECT_FLOAT_EQ(exposed[sitting + 2], 1.0f);  // its top
}

// The drone keeps the mission's clearance under an underside too: a camera looking up at a soffit
// 4 m above the ground from 3 m away (at most 25 degrees up) would be 2.7 m above the ground.
TEST(Exposure, UndersideNeedsRoomForTheMissionsClearance) {
  Mesh mesh = testing::EmptyBoxMesh();
  AddBox(&mesh, {-50, -50, -1}, {50, 50, 0});             // the ground
  const int eave = AddBox(&mesh, {0, 0, 4}, {10, 10, 4.5});  // its underside 4 m up
  evaluation::ExposureOptions options;
  ASSERT_EQ(options.camera_clearance_m, 3.0);
  std::vector<float> exposed = ExposedFractionsOf(mesh, 4.0, options);
  EXPECT_FLOAT_EQ(exposed[eave], 0.0f);
  EXPECT_FLOAT_EQ(exposed[eave + 1], 0.0f);
  EXPECT_FLOAT_EQ(exposed[eave + 2], 1.0f);  // its top
  options.camera_clearance_m = 1.5;  // 3.4 m up, 1.9 m above the ground: room
  exposed = ExposedFractionsOf(mesh, 4.0, options);
  EXPECT_FLOAT_EQ(exposed[eave], 1.0f);
  EXPECT_FLOAT_EQ(exposed[eave + 1], 1.0f);
}

// A quad a-b-c-d appended with its normal along `facing` (reversed when needed).
int AddFacing(Mesh* mesh, std::array<Eigen::Vector3d, 4> quad, const Eigen::Vector3d& facing) {
  if ((quad[1] - quad[0]).cross(quad[2] - quad[0]).dot(facing) < 0) std::swap(quad[1], quad[3]);
  const int first_triangle = mesh->NumTriangles();
  const int first = mesh->NumVertices();
  for (const Eigen::Vector3d& p : quad) mesh->positions.push_back((p - mesh->origin_m).cast<float>());
  mesh->triangles.emplace_back(first, first + 1, first + 2);
  mesh->triangles.emplace_back(first, first + 2, first + 3);
  mesh->triangle_material.insert(mesh->triangle_material.end(), 2, 0);
  mesh->triangle_group.insert(mesh->triangle_group.end(), 2, 0);
  return first_triangle;
}

TEST(Exposure, SoffitFacingTheWallItOverhangsHasNoRoomForACamera) {
  Mesh mesh = testing::EmptyBoxMesh();
  AddBox(&mesh, {-50, -50, -1}, {50, 50, 0});    // the ground
  AddBox(&mesh, {10, -10, 0}, {12, 20, 15});     // a wall, longer than the soffit
  // Two 45-degree undersides 6 m up: one facing the wall 0.3 m away, one facing open space.
  const Eigen::Vector3d to_wall = Eigen::Vector3d(1, 0, -1).normalized(), away = Eigen::Vector3d(-1, 0, -1).normalized();
  const int facing_wall = AddFacing(&mesh, {{{9.0, 0, 6.0}, {9.7, 0, 6.7}, {9.7, 10, 6.7}, {9.0, 10, 6.0}}}, to_wall);
  const int facing_out = AddFacing(&mesh, {{{-5.0, 0, 6.7}, {-4.3, 0, 6.0}, {-4.3, 10, 6.0}, {-5.0, 10, 6.7}}}, away);
  ASSERT_GT(mesh.FaceNormal(facing_wall).dot(to_wall), 0.999);
  ASSERT_GT(mesh.FaceNormal(facing_out).dot(away), 0.999);
  const std::vector<float> exposed = ExposedFractionsOf(mesh, 16.0);
  EXPECT_FLOAT_EQ(exposed[facing_wall], 0.0f);
  EXPECT_FLOAT_EQ(exposed[facing_wall + 1], 0.0f);
  EXPECT_FLOAT_EQ(exposed[facing_out], 1.0f);
  EXPECT_FLOAT_EQ(exposed[facing_out + 1], 1.0f);
}

TEST(Exposure, ColumnHalfInsideAWallIsHalfExposed) {
  Mesh mesh = testing::EmptyBoxMesh();
  AddBox(&mesh, {0, 0, 0}, {20, 20, 10});  // a closed building
  // A 1 x 1 m column from x = 19.5 to 20.5: half of its +/-Y sides lie inside the building.
  const int column = AddBox(&mesh, {19.5, 9.5, 2}, {20.5, 10.5, 8});
  const RayCaster caster(mesh);
  evaluation::SurfaceModel model = evaluation::BuildSurfaceModel(mesh, 64.0);
  model.exposed = evaluation::ExposedElements(model, caster);
  const std::vector<float> exposed = evaluation::ExposedFractions(model);
  // Faces of the column: 0-1 bottom, 2-3 top, 4-5 -Y, 6-7 +Y, 8-9 -X (inside), 10-11 +X (outside).
  double side_area = 0, side_exposed = 0;
  for (int t : {column + 4, column + 5, column + 6, column + 7}) {
    side_area += mesh.TriangleArea(t);
    side_exposed += mesh.TriangleArea(t) * exposed[t];
  }
  EXPECT_NEAR(side_exposed / side_area, 0.5, 0.05);
  // Element by element: those inside the wall (x < 20) are closed, those outside open.
  for (int t : {column + 4, column + 5, column + 6, column + 7}) {
    const int k = model.Frame(t).samples_per_side;
    for (int j = 0; j < k * k; ++j) {
      const double x = model.ElementCentre(t, j).x();
      if (std::abs(x - 20.0) < 0.1) continue;  // elements on the wall line: either
      EXPECT_EQ(model.Exposed(model.element_begin[t] + j), x > 20.0) << "triangle " << t << " element " << j << " x " << x;
    }
  }
  EXPECT_FLOAT_EQ(exposed[column + 8], 0.0f);
  EXPECT_FLOAT_EQ(exposed[column + 10], 1.0f);
}

TEST(Exposure, EvaluationLeavesUnexposedTrianglesOutOfTheTarget) {
  // The closed-form facade with a closed box behind it (inside nothing) and one inside a closed
  // shell: only the latter drops out of the target.
  Mesh mesh = testing::MakeFacade(2.0);
  const int shell = AddBox(&mesh, {0, 30, 0}, {20, 50, 20});
  const int hidden = AddBox(&mesh, {8, 38, 8}, {12, 42, 12});
  const Camera camera = testing::SmallCamera();
  const Plan plan = testing::MakeFacadePlan(camera, 10.0, {4.0, 10.0, 16.0}, {5.0, 15.0, 25.0, 35.0}, 0.1);
  evaluation::EvaluateOptions options = testing::QuietOptions();
  options.selection.all = true;
  const evaluation::Evaluation result = evaluation::EvaluatePlan(plan, mesh, {}, options);
  double hidden_area = 0;
  for (int t = hidden; t < hidden + 12; ++t) {
    EXPECT_EQ(result.target.mask[t], 0) << t;
    hidden_area += mesh.TriangleArea(t);
  }
  // The shell's bottom (faces 0-1) has nothing under it: the base of the model, unexposed too.
  for (int t = shell; t < shell + 12; ++t) EXPECT_EQ(result.target.mask[t], t < shell + 2 ? 0 : 1) << t;
  const double base_area = mesh.TriangleArea(shell) + mesh.TriangleArea(shell + 1);
  EXPECT_EQ(result.target.rule_json["unexposed"]["triangles"], 14);
  EXPECT_NEAR(result.target.rule_json["unexposed"]["area_m2"].get<double>(), hidden_area + base_area, 1e-6);
}

}  // namespace
}  // namespace nook
