// Placing the proxy frame in the world: proxy frame <-> the mission's CRS (proxy.crs) <-> WGS84,
// through PROJ, exact or refused.
//
// Frames. A point p in the proxy frame has CRS coordinates p + offset_m (x east, y north, z up, metres).
// The CRS must be projected (or a compound CRS whose horizontal part is projected, or a 3D projected
// CRS such as a topocentric ENU frame); geographic, geocentric and unknown CRSs are refused.
//
// Operations. PROJ's operation factory lists the transformations valid at the model's location
// (the area of use must contain the CRS point `offset_m`); ballpark operations (which drop a datum
// shift or a height change) and operations whose grids are not installed are discarded, and the
// first remaining one (the most accurate, as cs2cs would pick it there) is used for every point, in
// both directions, so the results are deterministic and the round trip is exact.
//  - Horizontal (latitude, longitude): the horizontal part of the CRS (the first component of a
//    compound CRS) to EPSG:4326. Exact even where a compound CRS's vertical grid is missing, so
//    heights relative to take-off always work.
//  - Absolute heights (WGS84 ellipsoidal height, EGM96 height): only when the CRS declares what its Z
//    is (a compound CRS such as EPSG:7415 or EPSG:2056+5773, or a 3D projected CRS) and PROJ has a
//    non-ballpark transformation of it to EPSG:4979 / EPSG:4326+5773 (EGM96 from proj-data's
//    egm96_15.gtx). A 2D CRS has no vertical datum: its Z is not an absolute height.
//
// Failure. A CRS that cannot be used throws nook::InputError starting with "proxy.crs". Asking for an
// absolute height that the CRS cannot give throws nook::InputError, one line starting with the field
// (e.g. `flight.height_reference = "egm96": proxy.crs EPSG:2056 has no vertical datum, ...`) that
// names the missing grid or suggests a compound CRS. PROJ failing on a single point (outside the
// projection's domain) throws nook::Error.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

namespace nook {

// The absolute height a caller needs. kNone: heights relative to take-off only (any projected CRS).
// Mirrors HeightReference of core/mission.h without including it.
enum class AbsoluteHeight { kNone, kEllipsoid, kEgm96 };

// A WGS84 position (EPSG:4326 latitude/longitude, EPSG:4979 height).
struct GeodeticPoint {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  // Above the WGS84 ellipsoid. NaN when the CRS gives no absolute heights (Georeference::HasHeight
  // (AbsoluteHeight::kEllipsoid) is false): never a guess.
  double ellipsoidal_height_m = 0.0;
};

class Georeference {
 public:
  // `crs` is anything PROJ parses as a CRS: "EPSG:32632", "EPSG:2056+5773", a PROJ string with
  // +type=crs, WKT. Throws nook::InputError ("proxy.crs: ...") when PROJ does not know it, when it is
  // geographic, geocentric or not in metres, or when PROJ has no exact horizontal transformation of it
  // to WGS84 valid at `offset_m`.
  Georeference(const std::string& crs, const Eigen::Vector3d& offset_m);
  ~Georeference();
  Georeference(const Georeference&) = delete;
  Georeference& operator=(const Georeference&) = delete;

  const std::string& crs() const { return crs_; }
  const Eigen::Vector3d& offset_m() const { return offset_m_; }

  // Latitude/longitude of a proxy point, and its ellipsoidal height when the CRS gives absolute
  // heights (else NaN). Throws nook::Error when PROJ cannot transform the point.
  GeodeticPoint ToWgs84(const Eigen::Vector3d& point_in_proxy) const;
  // The inverse of ToWgs84, through the same operations: needs absolute heights (throws the refusal
  // of RequireHeight(AbsoluteHeight::kEllipsoid) without them) and a finite point.ellipsoidal_height_m.
  Eigen::Vector3d FromWgs84(const GeodeticPoint& point) const;
  // x, y in the proxy frame of a WGS84 latitude/longitude at a known proxy z, for any CRS (PROJ's datum
  // shifts use z as an approximate height: a few mm per 100 m).
  Eigen::Vector2d HorizontalFromWgs84(double latitude_deg, double longitude_deg, double z_in_proxy_m) const;

