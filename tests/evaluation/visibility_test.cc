// Closed-form tests of the per-triangle metrics on a 40 x 20 m facade seen by facing cameras:
// GSD = d / f_px, view counts from the footprints, the area an occluding slab hides.
#include <gtest/gtest.h>

#include <cmath>

#include "evaluation/evaluate.h"
#include "evaluation/surface_samples.h"
#include "tests/evaluation/synthetic_scenes.h"

namespace nook::evaluation {
namespace {

using testing::MakeFacade;
using testing::MakeFacadePlan;
using testing::Range;
using testing::QuietOptions;
using testing::SmallCamera;


TEST(SurfaceSamples, StratifiedCentroidsCoverTheTriangleEvenly) {
  for (int k = 1; k <= 6; ++k) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int i = 0; i < k * k; ++i) {
      const Eigen::Vector2d b = SampleBarycentric(k, i);
      EXPECT_GT(b.x(), 0);
      EXPECT_GT(b.y(), 0);
      EXPECT_LT(b.x() + b.y(), 1);
      mean += b;
    }
    // The mean of equal-area sub-triangle centroids is the triangle's centroid.
    EXPECT_NEAR(mean.x() / (k * k), 1.0 / 3.0, 1e-12);
    EXPECT_NEAR(mean.y() / (k * k), 1.0 / 3.0, 1e-12);
  }
  EXPECT_EQ(SamplesPerSide(0.5, 4.0), 2);  // 2 samples wanted -> 2 x 2
  EXPECT_EQ(SamplesPerSide(1e-6, 4.0), 1);
  EXPECT_EQ(SamplesPerSide(1e6, 4.0), kMaxSamplesPerSide);
}

// Facing cameras with footprints whose edges fall on cell boundaries: every triangle's view count
// is the number of footprints holding its centroid, and every GSD is d / f_px.
TEST(FacadeClosedForm, GsdAndViewCountsMatchTheFootprints) {
  const Mesh mesh = MakeFacade(1.0);
  const Camera camera = SmallCamera();
  const double d = 10.0;
  const std::vector<double> rows = {4, 8, 12, 16}, shots = Range(5, 35, 3);
  const Plan plan = MakeFacadePlan(camera, d, rows, shots, 0.1);
  const Evaluation e = EvaluatePlan(plan, mesh, {}, QuietOptions());
  ASSERT_EQ(static_cast<int>(e.triangles.size()), mesh.NumTriangles());
  const double expected_gsd = d / camera.FocalPx();
  double max_error = 0;
  int mismatched_counts = 0;
  double expected_covered = 0, total = 0;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    const Eigen::Vector3d c = mesh.TriangleCentroid(t);
    int expected_views = 0;
    for (double z : rows) {
      for (double x : shots) expected_views += std::abs(c.x() - x) < 5 && std::abs(c.z() - z) < 4;
    }
    const TriangleMetrics& m = e.triangles[t];
    mismatched_counts += m.views != expected_views;
    if (m.views > 0) {
      max_error = std::max(max_error, std::abs(m.best_gsd_m - expected_gsd) / expected_gsd);
      max_error = std::max(max_error, std::abs(m.median_gsd_m - expected_gsd) / expected_gsd);
      EXPECT_NEAR(m.min_incidence_deg, 0.0, 40.0);
    }
    total += mesh.TriangleArea(t);
    if (expected_views >= 2) expected_covered += mesh.TriangleArea(t);
  }
  EXPECT_EQ(mismatched_counts, 0);
  EXPECT_LT(max_error, 0.005);
  std::printf("facade 1 m cells, d = %.0f m: max relative GSD error %.2e, %d view-count mismatches\n", d, max_error,
              mismatched_counts);
  // No objects: the target is every triangle; covered = 2+ views here (parallax >= 17 deg).
  EXPECT_NEAR(e.mission.target.target_area_m2, 800.0, 1e-6);
  EXPECT_NEAR(e.mission.target.covered_area_m2, expected_covered, 1e-6);
  EXPECT_NEAR(e.mission.target.gsd_m.p50, expected_gsd, 1e-6);
}

// The same with a real camera (DJI P4 RTK) at 5 m: GSD 1.37 mm everywhere on the facade plane.
TEST(FacadeClosedForm, GsdOfARealCameraIsDistanceOverFocalPx) {
  const Mesh mesh = MakeFacade(1.0);
  const Camera camera = CameraPreset("dji_p4rtk");
  const double d = 5.0;
  const Plan plan = MakeFacadePlan(camera, d, {5, 10, 15}, Range(3, 37, 2), camera.GsdAtDistance(d));
  const Evaluation e = EvaluatePlan(plan, mesh, {}, QuietOptions());
  const double expected = d / camera.FocalPx();
  double max_error = 0;
  int seen = 0;
  for (const TriangleMetrics& m : e.triangles) {
    if (m.views == 0) continue;
    ++seen;
    max_error = std::max(max_error, std::abs(m.best_gsd_m - expected) / expected);
  }
  EXPECT_GT(seen, mesh.NumTriangles() / 2);
  EXPECT_LT(max_error, 0.005);
  std::printf("P4 RTK at %.0f m: GSD %.4f mm expected, max relative error %.2e over %d triangles\n", d, 1000 * expected,
              max_error, seen);
}

