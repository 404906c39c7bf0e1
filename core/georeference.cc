#include "core/georeference.h"

#include <proj.h>
#include <strings.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace nook {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct PjDeleter {
  void operator()(PJ* p) const { proj_destroy(p); }
};
using PjPtr = std::unique_ptr<PJ, PjDeleter>;

struct ListDeleter {
  void operator()(PJ_OBJ_LIST* list) const { proj_list_destroy(list); }
};

struct FactoryDeleter {
  void operator()(PJ_OPERATION_FACTORY_CONTEXT* factory) const { proj_operation_factory_context_destroy(factory); }
};

// One chosen operation, or why there is none.
struct Choice {
  PjPtr operation;          // normalized: longitude/easting first; null when none
  std::string name;
  double accuracy_m = -1;   // as PROJ states it; < 0: unknown
  std::string problem;      // set when operation is null: a sentence without the field prefix
  std::vector<std::string> missing_grids;
};

std::string Trimmed(const std::string& text) {
  std::string out;
  for (char c : text) out += (c == '\n' || c == '\r' || c == '\t') ? ' ' : c;
  return out;
}

// How a CRS is named in messages: the user's own string when it is short, else PROJ's name for it.
std::string DisplayName(const std::string& crs, const PJ* object) {
  if (crs.size() <= 48 && crs.find('[') == std::string::npos) return Trimmed(crs);
  const char* name = object ? proj_get_name(object) : nullptr;
  return std::string("\"") + (name ? name : "unnamed") + "\" (" + (crs.find('[') != std::string::npos ? "WKT" : "PROJ string") + ")";
}

// "EPSG:28992" where PROJ knows an identifier, else PROJ's name.
std::string Identify(const PJ* crs) {
  const char* authority = proj_get_id_auth_name(crs, 0);
  const char* code = proj_get_id_code(crs, 0);
  const char* name = proj_get_name(crs);
  std::string out = name ? name : "unnamed";
  if (authority && code) out = std::string(authority) + ":" + code + " (" + out + ")";
  return out;
}

PJ_TYPE BaseType(PJ_CONTEXT* context, const PJ* crs) {
  const PJ_TYPE type = proj_get_type(crs);
  if (type != PJ_TYPE_BOUND_CRS) return type;
  PjPtr base(proj_get_source_crs(context, crs));
  return base ? proj_get_type(base.get()) : PJ_TYPE_UNKNOWN;
}

// Axis count and whether every axis is in metres (for a BoundCRS: of its base).
void Axes(PJ_CONTEXT* context, const PJ* crs, int* count, bool* metres) {
  PjPtr base;
  if (proj_get_type(crs) == PJ_TYPE_BOUND_CRS) {
    base.reset(proj_get_source_crs(context, crs));
    crs = base.get();
  }
  PjPtr cs(crs ? proj_crs_get_coordinate_system(context, crs) : nullptr);
  *count = cs ? proj_cs_get_axis_count(context, cs.get()) : 0;
  *metres = *count > 0;
  for (int i = 0; i < *count; ++i) {
    double factor = 0;
    proj_cs_get_axis_info(context, cs.get(), i, nullptr, nullptr, nullptr, &factor, nullptr, nullptr, nullptr);
    if (std::abs(factor - 1.0) > 1e-12) *metres = false;
  }
}

