// Hostile missions (issue #18): numbers that pass JSON but not physics, sizes that would exhaust
// memory, malformed JSON and files that are not files. Each is refused by `nook validate` and
// `nook plan` in well under the timeout, on one line naming the file and the field, with no plan
// folder left behind.
#include <sys/stat.h>

#include "tests/reliability/hostile.h"

namespace nook {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using testing::ExpectRefused;
using testing::RunNookIn;

class HostileMissionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("hostile_mission");
    testing::WriteBox(dir_ / "box.obj");
  }
  // Writes `mission` as m.json and expects validate and plan to refuse it with `expected`.
  void ExpectMissionRefused(const json& mission, const std::vector<std::string>& expected) {
    std::ofstream(dir_ / "m.json") << mission.dump();
    ExpectRefused(RunNookIn(dir_, "validate m.json"), expected);
    ExpectRefused(RunNookIn(dir_, "plan -q --out out m.json"), expected);
    EXPECT_FALSE(fs::exists(dir_ / "out")) << "plan left its folder behind";
  }
  json Camera(double focal_mm, int width_px, int height_px) {
    return {{"sensor_width_mm", 13.2}, {"sensor_height_mm", 8.8}, {"focal_length_mm", focal_mm},
            {"width_px", width_px}, {"height_px", height_px}};
  }
  fs::path dir_;
};

TEST_F(HostileMissionTest, TheBoxMissionItselfIsValid) {
  std::ofstream(dir_ / "m.json") << testing::BoxMission().dump();
  const testing::NookResult result = RunNookIn(dir_, "validate m.json");
  EXPECT_EQ(result.status, 0) << result.output;
  EXPECT_NE(result.output.find("m.json: valid (1 objects"), std::string::npos) << result.output;
}

TEST_F(HostileMissionTest, ClearanceOutOfRange) {
  json m = testing::BoxMission();
  m["requirements"]["min_clearance_m"] = 1e308;  // was an Embree assertion (SIGABRT) in plan
  ExpectMissionRefused(m, {"m.json: requirements.min_clearance_m = 1e+308: must be in (0, 100] m"});
  m["requirements"]["min_clearance_m"] = 150;
  ExpectMissionRefused(m, {"m.json: requirements.min_clearance_m = 150: must be in (0, 100] m"});
}

TEST_F(HostileMissionTest, HugeAndFarTakeoff) {
  json m = testing::BoxMission();
  m["flight"]["takeoff_m"] = {1e308, 0, 0};
  ExpectMissionRefused(m, {"m.json: flight.takeoff_m[0] = 1e+308: must be within +-1e+08 m"});
  // Far but representable: the model check (500 m beside a small model) refuses it before the
  // path's segment checks would step along a 10,000 km leg.
  m["flight"]["takeoff_m"] = {1e7, 0, 0};
  ExpectMissionRefused(m, {"flight.takeoff_m = [10000000, 0, 0]: 9999990 m outside the model", "allowed margin 500 m"});
}

TEST_F(HostileMissionTest, CameraOutOfRange) {
  json m = testing::BoxMission();
  m["camera"] = Camera(1e300, 5472, 3648);  // was an Embree assertion
  ExpectMissionRefused(m, {"m.json: camera.focal_length_mm = 1e+300: must be in (0, 1000] mm"});
  m["camera"] = Camera(8.8, 1, 1);  // was std::bad_alloc
  ExpectMissionRefused(m, {"m.json: camera.width_px = 1: must be in [64, 100000]"});
  m["camera"] = Camera(8.8, 20000, 20000);
  ExpectMissionRefused(m, {"m.json: camera.height_px = 20000: 20000 x 20000 = 400 Mpx per image; at most 200 Mpx"});
  m["camera"] = Camera(8.8, 5472, 3648);
  m["camera"]["sensor_width_mm"] = 1e-3;  // f_px 4.8e7: a stand-off of 240 km
  m["camera"]["sensor_height_mm"] = 1e-3;
  ExpectMissionRefused(m, {"m.json: requirements.gsd_m = 0.005: the stand-off d = f_px x GSD", "at most 1000 m"});
}

