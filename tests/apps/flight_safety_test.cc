// Plans on real models that the other tests do not use (PLATEAU, Delft with terrain, a cluster of
// the Zurich set and all of it, the Demosthenes statue), each checked twice: by `nook check`, the
// independent preflight, and by the rules written here, which call no nook safety code:
// - nothing over the drone faces up: the first surface straight above every waypoint (but the
//   take-off points themselves) is an underside or there is none, so no point is under the
//   terrain or inside a building;
// - every photo keeps the clearance from the mesh;
// - every sortie fits the battery, and flies from a take-off site beside its own photos.
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include "core/file_util.h"
#include "core/mesh_io.h"
#include "core/mission.h"
#include "core/plan.h"
#include "core/ray_caster.h"
#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

struct RealCase {
  std::string name;
  json mission;           // proxy.path relative to ../shared/data
  bool several_sites;     // the scene is spread out: more than one take-off site expected
};

std::ostream& operator<<(std::ostream& out, const RealCase& c) { return out << c.name; }

json Requirements(double gsd_m) { return {{"gsd_m", gsd_m}, {"min_clearance_m", 3.0}}; }

std::vector<RealCase> Cases() {
  std::vector<RealCase> cases;
  cases.push_back({"plateau_auto",
                   {{"proxy", {{"path", "plateau_yokohama_lod2/plateau_53392642_lod2.obj"}}},
                    {"camera", {{"preset", "dji_p4rtk"}}},
                    {"requirements", Requirements(0.01)},
                    {"objects", json::array({{{"type", "auto"}}})},
                    {"flight", {{"battery_minutes", 25}}}},
                   false});
  cases.push_back({"delft_terrain_auto",
                   {{"proxy", {{"path", "delft_3dfier/delft_lod1_with_terrain.obj"},
                               {"offset_m", {84616, 447422, 0}},
                               {"crs", "EPSG:7415"}}},
                    {"camera", {{"preset", "dji_p4rtk"}}},
                    {"requirements", Requirements(0.01)},
                    {"objects", json::array({{{"type", "auto"}, {"region_m", {{150, 100}, {350, 100}, {350, 250}, {150, 250}}}}})},
                    {"flight", {{"battery_minutes", 25}}}},
                   false});
  cases.push_back({"zurich_cluster",
                   {{"proxy", {{"path", "zurich_lod2/zurich_subset_lod2.obj"},
                               {"offset_m", {2678219, 1243078, 0}},
                               {"crs", "EPSG:2056"}}},
                    {"camera", {{"preset", "dji_p4rtk"}}},
                    {"requirements", Requirements(0.005)},
                    {"objects", json::array({{{"type", "auto"}, {"region_m", {{3660, 440}, {3820, 440}, {3820, 530}, {3660, 530}}}}})},
                    {"flight", {{"battery_minutes", 25}}}},
                   false});
  cases.push_back({"zurich_all",
                   {{"proxy", {{"path", "zurich_lod2/zurich_subset_lod2.obj"},
                               {"offset_m", {2678219, 1243078, 0}},
                               {"crs", "EPSG:2056"}}},
                    {"camera", {{"preset", "dji_p4rtk"}}},
                    {"requirements", Requirements(0.015)},
                    {"objects", json::array({{{"type", "auto"}}})},
                    {"flight", {{"battery_minutes", 25}}}},
                   true});
  cases.push_back({"demosthenes",
                   {{"proxy", {{"path", "odedstein_meshes/demosthenes/demosthenes-low-res.obj"}, {"up", "y"}}},
                    {"camera", {{"preset", "dji_p4rtk"}}},
                    {"requirements", {{"gsd_m", 0.001}, {"min_clearance_m", 2.0}}},
                    {"objects", json::array({{{"type", "auto"}}})},
                    {"flight", {{"battery_minutes", 25}}}},
                   false});
  return cases;
}

class RealFlightSafety : public ::testing::TestWithParam<RealCase> {};

