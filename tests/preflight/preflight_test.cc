#include "preflight/preflight.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>

#include "core/camera.h"
#include "core/mission.h"
#include "preflight/geometry.h"
#include "preflight/limits.h"
#include "tests/box_mesh.h"
#include "tests/test_support.h"

namespace nook::preflight {
namespace {
namespace fs = std::filesystem;
using Eigen::Vector2d;
using Eigen::Vector3d;
using nlohmann::json;

// Appends the XY rectangle [x0, x1] x [y0, y1] at height z as two triangles facing up.
void AddGroundRectangle(Mesh* mesh, double x0, double y0, double x1, double y1, double z) {
  const int first = mesh->NumVertices();
  for (const Vector2d& c : {Vector2d(x0, y0), Vector2d(x1, y0), Vector2d(x1, y1), Vector2d(x0, y1)}) {
    mesh->positions.push_back((Vector3d(c.x(), c.y(), z) - mesh->origin_m).cast<float>());
  }
  mesh->triangles.emplace_back(first, first + 1, first + 2);
  mesh->triangles.emplace_back(first, first + 2, first + 3);
  mesh->triangle_material.insert(mesh->triangle_material.end(), 2, 0);
  mesh->triangle_group.insert(mesh->triangle_group.end(), 2, 0);
}

// The scene of every test: a 40 m cube building [-20, 20]^2 x [0, 40] standing on a flat ground
// sheet (z = 0, 1200 m square) with a 40 m square hole [100, 140] x [-20, 20].
class PreflightTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("preflight");
    std::ofstream(dir_ / "scene.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";  // ParseMission checks it exists
    mesh_ = testing::EmptyBoxMesh();
    testing::AddBox(&mesh_, Vector3d(-20, -20, 0), Vector3d(20, 20, 40));
    AddGroundRectangle(&mesh_, -600, -600, 600, -20, 0);  // south of the hole's row
    AddGroundRectangle(&mesh_, -600, 20, 600, 600, 0);    // north
    AddGroundRectangle(&mesh_, -600, -20, 100, 20, 0);    // west of the hole (under the box too)
    AddGroundRectangle(&mesh_, 140, -20, 600, 20, 0);     // east
    mesh_.Validate();
    caster_ = std::make_unique<RayCaster>(mesh_);
    mission_json_ = json::parse(R"({
      "proxy": {"path": "scene.obj"},
      "camera": {"preset": "dji_p4rtk"},
      "requirements": {"gsd_m": 0.005, "min_clearance_m": 3.0},
      "objects": [{"type": "auto"}],
      "flight": {"takeoff_m": [0, -60, 0], "speed_mps": 3}})");
  }

  Mission MakeMission() const { return ParseMission(mission_json_, dir_ / "mission.json"); }

  static Waypoint Transit(const Vector3d& p) {
    Waypoint w;
    w.position_m = p;
    return w;
  }
  static Waypoint Photo(const Vector3d& p, const std::string& id, double pitch_deg = 0.0) {
    Waypoint w;
    w.position_m = p;
    w.photo = true;
    w.pitch_deg = pitch_deg;
    w.strip = "o0_s00";
    w.viewpoint = id;
    return w;
  }

  // One sortie over `path`, with a strip holding its photos as viewpoints.
  static Plan MakePlan(const std::vector<Waypoint>& path) {
    Plan plan;
    plan.camera = CameraPreset("dji_p4rtk");
    plan.path = path;
    Strip strip;
    strip.id = "o0_s00";
    for (const Waypoint& w : path) {
      if (!w.photo) continue;
      Viewpoint v;
      v.id = w.viewpoint;
      v.position_m = w.position_m;
      v.pitch_deg = w.pitch_deg;
      strip.viewpoints.push_back(v);
    }
    plan.strips.push_back(strip);
    plan.stats["sorties"] = json::array({{{"first_waypoint", 0}, {"last_waypoint", path.size() - 1}}});
    return plan;
  }

  // Take-off on the ground 40 m south of the building, climb to 10 m, two photos of the south wall
  // from 10 m, back and down.
  static std::vector<Waypoint> CleanPath() {
    return {Transit({0, -60, 0}),
            Transit({0, -60, 10}),
            Photo({-10, -30, 10}, "o0_s00_v000"),
            Photo({10, -30, 10}, "o0_s00_v001"),
            Transit({0, -60, 10}),
            Transit({0, -60, 0})};
  }

