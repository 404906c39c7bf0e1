// The mission's "ortho" section: defaults, overrides, and errors that name the JSON path.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/mission.h"
#include "ortho/ortho.h"
#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

class OrthoOptionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("ortho_options");
    std::ofstream(dir_ / "tower.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  }
  Mission WithOrtho(const json& ortho) const {
    json mission = json::parse(R"({
      "proxy": {"path": "tower.obj", "offset_m": [500000, 4000000, 0], "crs": "EPSG:32650"},
      "camera": {"preset": "dji_p4rtk"}, "requirements": {"gsd_m": 0.005}, "objects": [{"type": "auto"}]})");
    if (!ortho.is_null()) mission["ortho"] = ortho;
    return ParseMission(mission, dir_ / "mission.json");
  }
  std::string ErrorOf(const json& ortho) const {
    try {
      ReadOrthoOptions(WithOrtho(ortho));
    } catch (const InputError& error) {
      return error.what();
    }
    ADD_FAILURE() << "accepted " << ortho.dump();
    return "";
  }
  fs::path dir_;
};

TEST_F(OrthoOptionsTest, DefaultsTakeTheMissionGsd) {
  const OrthoOptions options = ReadOrthoOptions(WithOrtho(nullptr));
  EXPECT_DOUBLE_EQ(options.gsd_m, 0.005);
  EXPECT_EQ(options.view.kind, OrthoViewKind::kDom);
  EXPECT_EQ(options.dodge.method, DodgeMethod::kNone);
  EXPECT_EQ(options.tile_px, 1024);
}

TEST_F(OrthoOptionsTest, ReadsTheSection) {
  const OrthoOptions options = ReadOrthoOptions(WithOrtho(json::parse(R"({
      "view": "facade:270", "gsd_m": 0.02, "tile_px": 1024, "format": "jpg", "compression": "jpeg",
      "overviews": true, "grid_m": 0.5, "scale_bar": true, "extent_m": [0, 0, 10, 5],
      "facade": {"margin_m": 0.5, "max_planes": 3},
      "dodge": {"method": "mask", "mask_sigma_px": 250, "balance": false}})")));
  EXPECT_EQ(options.view.kind, OrthoViewKind::kFacade);
  EXPECT_DOUBLE_EQ(options.view.azimuth_deg, 270);
  EXPECT_DOUBLE_EQ(options.gsd_m, 0.02);
  EXPECT_EQ(options.tiff.compression, TiffCompression::kJpeg);
  EXPECT_TRUE(options.overviews);
  ASSERT_TRUE(options.extent.has_value());
  EXPECT_DOUBLE_EQ(options.extent->u1, 10);
  EXPECT_EQ(options.facades.max_planes, 3);
  EXPECT_EQ(options.dodge.method, DodgeMethod::kMask);
  EXPECT_DOUBLE_EQ(options.dodge.mask_sigma_px, 250);
  EXPECT_FALSE(options.dodge.balance);
  EXPECT_FALSE(options.dodge.grey);
  const OrthoOptions grey = ReadOrthoOptions(WithOrtho(json::parse(R"({
      "dodge": {"method": "wallis", "grey": true, "grey_sigma_px": 3, "brightness": 0.5, "max_gain": 1.1}})")));
  EXPECT_TRUE(grey.dodge.grey);
  EXPECT_DOUBLE_EQ(grey.dodge.grey_sigma_px, 3);
  EXPECT_EQ(grey.dodge.HaloPx(), 6);
  EXPECT_DOUBLE_EQ(grey.dodge.brightness, 0.5);
  EXPECT_DOUBLE_EQ(grey.dodge.max_gain, 1.1);
  EXPECT_DOUBLE_EQ(grey.dodge.contrast, 0.6);  // the default
}

TEST_F(OrthoOptionsTest, ErrorsNameTheField) {
  EXPECT_NE(ErrorOf(json::parse(R"({"dodge": {"contrast": 1.5}})")).find("ortho.dodge.contrast"), std::string::npos);
  EXPECT_NE(ErrorOf(json::parse(R"({"dodge": {"method": "gauss"}})")).find("ortho.dodge.method"), std::string::npos);
  EXPECT_NE(ErrorOf(json::parse(R"({"dodge": {"grey_sigma_px": 50}})")).find("ortho.dodge.grey_sigma_px"),
            std::string::npos);
  EXPECT_NE(ErrorOf(json::parse(R"({"veiw": "dom"})")).find("view"), std::string::npos);
  EXPECT_NE(ErrorOf(json::parse(R"({"view": "top"})")).find("ortho.view"), std::string::npos);
  EXPECT_NE(ErrorOf(json::parse(R"({"gsd_m": -1})")).find("ortho.gsd_m"), std::string::npos);
  EXPECT_NE(ErrorOf(json::parse(R"({"extent_m": [0, 0, -1, 5]})")).find("ortho.extent_m"), std::string::npos);
  OrthoOptions options;
  options.gsd_m = 0.01;
  EXPECT_THROW(options.Validate(), InputError);  // no --out
  options.out_dir = dir_;
  options.tile_px = 8;
  EXPECT_THROW(options.Validate(), InputError);
}

}  // namespace
}  // namespace nook
