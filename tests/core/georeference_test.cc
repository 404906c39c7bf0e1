#include "core/georeference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>

#include "core/error.h"
#include "tests/test_support.h"

namespace nook {
namespace {

constexpr double kPi = 3.14159265358979323846;

// cs2cs's answer for one point: (latitude, longitude, height) for a geographic target.
Eigen::Vector3d Cs2cs(const std::string& source, const std::string& target, const Eigen::Vector3d& point) {
  std::ostringstream command;
  command.precision(17);
  command << "echo '" << point.x() << ' ' << point.y() << ' ' << point.z() << "' | cs2cs -d 10 '" << source << "' '"
          << target << "'";
  std::string output;
  EXPECT_EQ(testing::RunCommand(command.str(), &output), 0) << output;
  std::istringstream fields(output);
  Eigen::Vector3d result = Eigen::Vector3d::Constant(std::nan(""));
  fields >> result.x() >> result.y() >> result.z();
  return result;
}

// Horizontal distance in metres between two latitude/longitude pairs a few metres apart.
double HorizontalDistance_m(double latitude1_deg, double longitude1_deg, double latitude2_deg, double longitude2_deg) {
  constexpr double kMetresPerDegree = 111320.0;
  const double north = (latitude1_deg - latitude2_deg) * kMetresPerDegree;
  const double east = (longitude1_deg - longitude2_deg) * kMetresPerDegree * std::cos(latitude1_deg * kPi / 180);
  return std::hypot(north, east);
}

Eigen::Vector3d Offset(const std::filesystem::path& offset_json) {
  std::ifstream in(offset_json);
  const nlohmann::json j = nlohmann::json::parse(in);
  const auto& o = j.at("offset_xyz");
  return {o[0].get<double>(), o[1].get<double>(), o[2].get<double>()};
}

std::string CommandOutput(const std::string& command) {
  std::string output;
  EXPECT_EQ(testing::RunCommand(command, &output), 0) << output;
  return output;
}

void ExpectInputError(const std::function<void()>& call, const std::string& expected) {
  try {
    call();
    ADD_FAILURE() << "no InputError, expected one containing: " << expected;
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find(expected), std::string::npos) << error.what();
    EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos) << "not one line: " << error.what();
  }
}

const std::vector<Eigen::Vector3d> kLocalPoints = {
    {0, 0, 0}, {123.4567, -87.25, 55.5}, {-400, 300, 120}, {250, 410, 30}};

// Every point within 1 cm of cs2cs from `cs2cs_source` (the same CRS, or the horizontal part of a
// compound one) to EPSG:4326; prints the worst difference.
void ExpectHorizontalMatchesCs2cs(const std::string& crs, const std::string& cs2cs_source, const Eigen::Vector3d& offset) {
  const Georeference georeference(crs, offset);
  double worst_m = 0;
  for (const Eigen::Vector3d& local : kLocalPoints) {
    const GeodeticPoint point = georeference.ToWgs84(local);
    const Eigen::Vector3d expected = Cs2cs(cs2cs_source, "EPSG:4326", local + offset);
    const double d = HorizontalDistance_m(point.latitude_deg, point.longitude_deg, expected.x(), expected.y());
    worst_m = std::max(worst_m, d);
    EXPECT_LT(d, 0.01) << crs << " at " << local.transpose();
  }
  const bool wkt = crs.find('[') != std::string::npos;
  std::cout << (wkt ? "WKT" : crs) << ": worst horizontal difference to cs2cs " << (wkt ? "WKT" : cs2cs_source) << " "
            << worst_m * 1000 << " mm\n";
}

TEST(GeoreferenceTest, Utm32NorthMatchesCs2cs) {
  // Ingolstadt: the offset of ../shared/data/ingolstadt_lod3/4018115 in EPSG:32632.
  const Georeference georeference("EPSG:32632", {678050.0, 5403815.0, 0.0});
  const GeodeticPoint point = georeference.ToWgs84({0.123, 0.456, 400.0});
  const Eigen::Vector3d expected = Cs2cs("EPSG:32632", "EPSG:4326", {678050.123, 5403815.456, 400});
  EXPECT_NEAR(point.latitude_deg, expected.x(), 1e-9);
  EXPECT_NEAR(point.longitude_deg, expected.y(), 1e-9);
  EXPECT_NEAR(point.latitude_deg, 48.7619, 1e-3);
  EXPECT_NEAR(point.longitude_deg, 11.4229, 1e-3);
  EXPECT_TRUE(std::isnan(point.ellipsoidal_height_m));  // a 2D CRS: no absolute height, no guess
}