// The best non-ballpark operation from source to target whose area of use contains (lon, lat) and
// whose grids are installed, the way cs2cs ranks them; or the problem, naming the missing grids of
// the candidate that lacks the fewest.
Choice ChooseOperation(PJ_CONTEXT* context, const PJ* source, const PJ* target, double longitude_deg,
                       double latitude_deg) {
  Choice choice;
  auto list_operations = [&](PROJ_GRID_AVAILABILITY_USE grids) {
    std::unique_ptr<PJ_OPERATION_FACTORY_CONTEXT, FactoryDeleter> factory(
        proj_create_operation_factory_context(context, nullptr));
    proj_operation_factory_context_set_allow_ballpark_transformations(context, factory.get(), 0);
    proj_operation_factory_context_set_grid_availability_use(context, factory.get(), grids);
    proj_operation_factory_context_set_spatial_criterion(context, factory.get(),
                                                         PROJ_SPATIAL_CRITERION_STRICT_CONTAINMENT);
    constexpr double kHalfSize_deg = 1e-4;  // ~10 m: the operation must be valid at the model
    proj_operation_factory_context_set_area_of_interest(context, factory.get(), longitude_deg - kHalfSize_deg,
                                                        latitude_deg - kHalfSize_deg, longitude_deg + kHalfSize_deg,
                                                        latitude_deg + kHalfSize_deg);
    return std::unique_ptr<PJ_OBJ_LIST, ListDeleter>(proj_create_operations(context, source, target, factory.get()));
  };

  auto usable = list_operations(PROJ_GRID_AVAILABILITY_DISCARD_OPERATION_IF_MISSING_GRID);
  const int count = usable ? proj_list_get_count(usable.get()) : 0;
  for (int i = 0; i < count; ++i) {
    PjPtr operation(proj_list_get(context, usable.get(), i));
    if (!operation || !proj_coordoperation_is_instantiable(context, operation.get())) continue;
    if (proj_coordoperation_has_ballpark_transformation(context, operation.get())) continue;
    PjPtr normalized(proj_normalize_for_visualization(context, operation.get()));
    if (!normalized) continue;
    const char* name = proj_get_name(operation.get());
    choice.name = name ? name : "unnamed";
    choice.accuracy_m = proj_coordoperation_get_accuracy(context, operation.get());
    // A pure conversion (projection, topocentric) is exact; PROJ leaves its accuracy unset.
    if (choice.accuracy_m < 0 && proj_get_type(operation.get()) == PJ_TYPE_CONVERSION) choice.accuracy_m = 0;
    choice.operation = std::move(normalized);
    return choice;
  }

  // None usable: find the candidate that misses the fewest grids, to name them.
  auto all = list_operations(PROJ_GRID_AVAILABILITY_IGNORED);
  const int all_count = all ? proj_list_get_count(all.get()) : 0;
  for (int i = 0; i < all_count; ++i) {
    PjPtr operation(proj_list_get(context, all.get(), i));
    if (!operation || proj_coordoperation_has_ballpark_transformation(context, operation.get())) continue;
    std::vector<std::string> missing;
    const int grids = proj_coordoperation_get_grid_used_count(context, operation.get());
    for (int g = 0; g < grids; ++g) {
      const char *short_name = nullptr, *full_name = nullptr, *package = nullptr, *url = nullptr;
      int direct_download = 0, open_license = 0, available = 0;
      if (!proj_coordoperation_get_grid_used(context, operation.get(), g, &short_name, &full_name, &package, &url,
                                             &direct_download, &open_license, &available)) {
        continue;
      }
      if (!available && short_name) missing.push_back(short_name);
    }
    if (!missing.empty() && (choice.missing_grids.empty() || missing.size() < choice.missing_grids.size())) {
      choice.missing_grids = missing;
    }
  }
  std::ostringstream problem;
  if (!choice.missing_grids.empty()) {
    problem << "needs the PROJ grid" << (choice.missing_grids.size() > 1 ? "s " : " ");
    for (size_t g = 0; g < choice.missing_grids.size(); ++g) problem << (g ? ", " : "") << choice.missing_grids[g];
    problem << ", not installed (download from https://cdn.proj.org into /usr/share/proj)";
  } else {
    problem << "has no exact transformation known to PROJ at latitude " << latitude_deg << ", longitude "
            << longitude_deg << " (only ballpark ones)";
  }
  choice.problem = problem.str();
  return choice;
}

nlohmann::json AccuracyJson(double accuracy_m) {
  return accuracy_m < 0 ? nlohmann::json(nullptr) : nlohmann::json(accuracy_m);
}

// EPSG:4978 -> EPSG:4979 (a conversion: exact), longitude first, degrees.
PjPtr CreateEcefToGeodetic(PJ_CONTEXT* context) {
  PjPtr raw(proj_create_crs_to_crs(context, "EPSG:4978", "EPSG:4979", nullptr));
  PjPtr normalized(raw ? proj_normalize_for_visualization(context, raw.get()) : nullptr);
  NOOK_CHECK(normalized) << "PROJ cannot convert EPSG:4978 to EPSG:4979";
  return normalized;
}

}  // namespace

