// Sloped roofs (planner/roof_planes.h): a gabled house's two roof planes are found with their
// slope, a dome is no plane, and a body with `top` photographs each plane from d out along its
// normal (strips of kind "roof") instead of from straight above.
#include "planner/roof_planes.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/pose.h"
#include "tests/planner/planner_test_util.h"

namespace nook {
namespace {

using nlohmann::json;
constexpr double kGsd = 0.005;
constexpr double kSlopeDeg = 35.0;

// A 30 x 20 m house, eaves at 8 m along y = 0 and y = 20, the ridge along y = 10.
Mesh GabledHouse() {
  Mesh mesh = testing::EmptyMesh();
  const double ridge = 8.0 + 10.0 * std::tan(kSlopeDeg * M_PI / 180.0);
  testing::AddPrism(&mesh, {{0, 0}, {30, 0}, {30, 20}, {0, 20}}, 0.0, 8.0);
  testing::AddQuad(&mesh, {0, 0, 8}, {30, 0, 8}, {30, 10, ridge}, {0, 10, ridge});    // south slope
  testing::AddQuad(&mesh, {30, 20, 8}, {0, 20, 8}, {0, 10, ridge}, {30, 10, ridge});  // north slope
  testing::AddTriangle(&mesh, {0, 0, 8}, {0, 10, ridge}, {0, 20, 8});                  // gables
  testing::AddTriangle(&mesh, {30, 20, 8}, {30, 10, ridge}, {30, 0, 8});
  return mesh;
}

planner::StripGeometry Geometry() {
  Requirements requirements;
  requirements.gsd_m = kGsd;
  const Camera camera = CameraPreset("dji_p4rtk");
  return planner::StripGeometry::Make(camera, requirements, camera.DistanceForGsd(kGsd));
}

// The 30 x 20 m house as one body with `top`, planned.
Plan PlanHouseWithTop(const Mesh& mesh, const std::string& dir) {
  const RayCaster caster(mesh);
  const json objects = json::array({{{"type", "body"},
                                     {"footprint_m", {{0, 0}, {30, 0}, {30, 20}, {0, 20}}},
                                     {"z_min_m", 0},
                                     {"z_max_m", 16},
                                     {"top", true}}});
  const Mission mission = testing::WriteMission(testing::MakeTempDir(dir), mesh, objects, kGsd);
  return planner::PlanMission(mission, mesh, caster);
}

TEST(RoofPlanes, GabledRoofHasTwoPlanesAtItsSlope) {
  const Mesh mesh = GabledHouse();
  const std::vector<planner::RoofPlane> planes =
      planner::FindRoofPlanes(mesh, {{0, 0}, {30, 0}, {30, 20}, {0, 20}}, 0.0, 20.0, 2.0, Geometry(), {});
  ASSERT_EQ(planes.size(), 2u);
  const double area = 30.0 * 10.0 / std::cos(kSlopeDeg * M_PI / 180.0);
  for (const planner::RoofPlane& plane : planes) {
    EXPECT_NEAR(plane.slope_deg, kSlopeDeg, 1e-4);  // float vertices
    EXPECT_NEAR(plane.area_m2, area, 1e-4);
    EXPECT_NEAR(std::abs(plane.normal.y()), std::sin(kSlopeDeg * M_PI / 180.0), 1e-6);
  }
  EXPECT_NEAR(planes[0].normal.y() + planes[1].normal.y(), 0.0, 1e-6);  // one facing each way
}

TEST(RoofPlanes, FlatRoofAndDomeAreNoPlanes) {
  Mesh mesh = testing::EmptyMesh();
  testing::AddPrism(&mesh, {{0, 0}, {10, 0}, {10, 10}, {0, 10}}, 0.0, 5.0);  // flat roof
  // A faceted dome: rings of 24 facets, each ring 10 degrees steeper; neighbours differ by 15
  // degrees around, so no piece is planar.
  const Eigen::Vector3d centre(30, 5, 5);
  for (int ring = 0; ring < 6; ++ring) {
    const double a0 = ring * 12.0 * M_PI / 180.0, a1 = (ring + 1) * 12.0 * M_PI / 180.0;
    for (int k = 0; k < 24; ++k) {
      const double p0 = k * 2 * M_PI / 24, p1 = (k + 1) * 2 * M_PI / 24;
      auto at = [&](double a, double p) {
        return Eigen::Vector3d(centre + 5.0 * Eigen::Vector3d(std::cos(a) * std::cos(p), std::cos(a) * std::sin(p), std::sin(a)));
      };
      testing::AddQuad(&mesh, at(a0, p0), at(a0, p1), at(a1, p1), at(a1, p0));
    }
  }
  const std::vector<planner::RoofPlane> planes =
      planner::FindRoofPlanes(mesh, {{-5, -5}, {40, -5}, {40, 15}, {-5, 15}}, 0.0, 20.0, 2.0, Geometry(), {});
  EXPECT_TRUE(planes.empty()) << planes.size() << " planes, the first " << planes[0].area_m2 << " m2";
}

TEST(RoofPlanes, BodyWithTopLooksAtEachRoofPlaneAlongItsNormal) {
  const Mesh mesh = GabledHouse();
  const Plan plan = PlanHouseWithTop(mesh, "planner_roof");
  const double d = Geometry().stand_off_m;
  const double sin_slope = std::sin(kSlopeDeg * M_PI / 180.0), cos_slope = std::cos(kSlopeDeg * M_PI / 180.0);
  int roof = 0, nadir_over_roof = 0;
  for (const Strip& strip : plan.strips) {
    for (const Viewpoint& v : strip.viewpoints) {
      if (strip.kind == "top" && v.target_m.z() > 8.01) ++nadir_over_roof;
      if (strip.kind != "roof") continue;
      ++roof;
      const Eigen::Vector3d out = (v.position_m - v.target_m).normalized();
      const Eigen::Vector3d normal(0, v.target_m.y() < 10 ? -sin_slope : sin_slope, cos_slope);
      EXPECT_GT(out.dot(normal), 0.999) << v.id;
      EXPECT_NEAR((v.position_m - v.target_m).norm(), d, 0.05 * d) << v.id;
      EXPECT_NEAR(v.pitch_deg, kSlopeDeg - 90.0, 1.0) << v.id;  // straight at the roof
    }
  }
  EXPECT_GE(roof, 4) << "two lines per plane at least";
  EXPECT_EQ(nadir_over_roof, 0) << "the roof planes are no nadir level";
  EXPECT_EQ(plan.objects[0]["roof_planes"], 2);
}

// A hipped roof: four planes meet at a short ridge, so a strip's samples near the hips also hit the
// neighbouring planes. The camera must still look along the normal of the plane it flies over.
TEST(RoofPlanes, HippedRoofStripsLookAlongTheirOwnPlaneNormal) {
  constexpr double kHipSlopeDeg = 30.0;
  const double t = std::tan(kHipSlopeDeg * M_PI / 180.0), ridge = 8.0 + 10.0 * t;
  Mesh mesh = testing::EmptyMesh();
  testing::AddPrism(&mesh, {{0, 0}, {30, 0}, {30, 20}, {0, 20}}, 0.0, 8.0);
  testing::AddQuad(&mesh, {0, 0, 8}, {30, 0, 8}, {20, 10, ridge}, {10, 10, ridge});    // south
  testing::AddQuad(&mesh, {30, 20, 8}, {0, 20, 8}, {10, 10, ridge}, {20, 10, ridge});  // north
  testing::AddTriangle(&mesh, {0, 20, 8}, {0, 0, 8}, {10, 10, ridge});                 // west hip
  testing::AddTriangle(&mesh, {30, 0, 8}, {30, 20, 8}, {20, 10, ridge});               // east hip
  const Plan plan = PlanHouseWithTop(mesh, "planner_hipped");
  const double s = std::sin(kHipSlopeDeg * M_PI / 180.0), c = std::cos(kHipSlopeDeg * M_PI / 180.0);
  const Eigen::Vector3d normals[] = {{0, -s, c}, {0, s, c}, {-s, 0, c}, {s, 0, c}};
  int roof = 0;
  for (const Strip& strip : plan.strips) {
    if (strip.kind != "roof") continue;
    for (const Viewpoint& v : strip.viewpoints) {
      ++roof;
      const Eigen::Vector3d out = (v.position_m - v.target_m).normalized();
      double best = -1.0;
      for (const Eigen::Vector3d& n : normals) best = std::max(best, out.dot(n));
      EXPECT_GT(best, 0.999) << v.id;
      EXPECT_NEAR(v.pitch_deg, kHipSlopeDeg - 90.0, 1.0) << v.id;
    }
  }
  EXPECT_GE(roof, 8) << "two lines per plane at least";
  EXPECT_EQ(plan.objects[0]["roof_planes"], 4);
}

}  // namespace
}  // namespace nook
