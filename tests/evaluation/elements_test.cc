// Coverage on surface elements, closed form: a flat ground of two triangles, each far larger
// than a photo, seen by nadir views whose footprints are known rectangles. The covered area must
// be the area of the union of the footprints (seen at least once, min_views 1), or of the area
// two footprints share (min_views 2), to within the elements cut by a footprint's edge; whole
// triangles would give 0 % or 100 %.
#include <gtest/gtest.h>

#include <cmath>

#include "evaluation/evaluate.h"
#include "evaluation/surface_samples.h"
#include "tests/evaluation/synthetic_scenes.h"

namespace nook::evaluation {
namespace {

using testing::QuietOptions;
using testing::SmallCamera;

// The ground z = 0, x in [0, 120], y in [0, 80], as two triangles facing up.
Mesh TwoTriangleGround() {
  Mesh mesh;
  mesh.materials.emplace_back();
  mesh.groups.push_back("ground");
  mesh.origin_m = Eigen::Vector3d(60, 40, 0);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(120, 0, 0), Eigen::Vector3d(120, 80, 0),
                                   Eigen::Vector3d(0, 80, 0)}) {
    mesh.positions.push_back((p - mesh.origin_m).cast<float>());
  }
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  mesh.triangle_material = {0, 0};
  mesh.triangle_group = {0, 0};
  return mesh;
}

// Nadir views (pitch -90, heading 0) at height `height_m` over the given XY centres. With
// SmallCamera (100 x 80 px, f = 100 px) at 30 m a footprint is 30 m (image x) by 24 m.
Plan NadirPlan(const std::vector<Eigen::Vector2d>& centres_m, double height_m) {
  Plan plan;
  plan.camera = SmallCamera();
  plan.requirements.gsd_m = height_m / plan.camera.FocalPx();
  plan.stand_off_m = height_m;
  plan.generator = "test";
  Strip strip;
  strip.id = "s0";
  strip.object = -1;
  strip.kind = "top";
  for (size_t v = 0; v < centres_m.size(); ++v) {
    Viewpoint viewpoint;
    viewpoint.id = "s0_v" + std::to_string(v);
    viewpoint.position_m = Eigen::Vector3d(centres_m[v].x(), centres_m[v].y(), height_m);
    viewpoint.heading_deg = 0;
    viewpoint.pitch_deg = -90;
    viewpoint.target_m = Eigen::Vector3d(centres_m[v].x(), centres_m[v].y(), 0);
    viewpoint.distance_m = height_m;
    strip.viewpoints.push_back(viewpoint);
  }
  plan.strips.push_back(strip);
  return plan;
}

// The footprint's side along X and Y of a nadir view at heading 0: the image's x axis lies along
// world X or Y depending on the camera convention, so it is measured, not assumed.
Eigen::Vector2d FootprintSides(const Plan& plan) {
  const Viewpoint& v = plan.strips[0].viewpoints[0];
  const Eigen::Isometry3d world_from_camera = WorldFromCamera(v.Pose());
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (double u : {0.0, static_cast<double>(plan.camera.width_px)}) {
    for (double w : {0.0, static_cast<double>(plan.camera.height_px)}) {
      const Eigen::Vector3d ray = world_from_camera.linear() * plan.camera.PixelRay(Eigen::Vector2d(u, w));
      const Eigen::Vector3d ground = v.position_m + ray * (-v.position_m.z() / ray.z());
      lo = lo.cwiseMin(ground.head<2>());
      hi = hi.cwiseMax(ground.head<2>());
    }
  }
  return hi - lo;
}

constexpr double kHeightM = 30.0;

struct Covered {
  double area_m2 = 0;
  double element_side_m = 0;  // of the ground's elements: sqrt of their area
};

Covered CoveredArea(const Plan& plan, int min_views) {
  const Mesh mesh = TwoTriangleGround();
  EvaluateOptions options = QuietOptions();
  options.spec.min_views = min_views;
  options.spec.target.all = true;
  const Evaluation e = EvaluatePlan(plan, mesh, {}, options);
  EXPECT_NEAR(e.mission.target.target_area_m2, 120.0 * 80.0, 1e-6);
  return {e.mission.target.covered_area_m2, std::sqrt(e.areas_m2[0] / e.triangles[0].elements)};
}