TEST_F(HostileMissionTest, CountsThatWouldExhaustMemory) {
  json m = testing::BoxMission();
  m["objects"][0] = json::parse(R"({"type": "body", "regular": {"sides": 100000, "center_m": [5, 5], "radius_m": 5},
                                    "z_min_m": 0, "z_max_m": 10})");
  ExpectMissionRefused(m, {"m.json: objects[0].regular.sides = 100000: must be at most 1000"});
  m["objects"][0]["regular"]["sides"] = 1e9;
  ExpectMissionRefused(m, {"objects[0].regular.sides = 1000000000: must be at most 1000"});

  m = testing::BoxMission();
  m["objects"] = json::array();
  for (int i = 0; i < 20000; ++i) m["objects"].push_back({{"type", "point"}, {"at_m", {5, 0, 5}}});
  ExpectMissionRefused(m, {"m.json: objects: lists 20000 objects; at most 2000"});

  m = testing::BoxMission();
  m["objects"][0]["convergent"]["heading_offsets_deg"] = std::vector<double>(100000, 1.0);
  ExpectMissionRefused(m, {"m.json: objects[0].convergent.heading_offsets_deg: lists 100000 offsets; at most 64"});
}

TEST_F(HostileMissionTest, TourTooLargeForItsCostMatrix) {
  // 4 bodies of 1000 sides: 4000 strips from one site, a 4 n^2 cost matrix of 0.5 GB and 16
  // million transition checks. Refused before the matrix (the strips' own warnings come first).
  json m = testing::BoxMission();
  m["objects"][0] = json::parse(R"({"type": "body", "regular": {"sides": 1000, "center_m": [5, 5], "radius_m": 5},
                                    "z_min_m": 0, "z_max_m": 10})");
  for (int i = 0; i < 3; ++i) m["objects"].push_back(m["objects"][0]);
  std::ofstream(dir_ / "m.json") << m.dump();
  const testing::NookResult result = RunNookIn(dir_, "plan -q --out out m.json", 30);
  EXPECT_EQ(result.status, 1) << result.output;
  EXPECT_NE(result.output.find("m.json: 4000 strips to fly from one take-off site; at most 3000"), std::string::npos)
      << result.output;
  EXPECT_EQ(result.output.find("bad_alloc"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "out" / "plan.json"));
}

TEST_F(HostileMissionTest, StageSectionsAreValidatedUpFront) {
  // The run, ortho and evaluation sections were accepted silently and failed (or were ignored)
  // stages later; validate and plan refuse them now.
  const std::vector<std::pair<json, std::string>> cases = {
      {{{"run", {{"preview_width_px", 1e9}}}}, "m.json: run.preview_width_px = 1000000000.0: must be in [64, 16384]"},
      {{{"run", {{"backend", "vulkan"}}}}, "m.json: run.backend = \"vulkan\": must be auto, egl or osmesa"},
      {{{"run", {{"ortho_views", {"facade:north"}}}}},
       "m.json: run.ortho_views[0] = \"facade:north\": facade:AZ needs an azimuth in degrees"},
      {{{"ortho", {{"gsd_m", 5}}}}, "m.json: ortho.gsd_m = 5: must be in (0, 1]"},
      {{{"ortho", {{"gsdm", 0.01}}}}, "m.json: ortho.gsdm: unknown key \"gsdm\" (did you mean \"gsd_m\"?)"},
      {{{"evaluation", {{"min_views", 0}}}}, "m.json: evaluation.min_views = 0: must be in [1, 100]"},
      {{{"evaluation", {{"samples_per_m2", 1e12}}}}, "m.json: evaluation.samples_per_m2 = 1000000000000.0: must be in (0, 10000]"},
  };
  for (const auto& [section, message] : cases) {
    json m = testing::BoxMission();
    m.update(section);
    ExpectMissionRefused(m, {message});
  }
}