struct Georeference::Impl {
  PJ_CONTEXT* context = nullptr;
  std::string display_name;       // the CRS as messages name it
  std::string horizontal_crs;     // Identify() of the horizontal part
  bool horizontal_is_3d = false;  // a 3D projected CRS: x, y depend on z
  std::string vertical_crs;       // empty: the CRS has no vertical datum
  Choice horizontal;              // horizontal CRS -> EPSG:4326 (EPSG:4979 when 3D)
  Choice ellipsoidal;             // CRS -> EPSG:4979
  Choice egm96;                   // CRS -> EPSG:4326+5773
  std::string ellipsoidal_reason; // why there is no CRS -> EPSG:4979 operation (a CRS with a vertical datum)
  PjPtr ecef_to_geodetic;         // made on first use (FromEcef)
  std::once_flag ecef_once;
  std::mutex mutex;               // PJ objects share one context: one proj_trans at a time

  ~Impl() {
    ecef_to_geodetic.reset();
    horizontal.operation.reset();
    ellipsoidal.operation.reset();
    egm96.operation.reset();
    if (context) proj_context_destroy(context);
  }

  // Applies op to (x, y, z); NaN components when PROJ fails.
  PJ_COORD Apply(PJ* operation, PJ_DIRECTION direction, double x, double y, double z) {
    std::lock_guard<std::mutex> lock(mutex);
    proj_errno_reset(operation);
    PJ_COORD c = proj_trans(operation, direction, proj_coord(x, y, z, 0));
    if (proj_errno(operation) != 0 || !std::isfinite(c.xyz.x) || !std::isfinite(c.xyz.y)) {
      c = proj_coord(kNaN, kNaN, kNaN, 0);
    }
    return c;
  }

  const Choice& For(AbsoluteHeight height) const { return height == AbsoluteHeight::kEgm96 ? egm96 : ellipsoidal; }
};