TEST(ElementsClosedForm, NadirFootprintsCoverTheirUnionOnTwoTriangles) {
  // Six footprints edge to edge (3 x 2) in the ground's interior: the union is 6 footprints.
  const Eigen::Vector2d side = FootprintSides(NadirPlan({{60, 40}}, kHeightM));
  ASSERT_NEAR(side.x() * side.y(), 720.0, 1e-6);
  std::vector<Eigen::Vector2d> centres;
  const Eigen::Vector2d start(60 - side.x(), 40 - side.y() / 2);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 2; ++j) centres.push_back(start + Eigen::Vector2d(i * side.x(), j * side.y()));
  }
  const double union_area = 6 * side.x() * side.y();
  const Covered covered = CoveredArea(NadirPlan(centres, kHeightM), 1);
  // An element cut by the union's outline counts whole or not at all: the error is at most a
  // band half an element wide along the outline (unbiased, so in practice far less).
  const double outline = 2 * (3 * side.x() + 2 * side.y());
  EXPECT_NEAR(covered.area_m2, union_area, 0.5 * covered.element_side_m * outline) << "union " << union_area << " m2";
  EXPECT_NEAR(covered.area_m2 / union_area, 1.0, 0.03);
}

TEST(ElementsClosedForm, TwoViewsCoverExactlyTheOverlapOfTheirFootprints) {
  const Eigen::Vector2d side = FootprintSides(NadirPlan({{60, 40}}, kHeightM));
  // Two footprints offset by half a footprint along X: they share (sx / 2) x sy, and the rays
  // from a shared point to the two cameras are ~27 degrees apart (parallax well above 5).
  const Plan plan = NadirPlan({{60 - side.x() / 4, 40}, {60 + side.x() / 4, 40}}, kHeightM);
  const double overlap = 0.5 * side.x() * side.y();
  const Covered two = CoveredArea(plan, 2);
  EXPECT_NEAR(two.area_m2, overlap, 0.5 * two.element_side_m * 2 * (side.x() / 2 + side.y())) << "overlap " << overlap;
  EXPECT_NEAR(two.area_m2 / overlap, 1.0, 0.05);
  // min_views 1: the union, 1.5 footprints.
  const double union_area = 1.5 * side.x() * side.y();
  const Covered one = CoveredArea(plan, 1);
  EXPECT_NEAR(one.area_m2, union_area, 0.5 * one.element_side_m * 2 * (1.5 * side.x() + side.y()));
  EXPECT_NEAR(one.area_m2 / union_area, 1.0, 0.05);
}

TEST(ElementsClosedForm, TrianglesReportTheirCoveredShare) {
  const Mesh mesh = TwoTriangleGround();
  const Eigen::Vector2d side = FootprintSides(NadirPlan({{60, 40}}, 10.0));
  // One 10 x 8 m footprint well inside triangle 1 ((0,0), (120,80), (0,80): above y = 2x/3).
  const Plan plan = NadirPlan({{30, 60}}, 10.0);
  EvaluateOptions options = QuietOptions();
  options.spec.min_views = 1;
  options.spec.target.all = true;
  const Evaluation e = EvaluatePlan(plan, mesh, {}, options);
  const double triangle_area = 120.0 * 80.0 / 2;
  const double element_side = std::sqrt(triangle_area / e.triangles[1].elements);
  EXPECT_NEAR(e.triangles[1].CoveredShare() * triangle_area, side.x() * side.y(),
              0.5 * element_side * 2 * (side.x() + side.y()));
  EXPECT_EQ(e.triangles[0].CoveredShare(), 0.0);
  EXPECT_EQ(e.triangles[1].reason, UncoveredReason::kNotSeen);  // most of it is not seen
  EXPECT_EQ(e.triangles[1].elements, kMaxSamplesPerSide * kMaxSamplesPerSide);
  EXPECT_GT(e.triangles[1].best_gsd_m, 0);
}

}  // namespace
}  // namespace nook::evaluation