TEST_F(HostileMissionTest, FlightModelOutOfRange) {
  json m = testing::BoxMission();
  m["flight"]["acceleration_mps2"] = 1e-300;
  ExpectMissionRefused(m, {"m.json: flight.acceleration_mps2 = 1e-300: must be in [0.1, 20]"});
  m = testing::BoxMission();
  m["flight"]["battery_minutes"] = 1e9;
  ExpectMissionRefused(m, {"m.json: flight.battery_minutes = 1000000000.0: must be in (0, 180]"});
}

TEST_F(HostileMissionTest, SpacingsThatWouldNeedMillionsOfPhotos) {
  json m = testing::BoxMission();
  m["requirements"]["gsd_m"] = 1e308;  // named with its own limit, not the +-1e8 m of every *_m key
  ExpectMissionRefused(m, {"m.json: requirements.gsd_m = 1e+308: must be at most 1 m"});
  m["requirements"]["gsd_m"] = 1e-9;
  ExpectMissionRefused(m, {"m.json: requirements.gsd_m = 1e-09: must be at least 0.0001 m"});
  m = testing::BoxMission();
  m["requirements"]["forward_overlap"] = 0.999999;
  ExpectMissionRefused(m, {"m.json: requirements.forward_overlap = 0.999999: must be in [0, 0.95]"});
}

TEST_F(HostileMissionTest, PlanWithAFarWaypoint) {
  // A plan.json whose path jumps 10,000 km: `nook check` stepped along it for minutes.
  std::ofstream(dir_ / "m.json") << testing::BoxMission().dump();
  const testing::NookResult planned = RunNookIn(dir_, "plan -q --out out m.json", 60);
  ASSERT_EQ(planned.status, 0) << planned.output;
  std::ifstream in(dir_ / "out" / "plan.json");
  json plan = json::parse(in);
  ASSERT_GE(plan["path"]["waypoints"].size(), 3u);
  plan["path"]["waypoints"][1]["position_m"] = {1e7, 0, 10};
  std::ofstream(dir_ / "far.json") << plan.dump();
  ExpectRefused(RunNookIn(dir_, "check far.json"),
                {"far.json: path.waypoints[1].position_m: is 9.99996e+06 m from the previous waypoint; a leg is at most 20000 m"});
}

TEST_F(HostileMissionTest, OrthoRasterTooLarge) {
  // 2.5e11 pixels at --gsd 2e-5 were allocated; refused before any work, naming the fix.
  std::ofstream(dir_ / "m.json") << testing::BoxMission().dump();
  ExpectRefused(RunNookIn(dir_, "ortho -q --out ortho --gsd 2e-5 m.json"), {"ortho image of 500000 x 500000 px (2.5e+11 px) is too large", "--gsd, ortho.gsd_m", "--extent, ortho.extent_m"});
  EXPECT_FALSE(fs::exists(dir_ / "ortho" / "dom.tif"));
}

TEST_F(HostileMissionTest, EvaluationSampleBudget) {
  // A 2.24 km square ground of 100,352 triangles at the densest allowed sampling: each triangle
  // reaches the 32 x 32 cap, 1.03e8 samples in all, over the 1e8 budget.
  std::ofstream obj(dir_ / "ground.obj");
  const int n = 224;  // 224 x 224 quads = 100,352 triangles
  for (int y = 0; y <= n; ++y) for (int x = 0; x <= n; ++x) obj << "v " << x * 10 << " " << y * 10 << " 0\n";
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const int a = y * (n + 1) + x + 1;
      obj << "f " << a << " " << a + 1 << " " << a + n + 2 << "\nf " << a << " " << a + n + 2 << " " << a + n + 1 << "\n";
    }
  }
  obj.close();
  json m = testing::BoxMission("ground.obj");
  m["objects"] = json::parse(R"([{"type": "auto"}])");
  m["evaluation"]["samples_per_m2"] = 10000;
  std::ofstream(dir_ / "m.json") << m.dump();
  ExpectRefused(RunNookIn(dir_, "validate m.json", 30),
                {"m.json: evaluation.samples_per_m2 = 1e+04 gives 4.11e+08 samples on the model's 5.02e+06 m2; at most 1e+08"});
}