TEST_P(RealFlightSafety, PlanPassesTheIndependentChecks) {
  NOOK_REQUIRE_SHARED_DATA();
  const RealCase& c = GetParam();
  const fs::path dir = testing::MakeTempDir("flight_safety_" + c.name);
  json mission = c.mission;
  mission["proxy"]["path"] = (testing::SharedDataDir() / mission["proxy"]["path"].get<std::string>()).string();
  WriteFileAtomically(dir / "mission.json", mission.dump(2));

  std::string output;
  const std::string nook = testing::NookBinary().string();
  ASSERT_EQ(testing::RunCommand(nook + " plan " + (dir / "mission.json").string() + " --out " + (dir / "plan").string() +
                                    " --quiet", &output), 0) << output;
  const fs::path plan_path = dir / "plan" / "plan.json";
  EXPECT_EQ(testing::RunCommand(nook + " check " + plan_path.string(), &output), 0) << output;

  const Plan plan = ReadPlan(plan_path);
  const Mission loaded = LoadMission(dir / "mission.json");
  const Mesh mesh = LoadMesh(loaded.proxy.path, {loaded.proxy.up, loaded.proxy.unit_scale});
  const RayCaster caster(mesh);
  ASSERT_GT(plan.NumViewpoints(), 0);
  ASSERT_TRUE(plan.stats.value("feasible", false)) << plan.stats.dump();

  // Sorties: the battery, and each take-off site beside the photos it serves (the nearest of
  // them within the clearance + 5 m the planner keeps, plus a street's width).
  const json& sorties = plan.stats.at("sorties");
  const double usable_s = 25 * 60 * 0.75;
  std::vector<uint8_t> ground_point(plan.path.size(), 0);
  std::map<std::tuple<double, double, double>, double> nearest_photo_of_site;
  for (const json& sortie : sorties) {
    const int first = sortie.at("first_waypoint"), last = sortie.at("last_waypoint");
    ground_point[first] = ground_point[last] = 1;
    EXPECT_LE(sortie.at("time_s").get<double>(), usable_s) << sortie.dump();
    const Eigen::Vector3d takeoff = plan.path[first].position_m;
    double& nearest = nearest_photo_of_site.try_emplace({takeoff.x(), takeoff.y(), takeoff.z()}, 1e300).first->second;
    for (int i = first; i <= last; ++i) {
      if (plan.path[i].photo) nearest = std::min(nearest, (plan.path[i].position_m - takeoff).head<2>().norm());
    }
  }
  for (const auto& [site, nearest] : nearest_photo_of_site) {
    EXPECT_LT(nearest, 60.0) << "take-off site at " << std::get<0>(site) << ", " << std::get<1>(site);
  }
  if (c.several_sites) {
    EXPECT_GT(plan.stats.at("takeoff_sites").size(), 1u);
  }

  // Nothing over the drone faces up; photos keep the clearance.
  int under = 0, close = 0;
  for (size_t i = 0; i < plan.path.size(); ++i) {
    if (ground_point[i]) continue;
    const Waypoint& w = plan.path[i];
    Ray up;
    up.origin_m = w.position_m;
    up.direction = Eigen::Vector3d::UnitZ();
    const RayHit hit = caster.Intersect(up);
    if (hit.hit && hit.normal.z() > 0.05) {
      ++under;
      ADD_FAILURE() << c.name << ": waypoint " << i << " (" << w.viewpoint << ") at " << w.position_m.transpose()
                    << " has an upward-facing surface " << hit.t << " m above it";
      if (under > 5) break;
    }
    if (w.photo && caster.Nearest(w.position_m).distance_m < loaded.requirements.min_clearance_m - 1e-3) ++close;
  }
  EXPECT_EQ(under, 0);
  EXPECT_EQ(close, 0);
  std::cout << c.name << ": " << plan.NumViewpoints() << " viewpoints, " << sorties.size() << " sorties from "
            << plan.stats.at("takeoff_sites").size() << " site(s), " << plan.path.size() << " waypoints checked\n";
}

INSTANTIATE_TEST_SUITE_P(SharedData, RealFlightSafety, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<RealCase>& info) { return info.param.name; });

// A take-off 450 m from the bundled tower with a 2-minute battery: no sortie can be flown. nook
// plan says so sortie by sortie, keeps plan.json (marked infeasible) for a look, writes no
// flight-controller file, and exits 2; nook check agrees.
TEST(ImpossibleMission, ExitsNonZeroNamingTheSortieAndWritesNoExport) {
  const fs::path asset = testing::AssetsDir() / "tower" / "mission.json";
  if (!fs::exists(asset)) GTEST_SKIP() << "no bundled tower under " << asset;
  json mission = json::parse(ReadFile(asset));
  mission["proxy"]["path"] = (asset.parent_path() / mission["proxy"]["path"].get<std::string>()).string();
  mission["flight"]["takeoff_m"] = {0, -450, 0};
  mission["flight"]["battery_minutes"] = 2;
  const fs::path dir = testing::MakeTempDir("impossible_mission");
  WriteFileAtomically(dir / "mission.json", mission.dump(2));
  std::string output;
  const std::string nook = testing::NookBinary().string();
  EXPECT_EQ(testing::RunCommand(nook + " plan " + (dir / "mission.json").string() + " --out " + (dir / "plan").string() +
                                    " --quiet --no-gap-filling", &output), 2) << output;
  EXPECT_NE(output.find("infeasible: sortie 1 (take-off site 1, strip "), std::string::npos) << output;
  EXPECT_NE(output.find("infeasible: ... and "), std::string::npos) << output;  // 8 shown, the rest counted
  EXPECT_NE(output.find("min of flight with take-off and landing, the battery gives 1.5 min (2.0 min less the 25.0 % "
                        "reserve)"), std::string::npos) << output;
  EXPECT_NE(output.find("no flight-controller file written"), std::string::npos) << output;
  ASSERT_TRUE(fs::exists(dir / "plan" / "plan.json"));
  EXPECT_FALSE(fs::exists(dir / "plan" / "mission.kmz"));
  EXPECT_FALSE(fs::exists(dir / "plan" / "mission_1.kmz"));
  EXPECT_FALSE(fs::exists(dir / "plan" / "litchi.csv"));
  const Plan plan = ReadPlan(dir / "plan" / "plan.json");
  EXPECT_EQ(plan.stats.at("feasible"), false);
  EXPECT_NE(testing::RunCommand(nook + " check " + (dir / "plan" / "plan.json").string(), &output), 0) << output;
  EXPECT_NE(output.find("battery"), std::string::npos) << output;
}

}  // namespace
}  // namespace nook
