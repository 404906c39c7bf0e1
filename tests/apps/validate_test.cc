// `nook validate` through the binary: the checks that need the proxy but no planning
// (core/mission_checks.h), the `run` and `ortho` sections, their messages and exit codes.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

// An axis-aligned closed box as OBJ (outward winding).
void WriteBoxObj(const fs::path& path, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::ofstream out(path);
  for (int i = 0; i < 8; ++i) {
    out << "v " << (i & 1 ? hi.x() : lo.x()) << " " << (i & 2 ? hi.y() : lo.y()) << " " << (i & 4 ? hi.z() : lo.z())
        << "\n";
  }
  out << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
}

class ValidateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("validate");
    WriteBoxObj(dir_ / "box.obj", {0, -3, 0}, {48, 40, 22});
  }
  // A valid mission on box.obj, changed by `edit`.
  json Mission(const json& edit = json::object()) const {
    json mission = json::parse(R"({"proxy": {"path": "box.obj"}, "camera": {"preset": "dji_p4rtk"},
        "requirements": {"gsd_m": 0.005}, "objects": [{"type": "auto"}]})");
    mission.merge_patch(edit);
    return mission;
  }
  // Runs `nook validate` on `mission` written as NAME.json; returns the exit code.
  int Validate(const json& mission, const std::string& name, std::string* output) const {
    const fs::path path = dir_ / (name + ".json");
    std::ofstream(path) << mission.dump(2);
    return testing::RunCommand(testing::NookBinary().string() + " validate " + path.string(), output);
  }
  fs::path dir_;
};

TEST_F(ValidateTest, AValidMissionPrintsTheModel) {
  std::string output;
  EXPECT_EQ(Validate(Mission(), "good", &output), 0) << output;
  EXPECT_NE(output.find("good.json: valid ("), std::string::npos) << output;
  EXPECT_NE(output.find("model 12 triangles, bounds x 0..48, y -3..40, z 0..22 m"), std::string::npos) << output;
  EXPECT_EQ(output.find("warning"), std::string::npos) << output;
}

TEST_F(ValidateTest, AnObjectFiveKilometresAwayIsAnError) {
  std::string output;
  const json mission = Mission({{"objects", {{{"type", "auto"}}, {{"type", "point"}, {"at_m", {5000, 0, 3}}}}}});
  EXPECT_EQ(Validate(mission, "far_point", &output), 1) << output;
  EXPECT_NE(output.find("far_point.json: objects[1].at_m = [5000, 0, 3]: 4952 m outside the model "
                        "(bounds x 0..48, y -3..40, z 0..22"),
            std::string::npos)
      << output;
  EXPECT_NE(output.find("proxy frame"), std::string::npos) << output;
  EXPECT_EQ(output.find("valid ("), std::string::npos) << output;
}

TEST_F(ValidateTest, EveryKindOfCoordinateIsChecked) {
  std::string output;
  // Take-off 3 km south.
  EXPECT_EQ(Validate(Mission({{"flight", {{"takeoff_m", {0, -3000, 0}}}}}), "far_takeoff", &output), 1) << output;
  EXPECT_NE(output.find("flight.takeoff_m = [0, -3000, 0]: 2997 m outside the model"), std::string::npos) << output;
  // A take-off beside the model, or across the square, is fine.
  EXPECT_EQ(Validate(Mission({{"flight", {{"takeoff_m", {0, -40, 0}}}}}), "near_takeoff", &output), 0) << output;
  EXPECT_EQ(Validate(Mission({{"flight", {{"takeoff_m", {0, -300, 0}}}}}), "square_takeoff", &output), 0) << output;
  // World coordinates in a proxy-frame field: the message says the offset would bring it home.
  EXPECT_EQ(Validate(Mission({{"proxy", {{"offset_m", {500000, 4000000, 0}}}},
                              {"objects", {{{"type", "line"}, {"from_m", {500000, 4000000, 5}}, {"to_m", {500020, 4000000, 5}}}}}}),
                     "world_line", &output),
            1)
      << output;
  EXPECT_NE(output.find("objects[0].from_m = [500000, 4000000, 5]"), std::string::npos) << output;
  EXPECT_NE(output.find("minus proxy.offset_m it would lie on the model"), std::string::npos) << output;
  // A region, a body footprint, a height range, a no-fly zone and the evaluation's region.
  const json region = {{5000, 5000}, {5010, 5000}, {5010, 5010}};
  EXPECT_EQ(Validate(Mission({{"objects", {{{"type", "auto"}, {"region_m", region}}}}}), "far_region", &output), 1);
  EXPECT_NE(output.find("objects[0].region_m = [[5000, 5000], [5010, 5000], ...]"), std::string::npos) << output;
  EXPECT_EQ(Validate(Mission({{"objects", {{{"type", "body"}, {"footprint_m", {{0, 0}, {10, 0}, {10, 9000}}},
                                            {"z_min_m", 0}, {"z_max_m", 9}}}}}),
                     "far_footprint", &output),
            1);
  EXPECT_NE(output.find("objects[0].footprint_m[2] = [10, 9000]"), std::string::npos) << output;
  EXPECT_EQ(Validate(Mission({{"objects", {{{"type", "body"}, {"footprint_m", {{0, 0}, {10, 0}, {10, 9}}},
                                            {"z_min_m", 4000}, {"z_max_m", 4009}}}}}),
                     "high_body", &output),
            1);
  EXPECT_NE(output.find("objects[0].z_min_m = 4000"), std::string::npos) << output;
  EXPECT_EQ(Validate(Mission({{"flight", {{"no_fly", {{{"polygon_m", region}, {"z_min_m", 0}, {"z_max_m", 50}}}}}}}),
                     "far_no_fly", &output),
            1);
  EXPECT_NE(output.find("flight.no_fly[0].polygon_m"), std::string::npos) << output;
  EXPECT_EQ(Validate(Mission({{"evaluation", {{"target", {{"region_m", region}}}}}}), "far_target", &output), 1);
  EXPECT_NE(output.find("evaluation.target.region_m"), std::string::npos) << output;
}

