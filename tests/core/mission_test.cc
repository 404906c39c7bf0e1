#include "core/mission.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>

#include "core/error.h"
#include "core/pose.h"
#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

class MissionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("mission");
    std::ofstream(dir_ / "tower.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  }

  // The mission of the foundation issue, every object type included.
  json ValidMission() const {
    return json::parse(R"({
      "proxy": {"path": "tower.obj", "up": "z", "unit_scale": 1.0, "offset_m": [500000, 4000000, 0], "crs": "EPSG:32650"},
      "camera": {"preset": "dji_p4rtk"},
      "requirements": {"gsd_m": 0.005, "side_overlap": 0.5, "forward_overlap": 0.7, "min_clearance_m": 3.0},
      "objects": [{"type": "plane", "polygon_m": [[0,0,0],[30,0,0],[30,0,12],[0,0,12]]},
                  {"type": "body", "regular": {"sides": 8, "center_m": [0,0], "radius_m": 8, "rotation_deg": 22.5},
                   "z_min_m": 0, "z_max_m": 22, "top": true},
                  {"type": "body", "footprint_m": [[0,0],[24,0],[24,8],[0,8]], "z_min_m": 0, "z_max_m": 9},
                  {"type": "line", "from_m": [0,0,9], "to_m": [24,0,9]},
                  {"type": "point", "at_m": [12,0,5], "pitch_deg": -10, "heading_deg": 0},
                  {"type": "auto"}],
      "flight": {"takeoff_m": [0,-40,0], "speed_mps": 3}})");
  }

  Mission Load(const json& document) const {
    const fs::path file = dir_ / "mission.json";
    std::ofstream(file) << document.dump(2);
    return LoadMission(file);
  }

  // Loads a broken mission and returns the error message (fails the test when it loads).
  std::string ErrorOf(const json& document) const {
    try {
      Load(document);
    } catch (const InputError& error) {
      return error.what();
    }
    ADD_FAILURE() << "mission loaded without error: " << document.dump();
    return "";
  }

  fs::path dir_;
};

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "message: " << (haystack)

TEST_F(MissionTest, TheIssueExampleLoads) {
  const Mission mission = Load(ValidMission());
  EXPECT_EQ(mission.proxy.path, (dir_ / "tower.obj").lexically_normal());
  EXPECT_EQ(mission.proxy.crs, "EPSG:32650");
  EXPECT_EQ(mission.camera.width_px, 5472);
  EXPECT_NEAR(mission.StandOffDistanceM(), 18.24, 1e-9);
  ASSERT_EQ(mission.objects.size(), 6u);
  EXPECT_EQ(mission.objects[0].type, ObjectType::kPlane);
  EXPECT_EQ(mission.objects[1].type, ObjectType::kBody);
  ASSERT_TRUE(mission.objects[1].regular.has_value());
  EXPECT_EQ(mission.objects[1].footprint_m.size(), 8u);
  EXPECT_TRUE(mission.objects[1].top);
  EXPECT_EQ(mission.objects[3].type, ObjectType::kLine);
  EXPECT_EQ(mission.objects[4].pitch_deg.value(), -10.0);
  EXPECT_EQ(mission.objects[5].type, ObjectType::kAuto);
  EXPECT_EQ(mission.objects[2].json_path, "objects[2]");
  ASSERT_EQ(mission.flight.takeoff_sites_m.size(), 1u);
  EXPECT_EQ(mission.flight.takeoff_sites_m[0], Eigen::Vector3d(0, -40, 0));
}

TEST_F(MissionTest, RegularPrismCornersAreOnTheCircleAndCounterClockwise) {
  const Mission mission = Load(ValidMission());
  const auto& corners = mission.objects[1].footprint_m;
  double area = 0;
  for (size_t i = 0; i < corners.size(); ++i) {
    EXPECT_NEAR(corners[i].norm(), 8.0, 1e-12);
    const auto& a = corners[i];
    const auto& b = corners[(i + 1) % corners.size()];
    area += a.x() * b.y() - b.x() * a.y();
  }
  EXPECT_GT(area, 0);  // counter-clockwise
  // The first corner at 22.5 degrees clockwise from north.
  EXPECT_NEAR(corners[0].x(), 8 * std::sin(22.5 * kPi / 180), 1e-12);
}

TEST_F(MissionTest, ClockwiseFootprintIsReversed) {
  json mission = ValidMission();
  mission["objects"][2]["footprint_m"] = json::parse("[[0,0],[0,8],[24,8],[24,0]]");
  const Mission loaded = Load(mission);
  EXPECT_EQ(loaded.objects[2].footprint_m.front(), Eigen::Vector2d(24, 0));
}