TEST_F(HostileMissionTest, DeeplyNestedJson) {
  // 100,000 levels overflowed the stack of recursive JSON code; refused at level 257.
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  for (const char* key : {"name", "description"}) {
    std::string text = testing::BoxMission().dump();
    text.insert(1, "\"" + std::string(key) + "\": " + deep + ", ");
    testing::WriteText(dir_ / "m.json", text);
    ExpectRefused(RunNookIn(dir_, "validate m.json"), {"m.json:1:", "invalid JSON: nested deeper than 256 levels"});
  }
  std::string text = testing::BoxMission().dump();
  text.replace(text.find("0.005"), 5, deep);
  testing::WriteText(dir_ / "m.json", text);
  ExpectRefused(RunNookIn(dir_, "plan --out out m.json"), {"invalid JSON: nested deeper than 256 levels"});
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(HostileMissionTest, DuplicateKeysOverflowAndNul) {
  std::string text = testing::BoxMission().dump();
  text.insert(text.find("\"gsd_m\""), "\"gsd_m\": 0.5, ");
  testing::WriteText(dir_ / "m.json", text);
  ExpectRefused(RunNookIn(dir_, "validate m.json"), {"m.json: requirements.gsd_m: duplicate key \"gsd_m\""});

  text = testing::BoxMission().dump();
  text.replace(text.find("0.005"), 5, "1e400");
  testing::WriteText(dir_ / "m.json", text);
  ExpectRefused(RunNookIn(dir_, "validate m.json"), {"m.json:1:", "invalid JSON: number 1e400 is out of range"});

  json m = testing::BoxMission();
  m["proxy"]["path"] = std::string("box.obj\0.txt", 12);
  ExpectMissionRefused(m, {"m.json: proxy.path: contains a NUL character"});
}

TEST_F(HostileMissionTest, MissionThatIsNotARegularFile) {
  ASSERT_EQ(mkfifo((dir_ / "fifo.json").c_str(), 0600), 0);  // opening it would block for ever
  ExpectRefused(RunNookIn(dir_, "validate fifo.json"), {"fifo.json: mission file is a FIFO, not a regular file"});
  ExpectRefused(RunNookIn(dir_, "plan --out out fifo.json"), {"fifo.json: mission file is a FIFO"});
  ExpectRefused(RunNookIn(dir_, "validate /dev/zero"), {"/dev/zero: mission file is a device, not a regular file"});
  ExpectRefused(RunNookIn(dir_, "validate /dev/urandom"), {"/dev/urandom: mission file is a device"});
  fs::create_directories(dir_ / "folder.json");
  ExpectRefused(RunNookIn(dir_, "validate folder.json"), {"folder.json: mission file is a directory"});
  // Over the 16 MiB cap: refused by its size, never read.
  {
    std::ofstream big(dir_ / "big.json");
    big << "{\"name\": \"" << std::string(17 << 20, 'x') << "\"}";
  }
  ExpectRefused(RunNookIn(dir_, "validate big.json"), {"big.json: mission file is 17825804 bytes; at most 16777216 are read"});
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(HostileMissionTest, PlanIntoTheMissionsOwnFolderKeepsTheMission) {
  // A mission named plan.json planned into its own folder was overwritten by the plan.
  const std::string mission = testing::BoxMission().dump();
  testing::WriteText(dir_ / "plan.json", mission);
  ExpectRefused(RunNookIn(dir_, "plan -q --out . plan.json"), {"plan.json: the plan would overwrite the mission file"});
  std::ifstream in(dir_ / "plan.json");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), mission);
}

TEST_F(HostileMissionTest, PlanFileThatIsNotARegularFile) {
  ASSERT_EQ(mkfifo((dir_ / "plan.json").c_str(), 0600), 0);
  ExpectRefused(RunNookIn(dir_, "check plan.json"), {"plan.json: plan file is a FIFO, not a regular file"});
  testing::WriteText(dir_ / "p.json", "{\"schema\": \"nook.plan\", \"schema\": \"nook.plan\"}");
  ExpectRefused(RunNookIn(dir_, "check p.json"), {"p.json: schema: duplicate key \"schema\""});
}

}  // namespace
}  // namespace nook