  PreflightReport Check(const Plan& plan, const PreflightOptions& options = {}) const {
    return CheckPlan(plan, MakeMission(), mesh_, *caster_, options);
  }

  static std::string Dump(const PreflightReport& report) {
    std::string out = report.BriefReport() + "\n";
    for (const Violation& v : report.violations) out += v.rule + ": " + v.message + "\n";
    for (const std::string& w : report.warnings) out += "warning: " + w + "\n";
    return out;
  }
  static std::vector<const Violation*> Of(const PreflightReport& report, const std::string& rule) {
    std::vector<const Violation*> out;
    for (const Violation& v : report.violations) {
      if (v.rule == rule) out.push_back(&v);
    }
    return out;
  }

  fs::path dir_;
  Mesh mesh_;
  std::unique_ptr<RayCaster> caster_;
  json mission_json_;
};

TEST_F(PreflightTest, CleanPlanHasNoViolation) {
  const PreflightReport report = Check(MakePlan(CleanPath()));
  EXPECT_TRUE(report.ok()) << Dump(report);
  EXPECT_EQ(report.sorties, 1);
  EXPECT_EQ(report.waypoints, 6);
  EXPECT_EQ(report.legs, 5);
  EXPECT_EQ(report.viewpoints, 2);
  EXPECT_GT(report.leg_samples, 0);
  EXPECT_GT(report.inside_rays, 0);
  // The take-off column is exempt: the closest approach checked is the photos' 10 m.
  EXPECT_NEAR(report.min_clearance_found_m, 10.0, 1e-3);
  EXPECT_TRUE(report.ToJson()["ok"].get<bool>());
  EXPECT_NE(report.BriefReport().find("OK"), std::string::npos);
}

TEST_F(PreflightTest, WaypointInsideTheBuildingFarFromItsWalls) {
  std::vector<Waypoint> path = CleanPath();
  path[2].position_m = Vector3d(0, 0, 20);  // the centre of the cube: 20 m from every wall
  const PreflightReport report = Check(MakePlan(path));
  const auto inside = Of(report, kRuleInside);
  ASSERT_EQ(inside.size(), 1u) << Dump(report);
  EXPECT_EQ(inside[0]->waypoint, 2);
  EXPECT_EQ(inside[0]->sortie, 1);
  EXPECT_EQ(inside[0]->viewpoint, "o0_s00_v000");
  EXPECT_NE(inside[0]->message.find("sortie 1 waypoint 2 (photo o0_s00_v000) at (0.00, 0.00, 20.00)"),
            std::string::npos)
      << inside[0]->message;
  // 20 m from the walls: the point itself keeps the clearance; its legs go through the walls.
  for (const Violation* v : Of(report, kRuleClearance)) EXPECT_NE(v->where, "sortie 1 waypoint 2 (photo o0_s00_v000)");
  EXPECT_EQ(Of(report, kRuleCrossing).size(), 2u) << Dump(report);
}

TEST_F(PreflightTest, InsideTestByRayParity) {
  EXPECT_TRUE(InsideByRayParity(*caster_, Vector3d(0, 0, 20)).inside);
  EXPECT_TRUE(InsideByRayParity(*caster_, Vector3d(15, -17, 1)).inside);   // low in a corner, above the shared floor
  EXPECT_FALSE(InsideByRayParity(*caster_, Vector3d(0, -30, 10)).inside);  // outside, above the ground sheet
  EXPECT_FALSE(InsideByRayParity(*caster_, Vector3d(0, 0, 45)).inside);    // above the roof
  EXPECT_EQ(InsideByRayParity(*caster_, Vector3d(0, -30, 10)).votes, 0);
}

TEST_F(PreflightTest, WaypointUnderTheGroundBelowAHoleIsCaughtByTheAglRule) {
  std::vector<Waypoint> path = {Transit({0, -60, 0}),    Transit({0, -60, 10}),  Transit({120, -60, 10}),
                                Transit({120, 0, 10}),   Transit({120, 0, -10}), Transit({120, 0, 10}),
                                Transit({120, -60, 10}), Transit({0, -60, 10}),  Transit({0, -60, 0})};
  const PreflightReport report = Check(MakePlan(path));
  const auto agl = Of(report, kRuleAgl);
  ASSERT_EQ(agl.size(), 1u) << Dump(report);
  EXPECT_EQ(agl[0]->waypoint, 4);
  EXPECT_NE(agl[0]->message.find("10.00 m under the ground"), std::string::npos) << agl[0]->message;
  // 20 m below the hole's edges: the proxy is farther than the clearance, and nothing is crossed.
  EXPECT_TRUE(Of(report, kRuleClearance).empty()) << Dump(report);
  EXPECT_TRUE(Of(report, kRuleCrossing).empty()) << Dump(report);
  // The legs down into the hole go under the minimum AGL, but their low end is reported as the point.
  EXPECT_EQ(report.violations.size(), 1u) << Dump(report);
}

