#include "core/georeference.h"

#include <proj.h>

#include <cmath>

#include "core/error.h"

namespace nook {

struct Georeference::Impl {
  PJ_CONTEXT* context = nullptr;
  PJ* to_wgs84 = nullptr;     // CRS -> EPSG:4979 (lat, lon, ellipsoidal h), normalized axis order
  PJ* to_egm96 = nullptr;     // EPSG:4979 -> EPSG:4326+5773 (EGM96 height); null when unavailable

  ~Impl() {
    if (to_egm96) proj_destroy(to_egm96);
    if (to_wgs84) proj_destroy(to_wgs84);
    if (context) proj_context_destroy(context);
  }

  PJ* Create(const std::string& source, const std::string& target) const {
    PJ* raw = proj_create_crs_to_crs(context, source.c_str(), target.c_str(), nullptr);
    if (!raw) return nullptr;
    // Longitude first, easting first: the order every caller here expects.
    PJ* normalized = proj_normalize_for_visualization(context, raw);
    proj_destroy(raw);
    return normalized;
  }
};

Georeference::Georeference(const std::string& crs, const Eigen::Vector3d& offset_m)
    : impl_(std::make_unique<Impl>()), crs_(crs), offset_m_(offset_m) {
  impl_->context = proj_context_create();
  // Offline machines: never try the CDN for grids.
  proj_context_set_enable_network(impl_->context, 0);
  proj_log_level(impl_->context, PJ_LOG_NONE);
  PJ* source = proj_create(impl_->context, crs.c_str());
  if (!source) throw InputError("proxy.crs: unknown CRS \"" + crs + "\" (PROJ cannot parse it)");
  const PJ_TYPE type = proj_get_type(source);
  proj_destroy(source);
  if (type == PJ_TYPE_GEOGRAPHIC_2D_CRS || type == PJ_TYPE_GEOGRAPHIC_3D_CRS) {
    throw InputError("proxy.crs: \"" + crs + "\" is geographic; the proxy frame needs a projected CRS in metres (e.g. UTM)");
  }
  impl_->to_wgs84 = impl_->Create(crs, "EPSG:4979");
  if (!impl_->to_wgs84) throw InputError("proxy.crs: no transformation from \"" + crs + "\" to WGS84");
  impl_->to_egm96 = impl_->Create("EPSG:4979", "EPSG:4326+5773");
}

Georeference::~Georeference() = default;

GeodeticPoint Georeference::ToWgs84(const Eigen::Vector3d& point_in_proxy) const {
  const Eigen::Vector3d in_crs = point_in_proxy + offset_m_;
  PJ_COORD c = proj_coord(in_crs.x(), in_crs.y(), in_crs.z(), 0);
  c = proj_trans(impl_->to_wgs84, PJ_FWD, c);
  if (!std::isfinite(c.xyz.x)) throw Error("PROJ failed to transform a point from " + crs_ + " to WGS84");
  return {c.lpzt.phi, c.lpzt.lam, c.lpzt.z};
}

Eigen::Vector3d Georeference::FromWgs84(const GeodeticPoint& point) const {
  PJ_COORD c = proj_coord(point.longitude_deg, point.latitude_deg, point.ellipsoidal_height_m, 0);
  c = proj_trans(impl_->to_wgs84, PJ_INV, c);
  if (!std::isfinite(c.xyz.x)) throw Error("PROJ failed to transform a point from WGS84 to " + crs_);
  Eigen::Vector3d local = Eigen::Vector3d(c.xyz.x, c.xyz.y, c.xyz.z) - offset_m_;
  // PROJ may pick a different operation per direction (grid vs. Helmert), leaving a millimetre
  // or so between them; two fixed-point steps through ToWgs84 make the round trip exact.
  constexpr double kMetresPerDegree = 111320.0;
  for (int iteration = 0; iteration < 2; ++iteration) {
    const GeodeticPoint again = ToWgs84(local);
    const double cos_latitude = std::cos(point.latitude_deg * 3.14159265358979323846 / 180.0);
    local -= Eigen::Vector3d((again.longitude_deg - point.longitude_deg) * kMetresPerDegree * cos_latitude,
                             (again.latitude_deg - point.latitude_deg) * kMetresPerDegree,
                             again.ellipsoidal_height_m - point.ellipsoidal_height_m);
  }
  return local;
}

bool Georeference::HasEgm96() const {
  if (!impl_->to_egm96) return false;
  PJ_COORD c = proj_coord(0.0, 0.0, 0.0, 0);
  c = proj_trans(impl_->to_egm96, PJ_FWD, c);
  // Without the grid PROJ may fall back to a ballpark (height unchanged): detect that. The geoid at
  // (0, 0) is ~17 m above the ellipsoid, so a correct result is about -17 m.
  return std::isfinite(c.xyz.z) && std::abs(c.xyz.z) > 1.0;
}

double Georeference::Egm96Height(const GeodeticPoint& point) const {
  if (!HasEgm96()) throw Error("EGM96 geoid grid (egm96_15.gtx) not available to PROJ");
  PJ_COORD c = proj_coord(point.longitude_deg, point.latitude_deg, point.ellipsoidal_height_m, 0);
  c = proj_trans(impl_->to_egm96, PJ_FWD, c);
  return c.xyz.z;
}

}  // namespace nook