TEST_F(ValidateTest, ATinyModelIsWarnedAbout) {
  WriteBoxObj(dir_ / "small.obj", {0, 0, 0}, {0.34, 0.2, 0.3});
  std::string output;
  EXPECT_EQ(Validate(Mission({{"proxy", {{"path", "small.obj"}}}}), "small", &output), 0) << output;
  EXPECT_NE(output.find("warning: "), std::string::npos) << output;
  EXPECT_NE(output.find("the model is 0.34 m in its largest extent"), std::string::npos) << output;
  EXPECT_NE(output.find("under 1 m"), std::string::npos) << output;
  EXPECT_NE(output.find("proxy.unit_scale"), std::string::npos) << output;
  EXPECT_NE(output.find("valid ("), std::string::npos) << output;
  EXPECT_EQ(output.find("lie on its side"), std::string::npos) << output;
}

TEST_F(ValidateTest, AStatueReadWithTheWrongUpAxisIsWarnedAbout) {
  NOOK_REQUIRE_SHARED_DATA();
  const fs::path statues = testing::SharedDataDir() / "odedstein_meshes";
  const fs::path demosthenes = statues / "demosthenes" / "demosthenes-low-res.obj";
  const fs::path lion = statues / "lionstatue" / "lionstatue.obj";
  if (!fs::exists(demosthenes) || !fs::exists(lion)) GTEST_SKIP() << "odedstein_meshes not in " << statues;
  // Both files are Y-up.
  std::string output;
  EXPECT_EQ(Validate(Mission({{"proxy", {{"path", demosthenes.string()}, {"up", "z"}}}, {"requirements", {{"gsd_m", 0.001}}}}),
                     "demosthenes_z", &output),
            0)
      << output;
  EXPECT_NE(output.find("warning: "), std::string::npos) << output;
  EXPECT_NE(output.find("lie on its side"), std::string::npos) << output;
  EXPECT_NE(output.find("set proxy.up: \"y\""), std::string::npos) << output;
  EXPECT_EQ(Validate(Mission({{"proxy", {{"path", demosthenes.string()}, {"up", "y"}}}, {"requirements", {{"gsd_m", 0.001}}}}),
                     "demosthenes_y", &output),
            0)
      << output;
  EXPECT_EQ(output.find("warning"), std::string::npos) << output;
  EXPECT_EQ(Validate(Mission({{"proxy", {{"path", lion.string()}, {"up", "z"}}}, {"requirements", {{"gsd_m", 0.001}}}}),
                     "lion_z", &output),
            0)
      << output;
  EXPECT_NE(output.find("lie on its side"), std::string::npos) << output;
  EXPECT_NE(output.find("set proxy.up: \"y\""), std::string::npos) << output;
  EXPECT_EQ(Validate(Mission({{"proxy", {{"path", lion.string()}, {"up", "y"}}}, {"requirements", {{"gsd_m", 0.001}}}}),
                     "lion_y", &output),
            0)
      << output;
  EXPECT_EQ(output.find("warning"), std::string::npos) << output;
}