TEST_F(PreflightTest, LegThroughAWallBetweenTwoSafePoints) {
  std::vector<Waypoint> path = {Transit({0, -60, 0}),  Transit({0, -60, 10}), Transit({-40, -60, 10}),
                                Transit({-40, 0, 10}), Transit({40, 0, 10}),  Transit({40, -60, 10}),
                                Transit({0, -60, 10}), Transit({0, -60, 0})};
  const PreflightReport report = Check(MakePlan(path));
  const auto crossing = Of(report, kRuleCrossing);
  ASSERT_EQ(crossing.size(), 1u) << Dump(report);
  EXPECT_EQ(crossing[0]->waypoint, 3);
  EXPECT_EQ(crossing[0]->where, "sortie 1 leg 3-4");
  EXPECT_NEAR(crossing[0]->position_m.x(), -20.0, 1e-3);  // where it enters the west wall
  const auto clearance = Of(report, kRuleClearance);
  ASSERT_EQ(clearance.size(), 1u) << Dump(report);
  EXPECT_EQ(clearance[0]->waypoint, 3);
  EXPECT_EQ(report.violations.size(), 2u) << Dump(report);
}

TEST_F(PreflightTest, LegGrazingACornerCloserThanTheClearance) {
  // A diagonal leg passing the vertical edge (20, -20) at 2 m (clearance 3 m); both ends ~30 m away.
  const Vector3d closest(20 + std::sqrt(2.0), -20 - std::sqrt(2.0), 10);
  const Vector3d along = Vector3d(1, 1, 0).normalized();
  std::vector<Waypoint> path = {Transit({0, -60, 0}),          Transit({0, -60, 10}),  Transit(closest - 40 * along),
                                Transit(closest + 40 * along), Transit({50, -60, 10}), Transit({0, -60, 10}),
                                Transit({0, -60, 0})};
  const PreflightReport report = Check(MakePlan(path));
  const auto clearance = Of(report, kRuleClearance);
  ASSERT_EQ(clearance.size(), 1u) << Dump(report);
  EXPECT_EQ(clearance[0]->where, "sortie 1 leg 2-3");
  EXPECT_NE(clearance[0]->message.find("2.0"), std::string::npos) << clearance[0]->message;
  EXPECT_LT((clearance[0]->position_m - closest).norm(), 0.05);
  EXPECT_EQ(report.violations.size(), 1u) << Dump(report);
  // The same leg 1.5 m farther out keeps the clearance.
  const Vector3d out = Vector3d(1, -1, 0).normalized() * 1.5;
  path[2].position_m += out;
  path[3].position_m += out;
  EXPECT_TRUE(Check(MakePlan(path)).ok()) << Dump(Check(MakePlan(path)));
}

TEST_F(PreflightTest, NoFlyPrismCrossedByALegWhoseEndsAreOutside) {
  mission_json_["flight"]["no_fly"] = json::parse(R"([{"polygon_m": [[15,-65],[25,-65],[25,-55],[15,-55]],
                                                       "z_min_m": 0, "z_max_m": 50}])");
  std::vector<Waypoint> path = {Transit({0, -60, 0}),   Transit({0, -60, 10}),  Transit({-40, -60, 10}),
                                Transit({40, -60, 10}), Transit({40, -80, 10}), Transit({0, -80, 10}),
                                Transit({0, -60, 10}),  Transit({0, -60, 0})};
  const PreflightReport report = Check(MakePlan(path));
  const auto no_fly = Of(report, kRuleNoFly);
  ASSERT_EQ(no_fly.size(), 1u) << Dump(report);
  EXPECT_EQ(no_fly[0]->where, "sortie 1 leg 2-3");
  EXPECT_NEAR(no_fly[0]->position_m.x(), 15.0, 1e-9);
  EXPECT_EQ(report.violations.size(), 1u) << Dump(report);
  // Flying over it is fine; a waypoint inside it is reported as the point.
  mission_json_["flight"]["no_fly"][0]["z_max_m"] = 8;
  EXPECT_TRUE(Check(MakePlan(path)).ok());
  mission_json_["flight"]["no_fly"][0]["z_max_m"] = 50;
  path[3].position_m = Vector3d(20, -60, 10);
  const PreflightReport inside = Check(MakePlan(path));
  ASSERT_EQ(Of(inside, kRuleNoFly).size(), 1u) << Dump(inside);
  EXPECT_EQ(Of(inside, kRuleNoFly)[0]->waypoint, 3);
}

