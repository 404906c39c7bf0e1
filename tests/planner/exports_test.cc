// Flight-controller exports read back with the tools users have: ogrinfo (GDAL) for path.kml and
// path.geojson, unzip + an XML parser for the DJI KMZ, JSON for mission.plan, and the text formats
// by their field counts; WGS84 coordinates round-trip to the local positions.
#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"
#include "core/georeference.h"
#include "planner/exports.h"
#include "planner/flight_path.h"
#include "tests/planner/path_test_util.h"
#include "tests/planner/planner_test_util.h"

namespace nook {
namespace {

using nlohmann::json;

std::vector<std::string> Split(const std::string& line, char sep) {
  std::vector<std::string> fields;
  std::stringstream stream(line);
  std::string field;
  while (std::getline(stream, field, sep)) fields.push_back(field);
  if (!line.empty() && line.back() == sep) fields.push_back("");
  return fields;
}

std::vector<std::string> Lines(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

int OgrFeatureCount(const std::filesystem::path& file) {
  std::string output;
  EXPECT_EQ(testing::RunCommand("ogrinfo -ro -al -so '" + file.string() + "'", &output), 0) << output;
  int total = 0;
  std::smatch match;
  std::string rest = output;
  const std::regex count("Feature Count: ([0-9]+)");
  while (std::regex_search(rest, match, count)) {
    total += std::stoi(match[1]);
    rest = match.suffix();
  }
  return total;
}

class ExportsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::AddPrism(&mesh_, testing::RegularPolygon(4, 2.0, 45, {60, 60}), 0, 3, true);
    caster_ = std::make_unique<RayCaster>(mesh_);
  }
  // Four strips; with battery_minutes set, several sorties.
  Plan Build(const json& flight, bool crs, Mission* mission) {
    dir_ = testing::MakeTempDir("exports");
    json extra = {{"flight", flight}};
    if (crs) extra["proxy"] = {{"path", "proxy.obj"}, {"crs", "EPSG:32632"}, {"offset_m", {500000, 5300000, 400}}};
    *mission = testing::WriteMission(dir_, mesh_, json::array({{{"type", "auto"}}}), 0.003, extra);
    Plan plan;
    plan.camera = mission->camera;
    for (int s = 0; s < 4; ++s) {
      plan.strips.push_back(testing::MakeStrip("s" + std::to_string(s), {0, 10.0 * s, 10}, {30, 10.0 * s, 10}, 6,
                                               {0, 5, -8}));
    }
    const planner::PathSummary summary = planner::BuildFlightPath(*mission, *caster_, &plan);
    EXPECT_TRUE(summary.ok);
    return plan;
  }
  Mesh mesh_ = testing::EmptyMesh();
  std::unique_ptr<RayCaster> caster_;
  std::filesystem::path dir_;
};

TEST_F(ExportsTest, FilesParseWithTheRightCounts) {
  Mission mission;
  const Plan plan = Build({{"takeoff_m", {-10, 0, 0}}}, true, &mission);
  const auto out = dir_ / "out";
  const planner::ExportSummary summary = planner::WriteFlightExports(plan, mission, out);
  ASSERT_TRUE(summary.georeferenced) << summary.message;
  int photos = 0;
  for (const Waypoint& w : plan.path) photos += w.photo;
  const int airborne = static_cast<int>(plan.path.size()) - 2;  // without the ground points
  ASSERT_EQ(photos, 24);

  // GIS previews: one line (sortie) + one point per photo.
  EXPECT_EQ(OgrFeatureCount(out / "path.geojson"), 1 + photos);
  EXPECT_EQ(OgrFeatureCount(out / "path.kml"), 1 + photos);

  // DJI WPML: two files, well-formed XML, one Placemark per airborne waypoint in each.
  std::string output;
  ASSERT_EQ(testing::RunCommand("unzip -Z1 '" + (out / "mission.kmz").string() + "'", &output), 0) << output;
  EXPECT_NE(output.find("wpmz/template.kml"), std::string::npos);
  EXPECT_NE(output.find("wpmz/waylines.wpml"), std::string::npos);
  for (const char* name : {"wpmz/template.kml", "wpmz/waylines.wpml"}) {
    ASSERT_EQ(testing::RunCommand("unzip -p '" + (out / "mission.kmz").string() + "' " + name +
                                      " | xmllint --noout - && unzip -p '" + (out / "mission.kmz").string() + "' " +
                                      name + " | xmllint --xpath \"count(//*[local-name()='Placemark'])\" -",
                                  &output),
              0)
        << output;
    EXPECT_EQ(std::stoi(output), airborne) << name;
  }

  // QGroundControl plan.
  const json qgc = json::parse(ReadFile(out / "mission.plan"));
  EXPECT_EQ(qgc.at("fileType"), "Plan");
  int nav = 0, gimbal = 0, capture = 0, takeoff = 0, rtl = 0;
  for (const json& item : qgc.at("mission").at("items")) {
    const int command = item.at("command");
    EXPECT_EQ(item.at("params").size(), 7u);
    nav += command == 16, gimbal += command == 1000, capture += command == 2000;
    takeoff += command == 22, rtl += command == 20;
  }
  EXPECT_EQ(nav, airborne);
  EXPECT_EQ(gimbal, photos);
  EXPECT_EQ(capture, photos);
  EXPECT_EQ(takeoff, 1);
  EXPECT_EQ(rtl, 1);

  // QGC WPL 110: 12 tab-separated fields per row.
  const std::vector<std::string> wpl = Lines(out / "mission.waypoints");
  ASSERT_GE(wpl.size(), 2u);
  EXPECT_EQ(wpl[0], "QGC WPL 110");
  for (size_t i = 1; i < wpl.size(); ++i) EXPECT_EQ(Split(wpl[i], '\t').size(), 12u) << wpl[i];
  EXPECT_EQ(wpl.size(), 1u + 1 + 1 + airborne + 2 * photos + 1);  // header, home, takeoff, ..., RTL

  // Litchi: the header of formats.md (8 + 15 x 2 + 8 = 46 names), then one row per waypoint.
  const std::vector<std::string> litchi = Lines(out / "litchi.csv");
  EXPECT_EQ(litchi[0], planner::LitchiHeader());
  EXPECT_EQ(Split(litchi[0], ',').size(), 46u);
  EXPECT_EQ(Split(litchi[0], ',')[8], "actiontype1");
  EXPECT_EQ(Split(litchi[0], ',').back(), "photo_distinterval");
  EXPECT_EQ(static_cast<int>(litchi.size()) - 1, airborne);
  for (size_t i = 1; i < litchi.size(); ++i) EXPECT_EQ(Split(litchi[i], ',').size(), 46u);

  // waypoints.csv: WGS84 back to the local frame within 1 cm. EPSG:32632 is 2D: no ellipsoidal height
  // (empty column), the horizontal position at the waypoint's z.
  const Georeference georeference(mission.proxy.crs, mission.proxy.offset_m);
  const std::vector<std::string> csv = Lines(out / "waypoints.csv");
  ASSERT_EQ(csv.size(), plan.path.size() + 1);
  double worst = 0;
  for (size_t i = 1; i < csv.size(); ++i) {
    const std::vector<std::string> f = Split(csv[i], ',');
    EXPECT_EQ(f[7], "");
    const Eigen::Vector3d& p = plan.path[i - 1].position_m;
    const Eigen::Vector2d back = georeference.HorizontalFromWgs84(std::stod(f[5]), std::stod(f[6]), p.z());
    worst = std::max(worst, (back - p.head<2>()).norm());
  }
  std::cout << "WGS84 round trip: worst " << 1000 * worst << " mm over " << csv.size() - 1 << " waypoints\n";
  EXPECT_LE(worst, 0.01);
}

TEST_F(ExportsTest, OneFilePerSortieWhenSplit) {
  Mission mission;
  const Plan plan = Build({{"takeoff_m", {-10, 0, 0}}, {"max_waypoints", 12}}, true, &mission);
  const auto out = dir_ / "out";
  planner::WriteFlightExports(plan, mission, out);
  const size_t sorties = plan.stats.at("sorties").size();
  ASSERT_GE(sorties, 2u);
  for (size_t k = 1; k <= sorties; ++k) {
    for (const char* ext : {".kmz", ".plan", ".waypoints"}) {
      EXPECT_TRUE(std::filesystem::exists(out / ("mission_" + std::to_string(k) + ext))) << k << ext;
    }
    EXPECT_TRUE(std::filesystem::exists(out / ("litchi_" + std::to_string(k) + ".csv")));
  }
  EXPECT_EQ(OgrFeatureCount(out / "path.geojson"), static_cast<int>(sorties) + 24);
}

TEST_F(ExportsTest, WithoutCrsOnlyTheLocalCsvAndAClearError) {
  Mission mission;
  const Plan plan = Build({{"takeoff_m", {-10, 0, 0}}}, false, &mission);
  const auto out = dir_ / "out";
  const planner::ExportSummary summary = planner::WriteFlightExports(plan, mission, out);
  EXPECT_FALSE(summary.georeferenced);
  EXPECT_NE(summary.message.find("proxy.crs"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(out / "waypoints.csv"));
  EXPECT_FALSE(std::filesystem::exists(out / "mission.kmz"));
  planner::ExportOptions options;
  options.require_georeference = true;
  EXPECT_THROW(planner::WriteFlightExports(plan, mission, dir_ / "out2", options), InputError);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "out2" / "waypoints.csv"));
}