Georeference::Georeference(const std::string& crs, const Eigen::Vector3d& offset_m)
    : impl_(std::make_unique<Impl>()), crs_(crs), offset_m_(offset_m) {
  Impl& m = *impl_;
  m.context = proj_context_create();
  proj_context_set_enable_network(m.context, 0);  // offline: never the CDN; a missing grid is missing
  proj_log_level(m.context, PJ_LOG_NONE);
  PJ_CONTEXT* context = m.context;

  if (crs.empty()) throw InputError("proxy.crs: empty; give the CRS of the model's coordinates (e.g. \"EPSG:32632\")");
  PjPtr source(proj_create(context, crs.c_str()));
  m.display_name = DisplayName(crs, source.get());
  if (!source || !proj_is_crs(source.get())) {
    throw InputError("proxy.crs: unknown CRS " + m.display_name +
                     " (PROJ cannot read it as a CRS; give e.g. \"EPSG:32632\", a PROJ string with +type=crs, or WKT)");
  }
  // PROJ resolves a bare name approximately ("foo" is some Bessel CRS): accept a name only when exact.
  if (crs.find_first_of(":+[{") == std::string::npos) {
    const char* name = proj_get_name(source.get());
    if (!name || strcasecmp(name, crs.c_str()) != 0) {
      throw InputError("proxy.crs: unknown CRS " + m.display_name +
                       " (not an exact CRS name; give e.g. \"EPSG:32632\", a PROJ string with +type=crs, or WKT)");
    }
  }
  const PJ_TYPE type = BaseType(context, source.get());
  if (type == PJ_TYPE_GEOGRAPHIC_2D_CRS || type == PJ_TYPE_GEOGRAPHIC_3D_CRS || type == PJ_TYPE_GEODETIC_CRS) {
    throw InputError("proxy.crs: " + m.display_name +
                     " is geographic (degrees); the proxy frame needs a projected CRS in metres (e.g. UTM, or a "
                     "local topocentric frame, see docs/flight_path.md)");
  }
  if (type == PJ_TYPE_GEOCENTRIC_CRS) {
    throw InputError("proxy.crs: " + m.display_name +
                     " is geocentric (ECEF); the proxy frame needs a projected CRS with Z up (e.g. UTM, or a local "
                     "topocentric frame, see docs/flight_path.md)");
  }

  // The horizontal part, and what the CRS says about its Z.
  PjPtr horizontal;
  if (type == PJ_TYPE_COMPOUND_CRS) {
    horizontal.reset(proj_crs_get_sub_crs(context, source.get(), 0));
    PjPtr vertical(proj_crs_get_sub_crs(context, source.get(), 1));
    if (vertical) m.vertical_crs = Identify(vertical.get());
  } else {
    horizontal.reset(proj_clone(context, source.get()));
  }
  if (!horizontal || BaseType(context, horizontal.get()) != PJ_TYPE_PROJECTED_CRS) {
    throw InputError("proxy.crs: " + m.display_name +
                     " is not a projected CRS (nor a compound CRS with a projected horizontal part); the proxy frame "
                     "needs easting/northing in metres");
  }
  int axes = 0;
  bool metres = false;
  Axes(context, horizontal.get(), &axes, &metres);
  if (!metres) {
    throw InputError("proxy.crs: " + m.display_name + " is not in metres; the proxy frame needs metres");
  }
  m.horizontal_is_3d = axes == 3;
  if (m.horizontal_is_3d) m.vertical_crs = "ellipsoidal height (3D projected CRS)";
  m.horizontal_crs = Identify(horizontal.get());

  // Where the model is, in the CRS's own geographic coordinates (the projection's inverse, no datum
  // shift): enough to select the operations valid there.
  PjPtr geodetic(proj_crs_get_geodetic_crs(context, horizontal.get()));
  PjPtr to_geodetic_raw(geodetic ? proj_create_crs_to_crs_from_pj(context, horizontal.get(), geodetic.get(), nullptr, nullptr)
                                 : nullptr);
  PjPtr to_geodetic(to_geodetic_raw ? proj_normalize_for_visualization(context, to_geodetic_raw.get()) : nullptr);
  if (!to_geodetic) throw InputError("proxy.crs: " + m.display_name + ": PROJ cannot invert its projection");
  const PJ_COORD location = m.Apply(to_geodetic.get(), PJ_FWD, offset_m.x(), offset_m.y(), offset_m.z());
  if (!std::isfinite(location.lp.lam) || std::abs(location.lp.phi) > 90) {
    throw InputError("proxy.offset_m: (" + std::to_string(offset_m.x()) + ", " + std::to_string(offset_m.y()) +
                     ") is outside the area where proxy.crs " + m.display_name + " is defined");
  }
  const double longitude_deg = location.lp.lam, latitude_deg = location.lp.phi;

  PjPtr wgs84_2d(proj_create(context, "EPSG:4326"));
  PjPtr wgs84_3d(proj_create(context, "EPSG:4979"));
  PjPtr wgs84_egm96(proj_create(context, "EPSG:4326+5773"));
  NOOK_CHECK(wgs84_2d && wgs84_3d && wgs84_egm96) << "PROJ's database lacks EPSG:4326/4979/5773";

  m.horizontal = ChooseOperation(context, horizontal.get(), m.horizontal_is_3d ? wgs84_3d.get() : wgs84_2d.get(),
                                 longitude_deg, latitude_deg);
  if (!m.horizontal.operation) {
    throw InputError("proxy.crs: " + m.display_name + ": the transformation of " + m.horizontal_crs + " to WGS84 " +
                     m.horizontal.problem);
  }
  if (!m.vertical_crs.empty()) {
    m.ellipsoidal = ChooseOperation(context, source.get(), wgs84_3d.get(), longitude_deg, latitude_deg);
    m.egm96 = ChooseOperation(context, source.get(), wgs84_egm96.get(), longitude_deg, latitude_deg);
    const std::string what = "converting its heights (" + m.vertical_crs + ") to ";
    if (!m.ellipsoidal.operation) {
      m.ellipsoidal_reason = m.ellipsoidal.problem;
      m.ellipsoidal.problem = "proxy.crs " + m.display_name + ": " + what + "WGS84 ellipsoidal height " +
                              m.ellipsoidal.problem + ", so absolute heights are unknown; use flight.height_reference "
                                                      "= \"relative\"";
    }
    if (!m.egm96.operation) {
      m.egm96.problem = "proxy.crs " + m.display_name + ": " + what + "EGM96 height " + m.egm96.problem +
                        ", so absolute heights are unknown; use flight.height_reference = \"relative\"";
    }
  } else {
    const bool epsg = crs.rfind("EPSG:", 0) == 0 && crs.find('+') == std::string::npos;
    const std::string example = epsg ? "such as \"" + crs + "+5773\"" : "(a COMPOUNDCRS with EGM96 height, EPSG:5773)";
    const std::string problem =
        "proxy.crs " + m.display_name + " has no vertical datum, so absolute heights are unknown; use a compound CRS " +
        example + " if the model's Z is EGM96 height (or the CRS of your national heights), or "
        "flight.height_reference = \"relative\"";
    m.ellipsoidal.problem = m.egm96.problem = problem;
  }
}