TEST_F(PreflightTest, SegmentPrismEntryIsExact) {
  NoFlyVolume volume;
  volume.polygon_m = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  volume.z_min_m = 5;
  volume.z_max_m = 15;
  EXPECT_NEAR(SegmentPrismEntry(volume, Vector3d(-10, 5, 10), Vector3d(10, 5, 10)).value(), 0.5, 1e-12);
  EXPECT_FALSE(SegmentPrismEntry(volume, Vector3d(-10, 5, 20), Vector3d(10, 5, 20)));    // above
  EXPECT_FALSE(SegmentPrismEntry(volume, Vector3d(-10, -1, 10), Vector3d(20, -1, 10)));  // beside
  // Descends into it through the top: enters at z = 15.
  EXPECT_NEAR(SegmentPrismEntry(volume, Vector3d(5, 5, 25), Vector3d(5, 5, 5)).value(), 0.5, 1e-12);
  // Climbs past a corner: the XY part crosses the polygon only while the height is below z_min.
  EXPECT_FALSE(SegmentPrismEntry(volume, Vector3d(-5, 5, 0), Vector3d(5, 5, 4.9)));
  EXPECT_TRUE(PointInPolygon(volume.polygon_m, Vector2d(10, 5)));  // boundary counts
}

TEST_F(PreflightTest, TwentyKilometreFerryLegTakesFewSamples) {
  std::vector<Waypoint> path = {Transit({0, -60, 0}),      Transit({0, -60, 30}), Transit({20000, -60, 30}),
                                Transit({20000, -80, 30}), Transit({0, -80, 30}), Transit({0, -60, 30}),
                                Transit({0, -60, 0})};
  const PreflightReport report = Check(MakePlan(path));
  EXPECT_TRUE(report.ok()) << Dump(report);
  // Steps grow with the free distance (27 m at least here): ~750 samples per 20 km, not 10^7.
  EXPECT_LT(report.leg_samples, 2000) << Dump(report);
  EXPECT_GT(report.leg_samples, 100);
}

TEST_F(PreflightTest, PitchOutOfTheMissionAndAircraftRange) {
  std::vector<Waypoint> path = CleanPath();
  path[3].pitch_deg = 40;
  PreflightReport report = Check(MakePlan(path));
  auto gimbal = Of(report, kRuleGimbal);
  ASSERT_EQ(gimbal.size(), 2u) << Dump(report);  // the mission's [-90, 30] and the Phantom 4 RTK's
  EXPECT_EQ(gimbal[0]->waypoint, 3);
  EXPECT_NE(gimbal[1]->message.find("DJI Phantom 4 RTK"), std::string::npos) << gimbal[1]->message;
  // The mission allows 45, the Mavic 3 Enterprise only 35.
  mission_json_["flight"]["gimbal_pitch_max_deg"] = 45;
  Plan plan = MakePlan(path);
  plan.camera = CameraPreset("dji_m3e");
  report = Check(plan);
  gimbal = Of(report, kRuleGimbal);
  ASSERT_EQ(gimbal.size(), 1u) << Dump(report);
  EXPECT_NE(gimbal[0]->message.find("Mavic 3 Enterprise"), std::string::npos);
  // An explicit camera: the mission's range alone.
  plan.camera.name = "custom";
  EXPECT_TRUE(Check(plan).ok());
  // Nadir with the P1 on the M300 may go beyond -90.
  EXPECT_EQ(AircraftGimbalRange("dji_p1_35mm")->min_deg, -120);
  EXPECT_FALSE(AircraftGimbalRange("custom"));
}