// evaluation.target: the selection keys of coverage.json's target.selection, validated with paths.
TEST_F(MissionTest, EvaluationTargetSelection) {
  json m = ValidMission();
  m["evaluation"] = json::parse(R"({"min_views": 3, "target": {"groups": ["storey1_wall", "roof"],
      "materials": ["stone"], "region_m": [[-5, -5], [5, -5], [5, 5], [-5, 5]], "normal": [0, -2, 0],
      "normal_max_angle_deg": 45}})");
  const Mission mission = Load(m);
  const EvaluationTargetSpec& target = mission.evaluation.target;
  EXPECT_EQ(mission.evaluation.min_views, 3);
  EXPECT_EQ(target.groups, (std::vector<std::string>{"storey1_wall", "roof"}));
  EXPECT_EQ(target.materials, (std::vector<std::string>{"stone"}));
  ASSERT_EQ(target.region_m.size(), 4u);
  ASSERT_TRUE(target.normal.has_value());
  EXPECT_LT((*target.normal - Eigen::Vector3d(0, -1, 0)).norm(), 1e-12);  // normalised
  EXPECT_EQ(target.normal_max_angle_deg, 45);
  EXPECT_FALSE(target.all);
  EXPECT_FALSE(target.Empty());
  m["evaluation"] = json::parse(R"({"target": {"all": true}})");
  EXPECT_TRUE(Load(m).evaluation.target.all);
  m.erase("evaluation");
  EXPECT_TRUE(Load(m).evaluation.target.Empty());

  auto error_of = [&](const char* target_json) {
    json broken = ValidMission();
    broken["evaluation"] = {{"target", json::parse(target_json)}};
    return ErrorOf(broken);
  };
  std::string error = error_of(R"({"normal": [0, 0]})");
  EXPECT_CONTAINS(error, "evaluation.target.normal");
  error = error_of(R"({"normal": [0, 0, 0]})");
  EXPECT_CONTAINS(error, "evaluation.target.normal");
  EXPECT_CONTAINS(error, "zero vector");
  error = error_of(R"({"normal": [0, 0, 1], "normal_max_angle_deg": 200})");
  EXPECT_CONTAINS(error, "evaluation.target.normal_max_angle_deg = 200");
  EXPECT_CONTAINS(error, "[0, 180]");
  EXPECT_CONTAINS(error_of(R"({"normal_max_angle_deg": 30})"), "evaluation.target.normal_max_angle_deg: applies to");
  error = error_of(R"({"groups": ["roof", 3]})");
  EXPECT_CONTAINS(error, "evaluation.target.groups[1] = 3");
  EXPECT_CONTAINS(error, "non-empty string");
  EXPECT_CONTAINS(error_of(R"({"materials": []})"), "evaluation.target.materials: must list at least one name");
  EXPECT_CONTAINS(error_of(R"({"region_m": [[0, 0], [1, 0]]})"), "evaluation.target.region_m: needs at least 3");
  EXPECT_CONTAINS(error_of(R"({"region_m": [[0, 0], [1, 1], [2, 2]]})"), "encloses no area");
  EXPECT_CONTAINS(error_of(R"({"all": "yes"})"), "evaluation.target.all");
  EXPECT_CONTAINS(error_of(R"({})"), "evaluation.target: selects nothing");
  error = error_of(R"({"group": ["roof"]})");
  EXPECT_CONTAINS(error, "evaluation.target");
  EXPECT_CONTAINS(error, "groups");  // the nearest allowed key
  EXPECT_CONTAINS(error_of(R"(["roof"])"), "evaluation.target");
}

TEST_F(MissionTest, ExplicitCamera) {
  json mission = ValidMission();
  mission["camera"] = json::parse(R"({"sensor_width_mm": 13.2, "sensor_height_mm": 8.8, "focal_length_mm": 8.8,
                                      "width_px": 5472, "height_px": 3648})");
  EXPECT_NEAR(Load(mission).camera.FocalPx(), 3648, 1e-9);
}

// Each broken mission: the message names the JSON path, the value where there is one, and the rule.
TEST_F(MissionTest, NegativeGsd) {
  json m = ValidMission();
  m["requirements"]["gsd_m"] = -0.005;
  const std::string error = ErrorOf(m);
  EXPECT_CONTAINS(error, "requirements.gsd_m");
  EXPECT_CONTAINS(error, "-0.005");
  EXPECT_CONTAINS(error, "greater than 0");
  EXPECT_CONTAINS(error, "mission.json");
}

TEST_F(MissionTest, OverlapOutsideUnitInterval) {
  json m = ValidMission();
  m["requirements"]["side_overlap"] = 1.0;
  const std::string error = ErrorOf(m);
  EXPECT_CONTAINS(error, "requirements.side_overlap = 1");
  EXPECT_CONTAINS(error, "[0, 0.95]");  // docs/limits.md
  m = ValidMission();
  m["requirements"]["forward_overlap"] = -0.1;
  EXPECT_CONTAINS(ErrorOf(m), "requirements.forward_overlap");
}