Georeference::~Georeference() = default;

GeodeticPoint Georeference::ToWgs84(const Eigen::Vector3d& point_in_proxy) const {
  const Eigen::Vector3d in_crs = point_in_proxy + offset_m_;
  const PJ_COORD c = impl_->Apply(impl_->horizontal.operation.get(), PJ_FWD, in_crs.x(), in_crs.y(), in_crs.z());
  if (!std::isfinite(c.lpz.lam)) throw Error("PROJ failed to transform a point from " + impl_->display_name + " to WGS84");
  GeodeticPoint point{c.lpz.phi, c.lpz.lam, kNaN};
  if (impl_->horizontal_is_3d) {
    point.ellipsoidal_height_m = c.lpz.z;
  } else if (impl_->ellipsoidal.operation) {
    point.ellipsoidal_height_m = EllipsoidalHeight(point_in_proxy);
  }
  return point;
}

Eigen::Vector3d Georeference::FromWgs84(const GeodeticPoint& point) const {
  RequireHeight(AbsoluteHeight::kEllipsoid);
  const double h = point.ellipsoidal_height_m;
  NOOK_CHECK(std::isfinite(h)) << "FromWgs84 needs an ellipsoidal height";
  // The CRS's Z first (it hardly depends on x, y), then x, y through the horizontal operation at
  // that Z, as ToWgs84 used it.
  const PJ_COORD v = impl_->Apply(impl_->ellipsoidal.operation.get(), PJ_INV, point.longitude_deg, point.latitude_deg, h);
  if (!std::isfinite(v.xyz.z)) throw Error("PROJ failed to transform a point from WGS84 to " + impl_->display_name);
  if (impl_->horizontal_is_3d) return Eigen::Vector3d(v.xyz.x, v.xyz.y, v.xyz.z) - offset_m_;
  const Eigen::Vector2d xy = HorizontalFromWgs84(point.latitude_deg, point.longitude_deg, v.xyz.z - offset_m_.z());
  return Eigen::Vector3d(xy.x(), xy.y(), v.xyz.z - offset_m_.z());
}

Eigen::Vector2d Georeference::HorizontalFromWgs84(double latitude_deg, double longitude_deg, double z_in_proxy_m) const {
  PJ* operation = impl_->horizontal.operation.get();
  const double z = z_in_proxy_m + offset_m_.z();
  const PJ_COORD first = impl_->Apply(operation, PJ_INV, longitude_deg, latitude_deg, z);
  if (!std::isfinite(first.xyz.x)) throw Error("PROJ failed to transform a point from WGS84 to " + impl_->display_name);
  // PROJ's inverse of a Helmert shift keeps the input height where the forward step changed it, which
  // leaves ~1 mm between the directions; two fixed-point steps x += inv(target) - inv(fwd(x)) make
  // the round trip through ToWgs84 exact.
  Eigen::Vector2d xy(first.xyz.x, first.xyz.y);
  for (int iteration = 0; iteration < 2; ++iteration) {
    const PJ_COORD forward = impl_->Apply(operation, PJ_FWD, xy.x(), xy.y(), z);
    const PJ_COORD back = impl_->Apply(operation, PJ_INV, forward.xyz.x, forward.xyz.y, z);
    if (!std::isfinite(back.xyz.x)) break;
    xy += Eigen::Vector2d(first.xyz.x - back.xyz.x, first.xyz.y - back.xyz.y);
  }
  return xy - offset_m_.head<2>();
}