TEST_F(ExportsTest, HeightReferences) {
  Mission mission;
  const Plan plan = Build({{"takeoff_m", {-10, 0, 0}}}, true, &mission);
  // EPSG:32632 is 2D: its Z is no absolute height, so egm96 and ellipsoid are refused, naming the field.
  for (const HeightReference reference : {HeightReference::kEllipsoid, HeightReference::kEgm96}) {
    planner::ExportOptions options;
    options.height_reference = reference;
    try {
      planner::WriteFlightExports(plan, mission, dir_ / "refused", options);
      ADD_FAILURE() << "absolute heights from a 2D CRS were not refused";
    } catch (const InputError& error) {
      EXPECT_NE(std::string(error.what()).find("flight.height_reference = \""), std::string::npos) << error.what();
      EXPECT_NE(std::string(error.what()).find("\"EPSG:32632+5773\""), std::string::npos) << error.what();
    }
  }
  // Declaring Z as EGM96 height (the model's heights are above mean sea level) gives both.
  mission.proxy.crs = "EPSG:32632+5773";
  for (const auto& [reference, name] : {std::pair{HeightReference::kEllipsoid, "ellipsoid"},
                                        std::pair{HeightReference::kEgm96, "egm96"},
                                        std::pair{HeightReference::kRelativeToTakeoff, "relative"}}) {
    planner::ExportOptions options;
    options.height_reference = reference;
    const auto out = dir_ / name;
    planner::WriteFlightExports(plan, mission, out, options);
    const std::vector<std::string> csv = Lines(out / "waypoints.csv");
    const std::vector<std::string> f = Split(csv[2], ',');  // the safe-height point above take-off
    const double ellipsoidal = std::stod(f[7]), height = std::stod(f[8]);
    if (reference == HeightReference::kEllipsoid) {
      EXPECT_NEAR(height, ellipsoidal, 1e-6);
    } else if (reference == HeightReference::kRelativeToTakeoff) {
      EXPECT_NEAR(height, plan.path[1].position_m.z(), 1e-3);
    } else {
      EXPECT_NEAR(height, plan.path[1].position_m.z() + 400, 1e-3);  // Z is EGM96 height
      EXPECT_GT(ellipsoidal - height, 44.0);  // the geoid is ~47-48 m above the ellipsoid here
      EXPECT_LT(ellipsoidal - height, 51.0);
    }
  }
}

}  // namespace
}  // namespace nook