TEST_F(MissionTest, ZMaxNotAboveZMin) {
  json m = ValidMission();
  m["objects"][1]["z_max_m"] = 0;
  const std::string error = ErrorOf(m);
  EXPECT_CONTAINS(error, "objects[1].z_max_m");
  EXPECT_CONTAINS(error, "greater than z_min_m");
}

TEST_F(MissionTest, MissingMeshFileIsNamedWithItsPath) {
  json m = ValidMission();
  m["proxy"]["path"] = "no_such_tower.obj";
  const std::string error = ErrorOf(m);
  EXPECT_CONTAINS(error, "proxy.path");
  EXPECT_CONTAINS(error, (dir_ / "no_such_tower.obj").string());
  EXPECT_CONTAINS(error, "not found");
}

TEST_F(MissionTest, UnreadableMeshFile) {
  if (geteuid() == 0) {
    // root reads everything: a directory stands in for an unreadable file.
    fs::create_directories(dir_ / "a_folder.obj");
    json m = ValidMission();
    m["proxy"]["path"] = "a_folder.obj";
    EXPECT_CONTAINS(ErrorOf(m), "not a regular file");
  } else {
    std::ofstream(dir_ / "locked.obj") << "v 0 0 0\n";
    fs::permissions(dir_ / "locked.obj", fs::perms::none);
    json m = ValidMission();
    m["proxy"]["path"] = "locked.obj";
    EXPECT_CONTAINS(ErrorOf(m), "cannot be read");
  }
}

TEST_F(MissionTest, UnknownCameraPreset) {
  json m = ValidMission();
  m["camera"]["preset"] = "dji_phantom9";
  const std::string error = ErrorOf(m);
  EXPECT_CONTAINS(error, "camera.preset");
  EXPECT_CONTAINS(error, "dji_phantom9");
  EXPECT_CONTAINS(error, "dji_p4rtk");
}

TEST_F(MissionTest, NanIsRejected) {
  // JSON has no NaN literal; a file that writes one is not JSON and fails with line:column.
  const fs::path file = dir_ / "mission.json";
  std::string text = ValidMission().dump(2);
  text.replace(text.find("0.005"), 5, "NaN");
  std::ofstream(file) << text;
  try {
    LoadMission(file);
    FAIL();
  } catch (const InputError& error) {
    EXPECT_CONTAINS(error.what(), "mission.json:");
    EXPECT_CONTAINS(error.what(), "invalid JSON");
  }
  // A string "NaN" where a number belongs names the field.
  json m = ValidMission();
  m["requirements"]["gsd_m"] = "NaN";
  const std::string error = ErrorOf(m);
  EXPECT_CONTAINS(error, "requirements.gsd_m");
  EXPECT_CONTAINS(error, "must be a number");
}

TEST_F(MissionTest, WrongType) {
  json m = ValidMission();
  m["objects"][1]["top"] = "yes";
  const std::string error = ErrorOf(m);
  EXPECT_CONTAINS(error, "objects[1].top");
  EXPECT_CONTAINS(error, "true or false");
  m = ValidMission();
  m["objects"] = json::object();
  EXPECT_CONTAINS(ErrorOf(m), "objects: must be an array");
}

TEST_F(MissionTest, UnknownKeySuggestsTheNearest) {
  json m = ValidMission();
  m["objects"][1]["z_max"] = 22;
  m["objects"][1].erase("z_max_m");
  const std::string error = ErrorOf(m);
  EXPECT_CONTAINS(error, "objects[1].z_max");
  EXPECT_CONTAINS(error, "unknown key \"z_max\"");
  EXPECT_CONTAINS(error, "did you mean \"z_max_m\"");
  m = ValidMission();
  m["requirments"] = m["requirements"];
  EXPECT_CONTAINS(ErrorOf(m), "did you mean \"requirements\"");
}

TEST_F(MissionTest, MissingRequiredKey) {
  json m = ValidMission();
  m["requirements"].erase("gsd_m");
  EXPECT_CONTAINS(ErrorOf(m), "requirements.gsd_m: required key is missing");
  m = ValidMission();
  m.erase("camera");
  EXPECT_CONTAINS(ErrorOf(m), "camera: required key is missing");
}

TEST_F(MissionTest, UnknownObjectType) {
  json m = ValidMission();
  m["objects"][3]["type"] = "curve";
  const std::string error = ErrorOf(m);
  EXPECT_CONTAINS(error, "objects[3].type = \"curve\"");
  EXPECT_CONTAINS(error, "point, line, plane, body, auto");
}