Eigen::Vector3d Georeference::FromEcef(const Eigen::Vector3d& point_ecef_m) const {
  if (!impl_->vertical_crs.empty() && !HasHeight(AbsoluteHeight::kEllipsoid)) {
    throw InputError("proxy.crs: " + impl_->display_name + ": ECEF points need its heights (" + impl_->vertical_crs +
                     ") from WGS84 ellipsoidal heights, and that transformation " + impl_->ellipsoidal_reason);
  }
  std::call_once(impl_->ecef_once, [&] { impl_->ecef_to_geodetic = CreateEcefToGeodetic(impl_->context); });
  const PJ_COORD c =
      impl_->Apply(impl_->ecef_to_geodetic.get(), PJ_FWD, point_ecef_m.x(), point_ecef_m.y(), point_ecef_m.z());
  if (!std::isfinite(c.lpz.lam) || !std::isfinite(c.lpz.z)) throw Error("PROJ failed to convert an ECEF point to WGS84");
  const GeodeticPoint point{c.lpz.phi, c.lpz.lam, c.lpz.z};
  if (HasHeight(AbsoluteHeight::kEllipsoid)) return FromWgs84(point);
  const Eigen::Vector2d xy = HorizontalFromWgs84(point.latitude_deg, point.longitude_deg, point.ellipsoidal_height_m - offset_m_.z());
  return Eigen::Vector3d(xy.x(), xy.y(), point.ellipsoidal_height_m - offset_m_.z());
}

bool Georeference::HasHeight(AbsoluteHeight height) const {
  return height == AbsoluteHeight::kNone || impl_->For(height).operation != nullptr;
}

void Georeference::RequireHeight(AbsoluteHeight height) const {
  if (HasHeight(height)) return;
  const char* name = height == AbsoluteHeight::kEgm96 ? "egm96" : "ellipsoid";
  throw InputError(std::string("flight.height_reference = \"") + name + "\": " + impl_->For(height).problem);
}

double Georeference::EllipsoidalHeight(const Eigen::Vector3d& point_in_proxy) const {
  RequireHeight(AbsoluteHeight::kEllipsoid);
  const Eigen::Vector3d in_crs = point_in_proxy + offset_m_;
  const PJ_COORD c = impl_->Apply(impl_->ellipsoidal.operation.get(), PJ_FWD, in_crs.x(), in_crs.y(), in_crs.z());
  if (!std::isfinite(c.xyz.z)) throw Error("PROJ failed to find the ellipsoidal height of a point of " + impl_->display_name);
  return c.xyz.z;
}

double Georeference::Egm96Height(const Eigen::Vector3d& point_in_proxy) const {
  RequireHeight(AbsoluteHeight::kEgm96);
  const Eigen::Vector3d in_crs = point_in_proxy + offset_m_;
  const PJ_COORD c = impl_->Apply(impl_->egm96.operation.get(), PJ_FWD, in_crs.x(), in_crs.y(), in_crs.z());
  if (!std::isfinite(c.xyz.z)) throw Error("PROJ failed to find the EGM96 height of a point of " + impl_->display_name);
  return c.xyz.z;
}

nlohmann::json Georeference::Report() const {
  const Impl& m = *impl_;
  auto vertical = [](const Choice& choice) {
    const bool available = choice.operation != nullptr;
    return nlohmann::json{{"available", available},
                          {"operation", available ? nlohmann::json(choice.name) : nlohmann::json(nullptr)},
                          {"accuracy_m", available ? AccuracyJson(choice.accuracy_m) : nlohmann::json(nullptr)},
                          {"problem", available ? nlohmann::json(nullptr) : nlohmann::json(choice.problem)}};
  };
  nlohmann::json report{{"crs", crs_},
                        {"horizontal_crs", m.horizontal_crs},
                        {"horizontal_operation", m.horizontal.name},
                        {"horizontal_accuracy_m", AccuracyJson(m.horizontal.accuracy_m)}};
  nlohmann::json v = vertical(m.ellipsoidal);
  v["crs"] = m.vertical_crs.empty() ? nlohmann::json(nullptr) : nlohmann::json(m.vertical_crs);
  v["egm96"] = vertical(m.egm96);
  report["vertical"] = std::move(v);
  return report;
}