TEST_F(ValidateTest, TheRunSectionIsCheckedUpFront) {
  std::string output;
  EXPECT_EQ(Validate(Mission({{"run", {{"preview_width_px", 1e9}}}}), "wide", &output), 1) << output;
  EXPECT_NE(output.find("wide.json: run.preview_width_px = "), std::string::npos) << output;
  EXPECT_NE(output.find(": must be in [64, 16384]"), std::string::npos) << output;
  EXPECT_EQ(Validate(Mission({{"run", {{"outputs", "bogus"}}}}), "bogus", &output), 1) << output;
  EXPECT_NE(output.find("run.outputs = \"bogus\": unknown output \"bogus\" (a comma list of color, depth, normal, id)"),
            std::string::npos)
      << output;
  EXPECT_EQ(Validate(Mission({{"run", {{"ortho_views", {"dom", "side"}}}}}), "view", &output), 1) << output;
  EXPECT_NE(output.find("run.ortho_views[1] = \"side\""), std::string::npos) << output;
  EXPECT_EQ(Validate(Mission({{"run", {{"preview", 320}}}}), "run_key", &output), 1) << output;
  EXPECT_NE(output.find("run.preview: unknown key \"preview\" (did you mean \"preview_width_px\"?)"), std::string::npos)
      << output;
  EXPECT_EQ(Validate(Mission({{"run", {{"preview_width_px", 320}, {"outputs", "color,depth"}}}}), "run_ok", &output), 0)
      << output;
}

TEST_F(ValidateTest, TheOrthoSectionIsCheckedUpFront) {
#if !NOOK_HAVE_ORTHO
  GTEST_SKIP() << "built without the ortho module";
#endif
  std::string output;
  EXPECT_EQ(Validate(Mission({{"ortho", {{"gsd", 0.01}}}}), "ortho_key", &output), 1) << output;
  EXPECT_NE(output.find("ortho_key.json: ortho.gsd: unknown key \"gsd\" (did you mean \"gsd_m\"?)"), std::string::npos)
      << output;
  EXPECT_EQ(Validate(Mission({{"ortho", {{"gsd_m", 5}}}}), "ortho_gsd", &output), 1) << output;
  EXPECT_NE(output.find("ortho.gsd_m = 5: must be in (0, 1]"), std::string::npos) << output;
  EXPECT_EQ(Validate(Mission({{"ortho", {{"tile_px", 8}}}}), "ortho_tile", &output), 1) << output;
  EXPECT_NE(output.find("ortho.tile_px = 8: must be in [16, 16384]"), std::string::npos) << output;
  EXPECT_EQ(Validate(Mission({{"ortho", {{"view", "top"}}}}), "ortho_view", &output), 1) << output;
  EXPECT_NE(output.find("ortho_view.json: ortho.view = \"top\""), std::string::npos) << output;
}

TEST_F(ValidateTest, EvaluationAndLabelsAreBounded) {
  std::string output;
  EXPECT_EQ(Validate(Mission({{"evaluation", {{"samples_per_m2", 1e6}}}}), "samples", &output), 1) << output;
  EXPECT_NE(output.find("evaluation.samples_per_m2 = "), std::string::npos) << output;
  EXPECT_EQ(Validate(Mission({{"evaluation", {{"min_views", 1000}}}}), "views", &output), 1) << output;
  EXPECT_NE(output.find("evaluation.min_views = 1000: must be in [1, 100]"), std::string::npos) << output;
  EXPECT_EQ(Validate(Mission({{"version", 2}}), "version", &output), 1) << output;
  EXPECT_NE(output.find("version = 2: must be a string"), std::string::npos) << output;
}

TEST_F(ValidateTest, TheBundledTowerIsValidWithoutWarnings) {
  std::string output;
  const fs::path mission = testing::AssetsDir() / "tower" / "mission.json";
  ASSERT_TRUE(fs::exists(mission)) << mission;
  EXPECT_EQ(testing::RunCommand(testing::NookBinary().string() + " validate " + mission.string(), &output), 0)
      << output;
  EXPECT_NE(output.find("valid ("), std::string::npos) << output;
  EXPECT_NE(output.find(" triangles, bounds x "), std::string::npos) << output;
  EXPECT_EQ(output.find("warning"), std::string::npos) << output;
}

}  // namespace
}  // namespace nook