TEST_F(PreflightTest, SortieOverTheBattery) {
  // The model: stop to stop on every leg, 5 m/s transitions, 3 m/s descent, 20 s take-off and landing.
  EXPECT_DOUBLE_EQ(StopToStopTimeS(100, 5, 1), 25.0);  // trapezoid: 100/5 + 5/1
  EXPECT_DOUBLE_EQ(StopToStopTimeS(4, 5, 1), 4.0);     // triangle: 2 sqrt(4/1)
  const Plan plan = MakePlan(CleanPath());
  const double estimate = SortieFlightTimeS(plan.path, 0, plan.path.size() - 1, MakeMission().flight, {});
  EXPECT_GT(estimate, 60.0);
  EXPECT_LT(estimate, 150.0);
  mission_json_["flight"]["battery_minutes"] = 1.0;  // 45 s usable with the 25 % reserve
  PreflightReport report = Check(plan);
  ASSERT_EQ(Of(report, kRuleBattery).size(), 1u) << Dump(report);
  EXPECT_EQ(Of(report, kRuleBattery)[0]->where, "sortie 1");
  EXPECT_EQ(report.violations.size(), 1u);
  ASSERT_EQ(report.sortie_time_s.size(), 1u);
  EXPECT_DOUBLE_EQ(report.sortie_time_s[0], estimate);
  mission_json_["flight"]["battery_minutes"] = 10.0;
  EXPECT_TRUE(Check(plan).ok());
  // The plan's own statistics far from the estimate: a warning.
  Plan stated = plan;
  stated.stats["sorties"][0]["time_s"] = 2 * estimate;
  report = Check(stated);
  EXPECT_TRUE(report.ok());
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_NE(report.warnings[0].find("plan.stats says"), std::string::npos);
}

TEST_F(PreflightTest, TooManyWaypoints) {
  mission_json_["flight"]["max_waypoints"] = 5;
  PreflightReport report = Check(MakePlan(CleanPath()));  // 6 waypoints
  ASSERT_EQ(Of(report, kRuleWaypoints).size(), 1u) << Dump(report);
  EXPECT_EQ(report.violations.size(), 1u);
  mission_json_["flight"]["max_waypoints"] = 6;
  EXPECT_TRUE(Check(MakePlan(CleanPath())).ok());
}

TEST_F(PreflightTest, ExportFormatLimitsApplyToTheFilesWritten) {
  // 121 airborne waypoints: a 60 m circle at 10 m (120 points) and back over the take-off point.
  std::vector<Waypoint> path = {Transit({0, -60, 0})};
  for (int k = 0; k < 120; ++k) {
    const double a = -M_PI / 2 + 2 * M_PI * k / 120;
    path.push_back(Transit({60 * std::cos(a), 60 * std::sin(a), 10}));
  }
  path.push_back(Transit({0, -60, 10}));
  path.push_back(Transit({0, -60, 0}));
  // Without a CRS no flight-controller file is written: no limit applies.
  PreflightReport report = Check(MakePlan(path));
  EXPECT_TRUE(report.ok()) << Dump(report);
  EXPECT_TRUE(report.warnings.empty()) << Dump(report);
  mission_json_["proxy"]["crs"] = "EPSG:32650";
  mission_json_["proxy"]["offset_m"] = {239300.0, 3380900.0, 20.0};
  // Litchi chains 99-waypoint blocks: a warning by default, a violation without chaining.
  report = Check(MakePlan(path));
  EXPECT_EQ(Of(report, kRuleWaypoints).size(), 0u) << Dump(report);
  // UTM 50N -> WGS84 is a conversion whose accuracy PROJ knows: well within 0.5 x the clearance.
  EXPECT_EQ(Of(report, kRuleGeoreference).size(), 0u) << Dump(report);
  bool warned = false;
  for (const std::string& w : report.warnings) warned = warned || w.find("litchi") != std::string::npos;
  EXPECT_TRUE(warned) << Dump(report);
  PreflightOptions options;
  options.litchi_chaining = false;
  report = Check(MakePlan(path), options);
  ASSERT_EQ(Of(report, kRuleWaypoints).size(), 1u) << Dump(report);
  EXPECT_NE(Of(report, kRuleWaypoints)[0]->message.find("121 airborne waypoints in litchi.csv"), std::string::npos);
  options.export_formats = {ExportFormat::kDjiWpml};  // 65535
  EXPECT_EQ(Of(Check(MakePlan(path), options), kRuleWaypoints).size(), 0u);
  EXPECT_EQ(ExportLimitOf(ExportFormat::kDjiWpml).max_waypoints, 65535);
}