TEST(GeoreferenceTest, RealModelsMatchCs2csToACentimetre) {
  NOOK_REQUIRE_SHARED_DATA();
  const std::filesystem::path data = testing::SharedDataDir();
  ExpectHorizontalMatchesCs2cs("EPSG:32632", "EPSG:32632", Offset(data / "ingolstadt_lod3/4018115/4018115.offset.json"));
  ExpectHorizontalMatchesCs2cs("EPSG:32632", "EPSG:32632", Offset(data / "ingolstadt_lod3/4018267/4018267.offset.json"));
  // RD New + NAP: the horizontal position is that of RD New, exact although the NAP grid is missing
  // (the ballpark EPSG:7415 -> EPSG:4979 of proj_create_crs_to_crs was 110 m off).
  for (const char* offset_json : {"rotterdam_textured/specs_twobuildings/two-buildings-textures/twobuildings_t.offset.json",
                                  "rotterdam_delfshaven_lod2/delfshaven_lod2.offset.json",
                                  "delft_3dfier/delft_lod1_with_terrain.offset.json"}) {
    ExpectHorizontalMatchesCs2cs("EPSG:7415", "EPSG:28992", Offset(data / offset_json));
  }
  const Eigen::Vector3d zurich = Offset(data / "zurich_lod2/zurich_subset_lod2.offset.json") + Eigen::Vector3d(0, 0, 410);
  ExpectHorizontalMatchesCs2cs("EPSG:2056", "EPSG:2056", zurich);
  ExpectHorizontalMatchesCs2cs("EPSG:2056+5728", "EPSG:2056", zurich);
  ExpectHorizontalMatchesCs2cs("EPSG:2056+5773", "EPSG:2056", zurich);

  // odm_tuniu_dji: the CRS its DSM declares, at the DSM's origin.
  std::string epsg = CommandOutput("gdalsrsinfo -o epsg '" + (data / "odm_tuniu_dji/odm_dem/dsm.tif").string() + "'");
  epsg.erase(0, epsg.find_first_not_of(" \n"));
  epsg.erase(epsg.find_last_not_of(" \n") + 1);
  ASSERT_EQ(epsg, "EPSG:32651");
  ExpectHorizontalMatchesCs2cs(epsg, epsg, {292530.0, 2731245.0, 20});

  // ngi_aerial_dem: a custom transverse Mercator, given as its WKT, at the DEM's centre.
  const std::string wkt = CommandOutput("gdalsrsinfo -o wkt '" + (data / "ngi_aerial_dem/dem.tif").string() + "'");
  ASSERT_NE(wkt.find("Transverse Mercator"), std::string::npos) << wkt;
  ExpectHorizontalMatchesCs2cs(wkt, wkt, {-56530.0, -3729596.0, 300});
}

