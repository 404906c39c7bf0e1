// Take-off sites without named ones (planner/takeoff_sites.h): strips close to one another share
// a site, but a district whose buildings all stand within the gap of the next is split into
// tiles of max_site_extent_m, each with its own site beside its photos.
#include "planner/takeoff_sites.h"

#include <gtest/gtest.h>

#include "core/ground_model.h"
#include "tests/planner/planner_test_util.h"

namespace nook {
namespace {

TEST(TakeoffSites, ADistrictIsSplitIntoTilesOfAtMostTheSiteExtent) {
  Mesh mesh = testing::EmptyMesh();
  testing::AddQuad(&mesh, {-50, -50, 0}, {1250, -50, 0}, {1250, 150, 0}, {-50, 150, 0});  // the ground
  const RayCaster caster(mesh);
  const GroundModel ground(mesh);
  const Mission mission = testing::WriteMission(testing::MakeTempDir("takeoff_tiles"), mesh,
                                                nlohmann::json::array({{{"type", "auto"}}}), 0.01);
  // A strip every 20 m along 1200 m: single linkage joins them all.
  std::vector<Strip> strips;
  for (int k = 0; k < 60; ++k) {
    Strip strip;
    strip.id = "s" + std::to_string(k);
    for (double dx : {0.0, 5.0}) {
      Viewpoint v;
      v.position_m = Eigen::Vector3d(20.0 * k + dx, 50, 20);
      v.target_m = v.position_m - Eigen::Vector3d(0, 0, 20);
      strip.viewpoints.push_back(v);
    }
    strips.push_back(strip);
  }
  planner::TakeoffSiteOptions options;
  const std::vector<planner::TakeoffSite> sites = planner::ChooseTakeoffSites(mission, caster, ground, strips, options);
  EXPECT_EQ(sites.size(), 4u);  // 1185 m of strips in 300 m tiles
  size_t flown = 0;
  for (const planner::TakeoffSite& site : sites) {
    double lo = 1e9, hi = -1e9;
    for (int s : site.strips) {
      lo = std::min(lo, strips[s].viewpoints.front().position_m.x());
      hi = std::max(hi, strips[s].viewpoints.back().position_m.x());
      // The site stands beside the photos it serves.
    }
    EXPECT_LE(hi - lo, options.max_site_extent_m);
    EXPECT_GE(site.position_m.x(), lo - 60);
    EXPECT_LE(site.position_m.x(), hi + 60);
    flown += site.strips.size();
  }
  EXPECT_EQ(flown, strips.size());
  // Wider tiles: one site.
  options.max_site_extent_m = 2000;
  EXPECT_EQ(planner::ChooseTakeoffSites(mission, caster, ground, strips, options).size(), 1u);
}

}  // namespace
}  // namespace nook