  // The proxy point of an ECEF point (EPSG:4978: WGS84 geocentric metres, as 3D Tiles and Cesium
  // write them), through PROJ: x, y as HorizontalFromWgs84 of its latitude and longitude; z the
  // CRS's height (FromWgs84) where the CRS gives absolute heights (a compound CRS such as
  // EPSG:32618+5773 gives EGM96 heights), else the point's WGS84 ellipsoidal height less
  // offset_m.z: a 2D CRS has no vertical datum of its own, so the ellipsoid's heights stand in, and
  // HasHeight stays false (heights relative to take-off). Throws nook::InputError ("proxy.crs: ...")
  // when the CRS has a vertical datum that PROJ cannot reach from the ellipsoid (a missing grid),
  // nook::Error when PROJ cannot transform the point (outside the CRS's domain).
  Eigen::Vector3d FromEcef(const Eigen::Vector3d& point_ecef_m) const;

  // Whether absolute heights of that kind are available (kNone: always true).
  bool HasHeight(AbsoluteHeight height) const;
  // Throws nook::InputError with the one-line refusal (starting with "flight.height_reference = ...")
  // when !HasHeight(height).
  void RequireHeight(AbsoluteHeight height) const;
  // Height of a proxy point above the WGS84 ellipsoid / above the EGM96 geoid, in metres. Throw the
  // refusal of RequireHeight when unavailable.
  double EllipsoidalHeight(const Eigen::Vector3d& point_in_proxy) const;
  double Egm96Height(const Eigen::Vector3d& point_in_proxy) const;

  // What was chosen and how accurate PROJ says it is, for plan.json and the report:
  // {"crs", "horizontal_crs", "horizontal_operation", "horizontal_accuracy_m" (null: unknown),
  //  "vertical": {"crs" (null for a 2D CRS), "available", "operation", "accuracy_m", "problem",
  //               "egm96": {"available", "operation", "accuracy_m", "problem"}}}.
  // "available"/"operation"/"accuracy_m" of "vertical" are those of the transformation to EPSG:4979;
  // "problem" is null when available, else why not (a missing grid, no vertical datum).
  nlohmann::json Report() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string crs_;
  Eigen::Vector3d offset_m_;
};

// WGS84 latitude, longitude and ellipsoidal height of an ECEF point (EPSG:4978 -> EPSG:4979, PROJ).
// Throws nook::Error when PROJ cannot convert it (not finite).
GeodeticPoint GeodeticFromEcef(const Eigen::Vector3d& point_ecef_m);

// The WGS84 UTM CRS of the zone holding a position: "EPSG:326ZZ" north of the equator, "EPSG:327ZZ"
// south, ZZ = floor((longitude + 180) / 6) + 1 (the plain 6-degree zones: the Norway and Svalbard
// exceptions are left out, as PROJ's areas of use of the EPSG codes are the plain zones). Throws
// nook::InputError north of 84 deg or south of 80 deg, where UTM is not defined.
std::string UtmCrs(double latitude_deg, double longitude_deg);

// x, y of a WGS84 position in `crs`, exactly as a Georeference placed there converts it (for
// choosing a proxy.offset_m where a model is known by latitude and longitude). Throws the
// nook::InputError of the Georeference constructor when the CRS cannot be used there.
Eigen::Vector2d CrsHorizontalFromWgs84(const std::string& crs, double latitude_deg, double longitude_deg);

// For `nook validate` and mission loading: throws the nook::InputError that Georeference would
// (naming proxy.crs) or that RequireHeight(height) would (naming flight.height_reference).
void CheckGeoreference(const std::string& crs, const Eigen::Vector3d& offset_m, AbsoluteHeight height);

}  // namespace nook