TEST(GeoreferenceTest, CompoundCrsWithEgm96HeightsMatchCs2cs) {
  for (const auto& [crs, offset] : {std::pair<std::string, Eigen::Vector3d>{"EPSG:32632+5773", {678050, 5403815, 370}},
                                    std::pair<std::string, Eigen::Vector3d>{"EPSG:2056+5773", {2678219, 1243078, 410}}}) {
    const Georeference georeference(crs, offset);
    ASSERT_TRUE(georeference.HasHeight(AbsoluteHeight::kEllipsoid)) << georeference.Report().dump();
    ASSERT_TRUE(georeference.HasHeight(AbsoluteHeight::kEgm96)) << georeference.Report().dump();
    for (const Eigen::Vector3d& local : kLocalPoints) {
      const Eigen::Vector3d ellipsoidal = Cs2cs(crs, "EPSG:4979", local + offset);
      const Eigen::Vector3d egm96 = Cs2cs(crs, "EPSG:4326+5773", local + offset);
      const GeodeticPoint point = georeference.ToWgs84(local);
      EXPECT_LT(HorizontalDistance_m(point.latitude_deg, point.longitude_deg, ellipsoidal.x(), ellipsoidal.y()), 0.01);
      EXPECT_NEAR(point.ellipsoidal_height_m, ellipsoidal.z(), 0.01) << crs;
      EXPECT_NEAR(georeference.EllipsoidalHeight(local), ellipsoidal.z(), 0.01) << crs;
      EXPECT_NEAR(georeference.Egm96Height(local), egm96.z(), 0.01) << crs;
      // Z is declared EGM96 height: the EGM96 height is Z itself; the geoid is ~47-48 m above the
      // ellipsoid in Bavaria and Zurich.
      EXPECT_NEAR(georeference.Egm96Height(local), local.z() + offset.z(), 1e-6);
      EXPECT_GT(point.ellipsoidal_height_m - (local.z() + offset.z()), 44.0);
      EXPECT_LT(point.ellipsoidal_height_m - (local.z() + offset.z()), 51.0);
      EXPECT_LT((georeference.FromWgs84(point) - local).norm(), 1e-3) << crs << " " << local.transpose();
    }
    const nlohmann::json report = georeference.Report();
    EXPECT_TRUE(report.at("vertical").at("available").get<bool>());
    EXPECT_TRUE(report.at("vertical").at("egm96").at("available").get<bool>());
    EXPECT_TRUE(report.at("vertical").at("problem").is_null());
    EXPECT_NE(report.at("vertical").at("operation").get<std::string>().find("EGM96"), std::string::npos);
  }
}

TEST(GeoreferenceTest, EcefPointsMatchCs2cs) {
  // The Cesium 3D Tiles sample's building origin and points 100 m off it (issue #17).
  const Eigen::Vector3d origin_ecef(1215011.9317263428, -4736309.3434217675, 4081602.0044800863);
  const GeodeticPoint origin = GeodeticFromEcef(origin_ecef);
  const Eigen::Vector3d expected = Cs2cs("EPSG:4978", "EPSG:4979", origin_ecef);
  EXPECT_NEAR(origin.latitude_deg, expected.x(), 1e-9);
  EXPECT_NEAR(origin.longitude_deg, expected.y(), 1e-9);
  EXPECT_NEAR(origin.ellipsoidal_height_m, 0.0, 1e-3);
  EXPECT_EQ(UtmCrs(origin.latitude_deg, origin.longitude_deg), "EPSG:32618");
  for (const char* crs : {"EPSG:32618", "EPSG:32618+5773"}) {
    const Eigen::Vector3d offset(447784, 4432657, 0);
    const Georeference georeference(crs, offset);
    for (const Eigen::Vector3d& step : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(100, 0, 0), Eigen::Vector3d(0, 100, 30)}) {
      const Eigen::Vector3d ecef = origin_ecef + step;
      const Eigen::Vector3d projected = Cs2cs("EPSG:4978", crs, ecef);
      EXPECT_LT((georeference.FromEcef(ecef) + offset - projected).norm(), 1e-3) << crs << " " << step.transpose();
    }
  }
  // Without a vertical datum z is the ellipsoidal height: 0 at the origin, not the EGM96 height (-33 m there).
  EXPECT_NEAR(Georeference("EPSG:32618", {447784, 4432657, 0}).FromEcef(origin_ecef).z(), 0.0, 1e-3);
  EXPECT_GT(Georeference("EPSG:32618+5773", {447784, 4432657, 0}).FromEcef(origin_ecef).z(), 30.0);
}