GeodeticPoint GeodeticFromEcef(const Eigen::Vector3d& point_ecef_m) {
  std::unique_ptr<PJ_CONTEXT, decltype(&proj_context_destroy)> context(proj_context_create(), &proj_context_destroy);
  proj_context_set_enable_network(context.get(), 0);
  proj_log_level(context.get(), PJ_LOG_NONE);
  PjPtr operation = CreateEcefToGeodetic(context.get());
  const PJ_COORD c = proj_trans(operation.get(), PJ_FWD, proj_coord(point_ecef_m.x(), point_ecef_m.y(), point_ecef_m.z(), 0));
  operation.reset();  // before its context
  if (!std::isfinite(c.lpz.lam) || !std::isfinite(c.lpz.phi) || !std::isfinite(c.lpz.z)) {
    throw Error("PROJ failed to convert an ECEF point to WGS84");
  }
  return GeodeticPoint{c.lpz.phi, c.lpz.lam, c.lpz.z};
}

std::string UtmCrs(double latitude_deg, double longitude_deg) {
  if (!(latitude_deg <= 84 && latitude_deg >= -80) || !std::isfinite(longitude_deg)) {
    std::ostringstream message;
    message << "latitude " << latitude_deg << ": no UTM zone north of 84 deg or south of 80 deg (give proxy.crs, e.g. "
            << (latitude_deg > 0 ? "EPSG:5041" : "EPSG:5042") << ", UPS)";
    throw InputError(message.str());
  }
  const double longitude = std::remainder(longitude_deg, 360.0);  // [-180, 180]
  const int zone = std::clamp(static_cast<int>(std::floor((longitude + 180) / 6)) + 1, 1, 60);
  return "EPSG:" + std::to_string((latitude_deg >= 0 ? 32600 : 32700) + zone);
}

Eigen::Vector2d CrsHorizontalFromWgs84(const std::string& crs, double latitude_deg, double longitude_deg) {
  // Roughly first (PROJ's own pick from WGS84, possibly a ballpark one), which is near enough to
  // select the exact operations a Georeference placed there uses.
  Eigen::Vector2d rough = Eigen::Vector2d::Constant(kNaN);
  {
    std::unique_ptr<PJ_CONTEXT, decltype(&proj_context_destroy)> context(proj_context_create(), &proj_context_destroy);
    proj_context_set_enable_network(context.get(), 0);
    proj_log_level(context.get(), PJ_LOG_NONE);
    PjPtr raw(proj_create_crs_to_crs(context.get(), "EPSG:4326", crs.c_str(), nullptr));
    PjPtr operation(raw ? proj_normalize_for_visualization(context.get(), raw.get()) : nullptr);
    if (operation) {
      const PJ_COORD c = proj_trans(operation.get(), PJ_FWD, proj_coord(longitude_deg, latitude_deg, 0, 0));
      if (std::isfinite(c.xy.x) && std::isfinite(c.xy.y)) rough = Eigen::Vector2d(c.xy.x, c.xy.y);
    }
  }
  if (!rough.allFinite()) {
    try {
      const Georeference unplaced(crs, Eigen::Vector3d::Zero());  // says what is wrong with the CRS, if anything
    } catch (const InputError& error) {
      if (std::string(error.what()).rfind("proxy.crs", 0) == 0) throw;
    }
    std::ostringstream message;
    message << "proxy.crs: " << crs << ": PROJ cannot place latitude " << latitude_deg << ", longitude " << longitude_deg
            << " in it (outside its domain)";
    throw InputError(message.str());
  }
  const Georeference georeference(crs, Eigen::Vector3d(rough.x(), rough.y(), 0));
  return georeference.HorizontalFromWgs84(latitude_deg, longitude_deg, 0) + rough;
}

void CheckGeoreference(const std::string& crs, const Eigen::Vector3d& offset_m, AbsoluteHeight height) {
  const Georeference georeference(crs, offset_m);
  georeference.RequireHeight(height);
}

}  // namespace nook