TEST_F(PreflightTest, UnknownCrsIsAViolation) {
  Mission mission = MakeMission();
  mission.proxy.crs = "EPSG:4326";  // geographic: Georeference refuses it (a hand-edited plan's mission)
  const PreflightReport report = CheckPlan(MakePlan(CleanPath()), mission, mesh_, *caster_);
  ASSERT_EQ(Of(report, kRuleGeoreference).size(), 1u) << Dump(report);
  EXPECT_EQ(report.violations.size(), 1u) << Dump(report);
}

TEST_F(PreflightTest, InfeasiblePlanIsReported) {
  Plan plan = MakePlan(CleanPath());
  plan.stats["feasible"] = false;
  const PreflightReport report = Check(plan);
  ASSERT_EQ(Of(report, kRuleFeasible).size(), 1u) << Dump(report);
  EXPECT_EQ(report.violations.size(), 1u);
}

TEST_F(PreflightTest, TakeoffColumnIsExemptFromClearanceButNotFromCrossing) {
  // A climb 1 m beside the south wall to 5 m above the roof: the column is exempt.
  std::vector<Waypoint> path = {Transit({0, -21, 0}), Transit({0, -21, 45}), Transit({0, -60, 45}),
                                Transit({0, -21, 45}), Transit({0, -21, 0})};
  PreflightReport report = Check(MakePlan(path));
  EXPECT_TRUE(report.ok()) << Dump(report);
  // Its top is checked like any waypoint: 1.5 m up is too low.
  path = {Transit({0, -60, 0}), Transit({0, -60, 1.5}), Transit({10, -60, 1.5}), Transit({0, -60, 1.5}),
          Transit({0, -60, 0})};
  report = Check(MakePlan(path));
  // Waypoints 1-3 at 1.5 m above the ground (the default minimum is 2 m): clearance and AGL each;
  // their legs are reported as the points.
  EXPECT_EQ(Of(report, kRuleClearance).size(), 3u) << Dump(report);
  EXPECT_EQ(Of(report, kRuleAgl).size(), 3u) << Dump(report);
  EXPECT_EQ(report.violations.size(), 6u) << Dump(report);
  EXPECT_EQ(Of(report, kRuleClearance)[0]->waypoint, 1);
}

TEST_F(PreflightTest, TakeoffColumnThroughTheProxyIsACrossing) {
  // Taking off from under the building: the climb crosses the ground sheet, the floor and the roof.
  std::vector<Waypoint> path = {Transit({0, 0, -2}), Transit({0, 0, 50}), Transit({0, -60, 50}), Transit({0, 0, 50}),
                                Transit({0, 0, -2})};
  const PreflightReport report = Check(MakePlan(path));
  const auto crossing = Of(report, kRuleCrossing);
  ASSERT_EQ(crossing.size(), 2u) << Dump(report);  // the climb and the descent
  EXPECT_EQ(crossing[0]->where, "sortie 1 leg 0-1");
  EXPECT_EQ(crossing[1]->where, "sortie 1 leg 3-4");
}

TEST_F(PreflightTest, PlanWithoutSortiesIsOneSortieAndBrokenRangesAreReported) {
  Plan plan = MakePlan(CleanPath());
  plan.stats = json::object();
  PreflightReport report = Check(plan);
  EXPECT_TRUE(report.ok()) << Dump(report);
  EXPECT_EQ(report.sorties, 1);
  plan.stats["sorties"] = json::array({{{"first_waypoint", 0}, {"last_waypoint", 17}}});
  report = Check(plan);
  EXPECT_EQ(Of(report, kRulePlan).size(), 1u) << Dump(report);
  EXPECT_EQ(report.sorties, 1);
}

TEST_F(PreflightTest, MissionOfPlanFallsBackToThePlansOwnRequirements) {
  Plan plan = MakePlan(CleanPath());
  plan.requirements.min_clearance_m = 4.5;
  plan.proxy.path = dir_ / "scene.obj";
  std::string problem;
  Mission mission = MissionOfPlan(plan, &problem);
  EXPECT_FALSE(problem.empty());
  EXPECT_EQ(mission.requirements.min_clearance_m, 4.5);
  plan.mission = mission_json_;
  mission = MissionOfPlan(plan, &problem);
  EXPECT_TRUE(problem.empty()) << problem;
  EXPECT_EQ(mission.requirements.min_clearance_m, 3.0);
  EXPECT_EQ(mission.proxy.path, dir_ / "scene.obj");
}

}  // namespace
}  // namespace nook::preflight
