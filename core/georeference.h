// Placing the proxy frame in the world: proxy frame <-> the mission's CRS <-> WGS84 (PROJ).
//
// A point p in the proxy frame has CRS coordinates p + offset_m. Heights: the CRS's own vertical
// datum when the CRS is compound (e.g. EPSG:7415 RD New + NAP), else the proxy Z is taken as
// ellipsoidal height. EGM96 heights come from PROJ's egm96_15.gtx grid (Debian's proj-data).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

namespace nook {

struct GeodeticPoint {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double ellipsoidal_height_m = 0.0;  // above the WGS84 ellipsoid
};

class Georeference {
 public:
  // Throws nook::InputError when PROJ does not know the CRS ("proxy.crs: unknown CRS ...").
  Georeference(const std::string& crs, const Eigen::Vector3d& offset_m);
  ~Georeference();
  Georeference(const Georeference&) = delete;
  Georeference& operator=(const Georeference&) = delete;

  const std::string& crs() const { return crs_; }
  const Eigen::Vector3d& offset_m() const { return offset_m_; }

  GeodeticPoint ToWgs84(const Eigen::Vector3d& point_in_proxy) const;
  Eigen::Vector3d FromWgs84(const GeodeticPoint& point) const;

  // Height above the EGM96 geoid of a WGS84 point; throws nook::Error when the grid is missing.
  double Egm96Height(const GeodeticPoint& point) const;
  // True when PROJ finds the EGM96 grid.
  bool HasEgm96() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string crs_;
  Eigen::Vector3d offset_m_;
};

}  // namespace nook