// An oblique view: the effective GSD follows (z / f) sqrt(cos(off-axis) / cos(incidence)) at the
// triangle, i.e. sqrt(A_world / A_image) of the projected triangle.
TEST(FacadeClosedForm, ObliqueGsdIsTheProjectedAreaRatio) {
  Mesh mesh = MakeFacade(0.25);
  Camera distorted = SmallCamera();
  distorted.distortion.k1 = -0.08;
  distorted.distortion.k2 = 0.01;
  distorted.distortion.p1 = 0.002;
  for (const Camera& camera : {SmallCamera(), distorted}) {
    Plan plan = MakeFacadePlan(camera, 10, {10}, {20}, 0.1);
    plan.strips[0].viewpoints[0].heading_deg = 30;  // looks 30 deg to the east of north
    plan.strips[0].viewpoints[0].position_m = Eigen::Vector3d(15, -10, 10);
    const Evaluation e = EvaluatePlan(plan, mesh, {}, QuietOptions());
    const Eigen::Isometry3d camera_from_world = WorldFromCamera(plan.strips[0].viewpoints[0].Pose()).inverse();
    int checked = 0;
    double max_error = 0;
    for (int t = 0; t < mesh.NumTriangles(); ++t) {
      if (e.triangles[t].views == 0) continue;
      Eigen::Vector3d p[3];
      mesh.TriangleCorners(t, &p[0], &p[1], &p[2]);
      Eigen::Vector2d q[3];
      for (int k = 0; k < 3; ++k) q[k] = camera.Project(camera_from_world * p[k]);
      const double image_area = 0.5 * std::abs((q[1] - q[0]).x() * (q[2] - q[0]).y() - (q[1] - q[0]).y() * (q[2] - q[0]).x());
      const double expected = std::sqrt(mesh.TriangleArea(t) / image_area);
      max_error = std::max(max_error, std::abs(e.triangles[t].best_gsd_m - expected) / expected);
      ++checked;
    }
    EXPECT_GT(checked, 50);
    EXPECT_LT(max_error, 0.005);
    std::printf("oblique view (30 deg)%s: %d triangles, max relative error vs projected area %.2e\n",
                camera.distortion.IsZero() ? "" : " with distortion", checked, max_error);
  }
}

double SeenArea(const Mesh& mesh, const Evaluation& e, int group) {
  double area = 0;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    if (mesh.triangle_group[t] == group && e.triangles[t].views > 0) area += mesh.TriangleArea(t);
  }
  return area;
}

// A slab halfway between one camera and the facade hides its central projection: twice its size.
TEST(FacadeClosedForm, OccludingSlabHidesItsShadow) {
  const Camera camera = SmallCamera();
  const Plan plan = MakeFacadePlan(camera, 10, {10}, {20}, 0.1);  // footprint [15,25] x [6,14]
  struct Case {
    double cell, x0, x1, z0, z1;
  };
  // Shadow edges on cell boundaries (exact), then arbitrary edges (within the sampling error).
  for (const Case& c : {Case{1.0, 19, 21, 9, 11}, Case{0.25, 19.3, 20.85, 9.1, 10.7}}) {
    Mesh mesh;
    mesh.origin_m = Eigen::Vector3d(20, 0, 10);
    testing::AddFacade(&mesh, 0, 40, 0, 20, 0, c.cell, "facade");
    const Evaluation open = EvaluatePlan(plan, mesh, {}, QuietOptions());
    testing::AddFacade(&mesh, c.x0, c.x1, c.z0, c.z1, -5, c.cell / 4, "slab");
    EvaluateOptions options = QuietOptions();
    options.selection.groups = {"facade"};
    const Evaluation hidden = EvaluatePlan(plan, mesh, {}, options);
    const double shadow = 4 * (c.x1 - c.x0) * (c.z1 - c.z0);
    const double lost = SeenArea(mesh, open, 0) - SeenArea(mesh, hidden, 0);
    // A boundary cell is counted seen or hidden whole: at most half a cell along the perimeter.
    const double tolerance = c.cell == 1.0 ? 1e-6 : 0.5 * c.cell * 4 * ((c.x1 - c.x0) + (c.z1 - c.z0));
    EXPECT_NEAR(SeenArea(mesh, open, 0), 80.0, 1e-6);
    EXPECT_NEAR(lost, shadow, tolerance);
    std::printf("slab %.2f x %.2f m, cells %.2f m: shadow %.4f m2, hidden %.4f m2 (error %.4f, bound %.3f)\n",
                c.x1 - c.x0, c.z1 - c.z0, c.cell, shadow, lost, lost - shadow, tolerance);
    EXPECT_NEAR(hidden.mission.target.target_area_m2, 800.0, 1e-6);  // the slab is not a target
  }
}

// Two views: parallax and Smith reconstructability of every triangle follow the closed formulas
// (the evaluation tabulates w1 w3 over sin(alpha / 2); the table agrees to 1e-3).
TEST(FacadeClosedForm, ParallaxAndReconstructabilityOfAViewPair) {
  const Mesh mesh = MakeFacade(1.0);
  const Plan plan = MakeFacadePlan(SmallCamera(), 10, {10}, {18, 22}, 0.1);
  const Evaluation e = EvaluatePlan(plan, mesh, {}, QuietOptions());
  const Eigen::Vector3d c1 = plan.strips[0].viewpoints[0].position_m, c2 = plan.strips[0].viewpoints[1].position_m;
  int checked = 0;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    const TriangleMetrics& m = e.triangles[t];
    if (m.views != 2) continue;
    const Eigen::Vector3d x = mesh.TriangleCentroid(t), n = mesh.FaceNormal(t);
    const double parallax = RadToDeg(std::acos((c1 - x).normalized().dot((c2 - x).normalized())));
    EXPECT_NEAR(m.max_parallax_deg, parallax, 1e-3);
    const double expected = ReconstructabilityPair(x, n, c1, c2, e.criteria.reconstructability_dmax_m);
    EXPECT_NEAR(m.reconstructability, expected, 1e-3);
    ++checked;
  }
  EXPECT_EQ(checked, 6 * 8 * 2);  // footprints [13,23] and [17,27] overlap on 6 x 8 m
}

}  // namespace
}  // namespace nook::evaluation