TEST(GeoreferenceTest, UtmZones) {
  EXPECT_EQ(UtmCrs(45, 9), "EPSG:32632");
  EXPECT_EQ(UtmCrs(45, 12), "EPSG:32633");  // a zone's western edge belongs to it
  EXPECT_EQ(UtmCrs(-33.86, 151.21), "EPSG:32756");
  EXPECT_EQ(UtmCrs(60.4, 5.3), "EPSG:32631");  // Bergen: the plain zone, not Norway's 32V
  EXPECT_EQ(UtmCrs(0, -180), "EPSG:32601");
  EXPECT_EQ(UtmCrs(0, 180), "EPSG:32660");
  EXPECT_EQ(UtmCrs(10, 190), "EPSG:32602");  // longitudes wrap
  EXPECT_THROW(UtmCrs(85, 0), InputError);
  EXPECT_THROW(UtmCrs(-81, 0), InputError);
  // The x, y of a position in a CRS, for a frame's offset: those of a Georeference placed there.
  const Eigen::Vector2d xy = CrsHorizontalFromWgs84("EPSG:32632", 45, 9);
  EXPECT_NEAR(xy.x(), 500000, 1e-3);
  EXPECT_NEAR(xy.y(), 4982950.4002, 1e-3);
  EXPECT_THROW(CrsHorizontalFromWgs84("EPSG:99999999", 45, 9), InputError);
}

TEST(GeoreferenceTest, ReportStatesAccuracyAndMissingGrids) {
  const nlohmann::json utm = Georeference("EPSG:32632", {678050, 5403815, 0}).Report();
  EXPECT_EQ(utm.at("crs"), "EPSG:32632");
  EXPECT_EQ(utm.at("horizontal_accuracy_m").get<double>(), 0.0);  // a projection: exact
  EXPECT_FALSE(utm.at("vertical").at("available").get<bool>());
  EXPECT_TRUE(utm.at("vertical").at("crs").is_null());

  const nlohmann::json rd = Georeference("EPSG:7415", {92526, 436628, 0}).Report();
  EXPECT_NE(rd.at("horizontal_crs").get<std::string>().find("EPSG:28992"), std::string::npos);
  EXPECT_NE(rd.at("horizontal_operation").get<std::string>().find("Amersfoort to WGS 84"), std::string::npos);
  EXPECT_EQ(rd.at("horizontal_accuracy_m").get<double>(), 1.0);  // EPSG's stated accuracy of the Helmert
  EXPECT_NE(rd.at("vertical").at("crs").get<std::string>().find("NAP"), std::string::npos);
  EXPECT_FALSE(rd.at("vertical").at("available").get<bool>());
  EXPECT_TRUE(rd.at("vertical").at("accuracy_m").is_null());
  EXPECT_NE(rd.at("vertical").at("problem").get<std::string>().find("nl_nsgi_nlgeo2018"), std::string::npos);

  const nlohmann::json swiss = Georeference("EPSG:2056+5728", {2678219, 1243078, 410}).Report();
  EXPECT_NE(swiss.at("vertical").at("problem").get<std::string>().find("chgeo2004"), std::string::npos);
}

TEST(GeoreferenceTest, AbsoluteHeightsRefusedWithAOneLineReason) {
  const Georeference swiss("EPSG:2056", {2678219, 1243078, 410});
  EXPECT_TRUE(swiss.HasHeight(AbsoluteHeight::kNone));
  EXPECT_FALSE(swiss.HasHeight(AbsoluteHeight::kEgm96));
  EXPECT_FALSE(swiss.HasHeight(AbsoluteHeight::kEllipsoid));
  ExpectInputError([&] { swiss.RequireHeight(AbsoluteHeight::kEgm96); },
                   "flight.height_reference = \"egm96\": proxy.crs EPSG:2056 has no vertical datum, so absolute heights "
                   "are unknown; use a compound CRS such as \"EPSG:2056+5773\"");
  ExpectInputError([&] { swiss.Egm96Height({0, 0, 0}); }, "flight.height_reference = \"egm96\": proxy.crs EPSG:2056");
  ExpectInputError([&] { swiss.EllipsoidalHeight({0, 0, 0}); },
                   "flight.height_reference = \"ellipsoid\": proxy.crs EPSG:2056 has no vertical datum");
  ExpectInputError([&] { swiss.FromWgs84({47.3, 8.5, 500}); }, "flight.height_reference = \"ellipsoid\"");
  // Relative heights still work: the horizontal round trip is exact.
  for (const Eigen::Vector3d& local : kLocalPoints) {
    const GeodeticPoint point = swiss.ToWgs84(local);
    const Eigen::Vector2d back = swiss.HorizontalFromWgs84(point.latitude_deg, point.longitude_deg, local.z());
    EXPECT_LT((back - local.head<2>()).norm(), 1e-3) << local.transpose();
  }

  const Georeference rd("EPSG:7415", {92526, 436628, 0});
  ExpectInputError([&] { rd.RequireHeight(AbsoluteHeight::kEgm96); },
                   "flight.height_reference = \"egm96\": proxy.crs EPSG:7415: converting its heights");
  ExpectInputError([&] { rd.RequireHeight(AbsoluteHeight::kEgm96); }, "nl_nsgi_nlgeo2018.tif");
  ExpectInputError([&] { rd.RequireHeight(AbsoluteHeight::kEllipsoid); }, "nl_nsgi_nlgeo2018.tif");
  EXPECT_TRUE(std::isnan(rd.ToWgs84({0, 0, 10}).ellipsoidal_height_m));
}

