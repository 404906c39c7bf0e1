#include "core/georeference.h"

#include <gtest/gtest.h>

#include <sstream>

#include "core/error.h"
#include "tests/test_support.h"

namespace nook {
namespace {

TEST(GeoreferenceTest, Utm32NorthMatchesCs2cs) {
  // Ingolstadt: the offset of ../shared/data/ingolstadt_lod3/4018115 in EPSG:32632.
  const Georeference georeference("EPSG:32632", {678050.0, 5403815.0, 0.0});
  const Eigen::Vector3d local(0.123, 0.456, 400.0);
  const GeodeticPoint point = georeference.ToWgs84(local);

  std::string output;
  ASSERT_EQ(testing::RunCommand("echo '678050.123 5403815.456 400' | cs2cs -f %.12f EPSG:32632 EPSG:4979",
                                &output), 0) << output;
  std::istringstream fields(output);
  double latitude, longitude, height;
  fields >> latitude >> longitude >> height;
  EXPECT_NEAR(point.latitude_deg, latitude, 1e-9);
  EXPECT_NEAR(point.longitude_deg, longitude, 1e-9);
  EXPECT_NEAR(point.ellipsoidal_height_m, 400.0, 1e-6);
  EXPECT_NEAR(point.latitude_deg, 48.7619, 1e-3);
  EXPECT_NEAR(point.longitude_deg, 11.4229, 1e-3);
}

TEST(GeoreferenceTest, RoundTripBelowAMillimetre) {
  for (const char* crs : {"EPSG:32632", "EPSG:32650", "EPSG:7415", "EPSG:2056"}) {
    const Eigen::Vector3d offset = std::string(crs) == "EPSG:7415"   ? Eigen::Vector3d(92000, 437000, 0)
                                   : std::string(crs) == "EPSG:2056" ? Eigen::Vector3d(2683000, 1248000, 400)
                                                                     : Eigen::Vector3d(500000, 4000000, 20);
    const Georeference georeference(crs, offset);
    for (const Eigen::Vector3d& local : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(123.4567, -87.25, 55.5),
                                        Eigen::Vector3d(-1500, 2300, 120)}) {
      const Eigen::Vector3d back = georeference.FromWgs84(georeference.ToWgs84(local));
      EXPECT_LT((back - local).norm(), 1e-3) << crs << " " << local.transpose();
    }
  }
}

TEST(GeoreferenceTest, NorthIsUpInUtm) {
  const Georeference georeference("EPSG:32650", {239300, 3380900, 20});
  const GeodeticPoint a = georeference.ToWgs84({0, 0, 0});
  const GeodeticPoint b = georeference.ToWgs84({0, 100, 0});
  EXPECT_GT(b.latitude_deg, a.latitude_deg);
  EXPECT_NEAR((b.latitude_deg - a.latitude_deg) * 111000, 100, 2);
}

TEST(GeoreferenceTest, Egm96FromProjData) {
  const Georeference georeference("EPSG:32632", {678050.0, 5403815.0, 0.0});
  ASSERT_TRUE(georeference.HasEgm96()) << "proj-data's egm96_15.gtx missing";
  const GeodeticPoint point = georeference.ToWgs84({0, 0, 400});
  // The geoid lies ~47-48 m above the WGS84 ellipsoid in Bavaria.
  const double undulation = point.ellipsoidal_height_m - georeference.Egm96Height(point);
  EXPECT_GT(undulation, 44.0);
  EXPECT_LT(undulation, 51.0);
}

TEST(GeoreferenceTest, UnknownCrsIsAnInputError) {
  EXPECT_THROW(Georeference("EPSG:999999", Eigen::Vector3d::Zero()), InputError);
  EXPECT_THROW(Georeference("EPSG:4326", Eigen::Vector3d::Zero()), InputError);  // geographic
}

}  // namespace
}  // namespace nook