TEST_F(MissionTest, DegeneratePolygon) {
  json m = ValidMission();
  m["objects"][0]["polygon_m"] = json::parse("[[0,0,0],[10,0,0],[20,0,0]]");
  EXPECT_CONTAINS(ErrorOf(m), "objects[0].polygon_m: polygon is degenerate");
  m["objects"][0]["polygon_m"] = json::parse("[[0,0,0],[10,0,0]]");
  EXPECT_CONTAINS(ErrorOf(m), "needs at least 3 points, got 2");
}

TEST_F(MissionTest, NonPlanarPolygon) {
  json m = ValidMission();
  m["objects"][0]["polygon_m"] = json::parse("[[0,0,0],[30,0,0],[30,0,12],[0,5,12]]");
  EXPECT_CONTAINS(ErrorOf(m), "roughly planar");
}

TEST_F(MissionTest, WrongVectorLength) {
  json m = ValidMission();
  m["objects"][3]["from_m"] = json::parse("[0, 0]");
  const std::string error = ErrorOf(m);
  EXPECT_CONTAINS(error, "objects[3].from_m = [0,0]");
  EXPECT_CONTAINS(error, "array of 3 numbers");
}

TEST_F(MissionTest, LineOfZeroLength) {
  json m = ValidMission();
  m["objects"][3]["to_m"] = m["objects"][3]["from_m"];
  EXPECT_CONTAINS(ErrorOf(m), "objects[3].to_m: equals from_m");
}

TEST_F(MissionTest, PointNeedsExactlyOneLocation) {
  json m = ValidMission();
  m["objects"][4]["ray"] = json::parse(R"({"from_m": [12, -10, 5], "dir": [0, 1, 0]})");
  EXPECT_CONTAINS(ErrorOf(m), "objects[4]: a point needs exactly one of");
  m["objects"][4].erase("at_m");
  m["objects"][4]["ray"]["dir"] = json::parse("[0, 0, 0]");
  EXPECT_CONTAINS(ErrorOf(m), "objects[4].ray.dir: must not be the zero vector");
}

TEST_F(MissionTest, RegularPrismWithTooFewSides) {
  json m = ValidMission();
  m["objects"][1]["regular"]["sides"] = 2;
  EXPECT_CONTAINS(ErrorOf(m), "objects[1].regular.sides = 2: must be at least 3");
  m["objects"][1]["regular"]["sides"] = 4.5;
  EXPECT_CONTAINS(ErrorOf(m), "must be an integer");
}

TEST_F(MissionTest, BodyWithBothDefinitions) {
  json m = ValidMission();
  m["objects"][2]["regular"] = m["objects"][1]["regular"];
  EXPECT_CONTAINS(ErrorOf(m), "objects[2]: a body needs exactly one of");
}

TEST_F(MissionTest, FootprintAutoAndBadString) {
  json m = ValidMission();
  m["objects"][2]["footprint_m"] = "auto";
  m["objects"][2].erase("z_min_m");
  m["objects"][2].erase("z_max_m");
  EXPECT_TRUE(Load(m).objects[2].footprint_auto);
  m["objects"][2]["footprint_m"] = "automatic";
  EXPECT_CONTAINS(ErrorOf(m), "must be a polygon or \"auto\"");
}

TEST_F(MissionTest, EmptyObjectList) {
  json m = ValidMission();
  m["objects"] = json::array();
  EXPECT_CONTAINS(ErrorOf(m), "objects: must list at least one object");
}

TEST_F(MissionTest, BadUpAxisAndScale) {
  json m = ValidMission();
  m["proxy"]["up"] = "x";
  EXPECT_CONTAINS(ErrorOf(m), "proxy.up = \"x\": must be \"z\" or \"y\"");
  m = ValidMission();
  m["proxy"]["unit_scale"] = 0;
  EXPECT_CONTAINS(ErrorOf(m), "proxy.unit_scale = 0: must be greater than 0");
}

TEST_F(MissionTest, NoFlyVolumeChecked) {
  json m = ValidMission();
  m["flight"]["no_fly"] = json::parse(R"([{"polygon_m": [[0,0],[1,0],[1,1]], "z_min_m": 5, "z_max_m": 2}])");
  EXPECT_CONTAINS(ErrorOf(m), "flight.no_fly[0].z_max_m");
}

TEST_F(MissionTest, InvalidJsonGivesLineAndColumn) {
  const fs::path file = dir_ / "mission.json";
  std::ofstream(file) << "{\n  \"proxy\": {\"path\": \"tower.obj\",}\n}\n";
  try {
    LoadMission(file);
    FAIL();
  } catch (const InputError& error) {
    EXPECT_CONTAINS(error.what(), "mission.json:2:");
  }
}

TEST_F(MissionTest, MissingMissionFile) {
  try {
    LoadMission(dir_ / "nope.json");
    FAIL();
  } catch (const InputError& error) {
    EXPECT_CONTAINS(error.what(), "nope.json: mission file not found");
  }
}

}  // namespace
}  // namespace nook