TEST(GeoreferenceTest, UnusableCrsIsAnInputErrorNamingProxyCrs) {
  ExpectInputError([] { Georeference("EPSG:999999", Eigen::Vector3d::Zero()); }, "proxy.crs: unknown CRS EPSG:999999");
  ExpectInputError([] { Georeference("foo", Eigen::Vector3d::Zero()); }, "proxy.crs: unknown CRS foo");
  ExpectInputError([] { Georeference("EPSG:4326", Eigen::Vector3d::Zero()); },
                   "proxy.crs: EPSG:4326 is geographic (degrees); the proxy frame needs a projected CRS in metres");
  ExpectInputError([] { Georeference("EPSG:4979", Eigen::Vector3d::Zero()); }, "is geographic");
  ExpectInputError([] { Georeference("EPSG:4978", Eigen::Vector3d::Zero()); }, "is geocentric");
  ExpectInputError([] { Georeference("EPSG:2263", {980000, 200000, 0}); }, "is not in metres");  // US feet
  ExpectInputError([] { Georeference("", Eigen::Vector3d::Zero()); }, "proxy.crs: empty");

  ExpectInputError([] { CheckGeoreference("EPSG:4326", Eigen::Vector3d::Zero(), AbsoluteHeight::kNone); }, "proxy.crs");
  ExpectInputError([] { CheckGeoreference("EPSG:2056", {2678219, 1243078, 0}, AbsoluteHeight::kEllipsoid); },
                   "flight.height_reference = \"ellipsoid\"");
  EXPECT_NO_THROW(CheckGeoreference("EPSG:2056", {2678219, 1243078, 0}, AbsoluteHeight::kNone));
  EXPECT_NO_THROW(CheckGeoreference("EPSG:2056+5773", {2678219, 1243078, 0}, AbsoluteHeight::kEgm96));
}

// The true position of a point of a local east-north-up frame tangent to the WGS84 ellipsoid at
// (latitude0, longitude0, 0), in closed form: ENU -> ECEF -> geodetic (Bowring iterations).
GeodeticPoint TangentPlaneTruth(double latitude0_deg, double longitude0_deg, const Eigen::Vector3d& enu) {
  constexpr double a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f);
  const double lat0 = latitude0_deg * kPi / 180, lon0 = longitude0_deg * kPi / 180;
  const double n0 = a / std::sqrt(1 - e2 * std::sin(lat0) * std::sin(lat0));
  const Eigen::Vector3d origin(n0 * std::cos(lat0) * std::cos(lon0), n0 * std::cos(lat0) * std::sin(lon0),
                               n0 * (1 - e2) * std::sin(lat0));
  const Eigen::Vector3d east(-std::sin(lon0), std::cos(lon0), 0);
  const Eigen::Vector3d north(-std::sin(lat0) * std::cos(lon0), -std::sin(lat0) * std::sin(lon0), std::cos(lat0));
  const Eigen::Vector3d up(std::cos(lat0) * std::cos(lon0), std::cos(lat0) * std::sin(lon0), std::sin(lat0));
  const Eigen::Vector3d x = origin + enu.x() * east + enu.y() * north + enu.z() * up;
  const double p = std::hypot(x.x(), x.y());
  double lat = std::atan2(x.z(), p * (1 - e2)), h = 0;
  for (int i = 0; i < 10; ++i) {
    const double n = a / std::sqrt(1 - e2 * std::sin(lat) * std::sin(lat));
    h = p / std::cos(lat) - n;
    lat = std::atan2(x.z(), p * (1 - e2 * n / (n + h)));
  }
  return {lat * 180 / kPi, std::atan2(x.y(), x.x()) * 180 / kPi, h};
}

std::string Degrees(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

// The CRS docs/flight_path.md advises for a local ENU frame whose up is ellipsoidal: EPSG method 9837.
std::string TopocentricWkt(double latitude_deg, double longitude_deg) {
  return "PROJCRS[\"local ENU\",BASEGEOGCRS[\"WGS 84\",DATUM[\"World Geodetic System 1984\",ELLIPSOID[\"WGS 84\","
         "6378137,298.257223563]],UNIT[\"degree\",0.0174532925199433]],CONVERSION[\"topocentric\",METHOD["
         "\"Geographic/topocentric conversions\",ID[\"EPSG\",9837]],PARAMETER[\"Latitude of topocentric origin\"," +
         Degrees(latitude_deg) + ",ANGLEUNIT[\"degree\",0.0174532925199433],ID[\"EPSG\",8834]],PARAMETER[\"Longitude of "
         "topocentric origin\"," + Degrees(longitude_deg) + ",ANGLEUNIT[\"degree\",0.0174532925199433],ID[\"EPSG\",8835]],"
         "PARAMETER[\"Ellipsoidal height of topocentric origin\",0,LENGTHUNIT[\"metre\",1],ID[\"EPSG\",8836]]],"
         "CS[Cartesian,3],AXIS[\"topocentric East (U)\",east,ORDER[1],LENGTHUNIT[\"metre\",1]],AXIS[\"topocentric "
         "North (V)\",north,ORDER[2],LENGTHUNIT[\"metre\",1]],AXIS[\"topocentric height (W)\",up,ORDER[3],"
         "LENGTHUNIT[\"metre\",1]]]";
}

// The CRS docs/flight_path.md advises for a tangent-plane frame whose heights are orthometric
// (PLATEAU): orthographic projection at the origin + the vertical CRS of the heights.
std::string OrthographicPlusHeightWkt(double latitude_deg, double longitude_deg) {
  return "COMPOUNDCRS[\"local tangent plane + JGD2011 height\",PROJCRS[\"local tangent plane\",BASEGEOGCRS[\"WGS 84\","
         "DATUM[\"World Geodetic System 1984\",ELLIPSOID[\"WGS 84\",6378137,298.257223563]],UNIT[\"degree\","
         "0.0174532925199433]],CONVERSION[\"orthographic\",METHOD[\"Orthographic\",ID[\"EPSG\",9840]],PARAMETER["
         "\"Latitude of natural origin\"," + Degrees(latitude_deg) + ",ANGLEUNIT[\"degree\",0.0174532925199433],ID["
         "\"EPSG\",8801]],PARAMETER[\"Longitude of natural origin\"," + Degrees(longitude_deg) + ",ANGLEUNIT[\"degree\","
         "0.0174532925199433],ID[\"EPSG\",8802]],PARAMETER[\"False easting\",0,LENGTHUNIT[\"metre\",1],ID[\"EPSG\","
         "8806]],PARAMETER[\"False northing\",0,LENGTHUNIT[\"metre\",1],ID[\"EPSG\",8807]]],CS[Cartesian,2],AXIS["
         "\"easting (E)\",east,ORDER[1],LENGTHUNIT[\"metre\",1]],AXIS[\"northing (N)\",north,ORDER[2],LENGTHUNIT["
         "\"metre\",1]]],VERTCRS[\"JGD2011 (vertical) height\",VDATUM[\"Japanese Standard Levelling Datum 2011\"],"
         "CS[vertical,1],AXIS[\"gravity-related height (H)\",up,LENGTHUNIT[\"metre\",1]],ID[\"EPSG\",6695]]]";
}

TEST(GeoreferenceTest, PlateauLocalTangentFrame) {
  NOOK_REQUIRE_SHARED_DATA();
  std::ifstream in(testing::SharedDataDir() / "plateau_yokohama_lod2/plateau_53392642_lod2.offset.json");
  const nlohmann::json offset = nlohmann::json::parse(in);
  const double latitude0 = offset.at("origin_lat_lon_h")[0], longitude0 = offset.at("origin_lat_lon_h")[1];
  ASSERT_NEAR(latitude0, 35.5398, 1e-3);

  // Topocentric (EPSG:9837): exact, heights included.
  const Georeference topocentric(TopocentricWkt(latitude0, longitude0), Eigen::Vector3d::Zero());
  EXPECT_EQ(topocentric.Report().at("horizontal_accuracy_m").get<double>(), 0.0);
  // Orthographic + JGD2011 height: horizontal within 1 cm of the tangent plane within 500 m and 120 m
  // up (the error is ~ height x distance / earth radius); absolute heights refused.
  const Georeference orthographic(OrthographicPlusHeightWkt(latitude0, longitude0), Eigen::Vector3d::Zero());
  double worst_topocentric_m = 0, worst_orthographic_m = 0, worst_height_m = 0;
  for (double east : {-500.0, -120.0, 0.0, 350.0}) {
    for (double north : {-350.0, 0.0, 280.0}) {
      for (double up : {0.0, 60.0, 120.0}) {
        if (std::hypot(east, north) > 500) continue;
        const Eigen::Vector3d enu(east, north, up);
        const GeodeticPoint truth = TangentPlaneTruth(latitude0, longitude0, enu);
        const GeodeticPoint a = topocentric.ToWgs84(enu);
        const GeodeticPoint b = orthographic.ToWgs84(enu);
        worst_topocentric_m = std::max(worst_topocentric_m, HorizontalDistance_m(a.latitude_deg, a.longitude_deg,
                                                                                 truth.latitude_deg, truth.longitude_deg));
        worst_height_m = std::max(worst_height_m, std::abs(a.ellipsoidal_height_m - truth.ellipsoidal_height_m));
        worst_orthographic_m = std::max(worst_orthographic_m, HorizontalDistance_m(b.latitude_deg, b.longitude_deg,
                                                                                   truth.latitude_deg, truth.longitude_deg));
        EXPECT_LT((topocentric.FromWgs84(a) - enu).norm(), 1e-3);
      }
    }
  }
  std::cout << "PLATEAU tangent plane: topocentric " << worst_topocentric_m * 1000 << " mm (height "
            << worst_height_m * 1000 << " mm), orthographic " << worst_orthographic_m * 1000 << " mm\n";
  EXPECT_LT(worst_topocentric_m, 1e-3);
  EXPECT_LT(worst_height_m, 1e-3);
  EXPECT_LT(worst_orthographic_m, 0.01);
  EXPECT_TRUE(topocentric.HasHeight(AbsoluteHeight::kEllipsoid));
  ExpectInputError([&] { orthographic.RequireHeight(AbsoluteHeight::kEgm96); }, "JGD2011 (vertical) height");
}

TEST(GeoreferenceTest, RoundTripBelowAMillimetre) {
  for (const auto& [crs, offset] : {std::pair<std::string, Eigen::Vector3d>{"EPSG:32632", {500000, 4000000, 20}},
                                    std::pair<std::string, Eigen::Vector3d>{"EPSG:32650", {500000, 4000000, 20}},
                                    std::pair<std::string, Eigen::Vector3d>{"EPSG:7415", {92000, 437000, 0}},
                                    std::pair<std::string, Eigen::Vector3d>{"EPSG:2056", {2683000, 1248000, 400}},
                                    std::pair<std::string, Eigen::Vector3d>{"EPSG:2056+5773", {2683000, 1248000, 400}}}) {
    const Georeference georeference(crs, offset);
    for (const Eigen::Vector3d& local : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(123.4567, -87.25, 55.5),
                                        Eigen::Vector3d(-1500, 2300, 120)}) {
      const GeodeticPoint point = georeference.ToWgs84(local);
      const Eigen::Vector2d xy = georeference.HorizontalFromWgs84(point.latitude_deg, point.longitude_deg, local.z());
      EXPECT_LT((xy - local.head<2>()).norm(), 1e-3) << crs << " " << local.transpose();
      if (georeference.HasHeight(AbsoluteHeight::kEllipsoid)) {
        EXPECT_LT((georeference.FromWgs84(point) - local).norm(), 1e-3) << crs << " " << local.transpose();
      }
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

}  // namespace
}  // namespace nook
