#include "core/mission.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>
#include <fstream>
#include <initializer_list>

#include "core/cityjson.h"
#include "core/dem_terrain.h"
#include "core/error.h"
#include "core/osgb.h"
#include "core/point_cloud_io.h"
#include "core/surface_reconstruction.h"
#include "core/file_util.h"
#include "core/georeference.h"
#include "core/json_file.h"
#include "core/json_reader.h"
#include "core/limits.h"
#include "core/logging.h"
#include "core/mission_checks.h"
#include "core/pose.h"
#include "core/tiles3d.h"

namespace nook {
namespace fs = std::filesystem;
using nlohmann::json;

const char* ObjectTypeName(ObjectType type) {
  switch (type) {
    case ObjectType::kPoint: return "point";
    case ObjectType::kLine: return "line";
    case ObjectType::kPlane: return "plane";
    case ObjectType::kBody: return "body";
    case ObjectType::kAuto: return "auto";
  }
  return "?";
}

std::vector<Eigen::Vector2d> RegularPrism::Corners() const {
  // Corner k at bearing rotation + k * 360/sides clockwise from north; reversed to be CCW.
  std::vector<Eigen::Vector2d> corners;
  for (int k = 0; k < sides; ++k) {
    const double bearing = DegToRad(rotation_deg - 360.0 * k / sides);
    corners.push_back(center_m + radius_m * Eigen::Vector2d(std::sin(bearing), std::cos(bearing)));
  }
  return corners;
}

namespace {

double SignedArea(const std::vector<Eigen::Vector2d>& polygon) {
  double area = 0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
    area += a.x() * b.y() - b.x() * a.y();
  }
  return area / 2;
}

// Refuses a list under `key` longer than `limit` before its elements are read.
void CheckListSize(const JsonReader& object, const std::string& key, size_t limit, const char* what) {
  const nlohmann::json& value = object.Child(key).value();
  if (value.is_array() && value.size() > limit) {
    object.FailAt(key, "lists " + std::to_string(value.size()) + " " + what + "; at most " + std::to_string(limit) +
                           " (docs/limits.md)");
  }
}

// An XY polygon of 3+ points with a non-zero area, returned counter-clockwise.
std::vector<Eigen::Vector2d> ReadFootprint(const JsonReader& object, const std::string& key) {
  CheckListSize(object, key, kMaxPolygonPoints, "points");
  std::vector<Eigen::Vector2d> polygon = object.Vector2List(key);
  if (polygon.size() < 3) {
    object.FailAt(key, "needs at least 3 points, got " + std::to_string(polygon.size()));
  }
  const double area = SignedArea(polygon);
  if (std::abs(area) < 1e-6) object.FailAt(key, "polygon is degenerate (zero area)");
  if (area < 0) std::reverse(polygon.begin(), polygon.end());
  return polygon;
}

void ReadPhotographicDirection(const JsonReader& object, PhotographicObjectSpec* spec) {
  if (object.Has("pitch_deg")) spec->pitch_deg = object.InRange("pitch_deg", -90, 90, false);
  if (object.Has("heading_deg")) spec->heading_deg = object.InRange("heading_deg", -360, 360, false);
}

void ReadConvergent(const JsonReader& object, PhotographicObjectSpec* spec) {
  if (!object.Has("convergent")) return;
  const JsonReader convergent = object.Child("convergent");
  convergent.ExpectOnlyKeys({"heading_offsets_deg", "pitch_offsets_deg", "corners", "eaves"});
  for (const char* key : {"heading_offsets_deg", "pitch_offsets_deg"}) {
    if (convergent.Has(key)) CheckListSize(convergent, key, kMaxConvergentOffsets, "offsets");
  }
  if (convergent.Has("heading_offsets_deg")) {
    spec->convergent.heading_offsets_deg = convergent.NumberList("heading_offsets_deg");
  }
  if (convergent.Has("pitch_offsets_deg")) {
    spec->convergent.pitch_offsets_deg = convergent.NumberList("pitch_offsets_deg");
  }
  for (size_t i = 0; i < spec->convergent.heading_offsets_deg.size(); ++i) {
    if (std::abs(spec->convergent.heading_offsets_deg[i]) >= 90) {
      convergent.FailAt("heading_offsets_deg[" + std::to_string(i) + "]", "must be in (-90, 90)");
    }
  }
  for (size_t i = 0; i < spec->convergent.pitch_offsets_deg.size(); ++i) {
    if (std::abs(spec->convergent.pitch_offsets_deg[i]) >= 90) {
      convergent.FailAt("pitch_offsets_deg[" + std::to_string(i) + "]", "must be in (-90, 90)");
    }
  }
  spec->convergent.corners = convergent.Bool("corners", false);
  spec->convergent.eaves = convergent.Bool("eaves", false);
}

void ReadHeights(const JsonReader& object, PhotographicObjectSpec* spec, bool required) {
  if (required || object.Has("z_min_m")) spec->z_min_m = object.Number("z_min_m");
  if (required || object.Has("z_max_m")) spec->z_max_m = object.Number("z_max_m");
  if (spec->z_min_m && spec->z_max_m && !(*spec->z_max_m > *spec->z_min_m)) {
    std::ostringstream message;
    message << "= " << *spec->z_max_m << ": must be greater than z_min_m (" << *spec->z_min_m << ")";
    object.FailAt("z_max_m", message.str());
  }
}

PhotographicObjectSpec ReadObject(const JsonReader& object, int index) {
  object.ExpectObject();
  PhotographicObjectSpec spec;
  spec.index = index;
  spec.json_path = object.path();
  const std::string type = object.String("type");
  spec.name = object.String("name", "");
  const std::set<std::string> common = {"type", "name", "convergent"};
  auto allowed = [&](std::set<std::string> keys) {
    keys.insert(common.begin(), common.end());
    return keys;
  };
  if (type == "point") {
    spec.type = ObjectType::kPoint;
    object.ExpectOnlyKeys(allowed({"at_m", "ray", "pitch_deg", "heading_deg"}));
    if (object.Has("at_m") == object.Has("ray")) {
      object.Fail("a point needs exactly one of \"at_m\" or \"ray\"");
    }
    if (object.Has("at_m")) spec.at_m = object.Vector3("at_m");
    if (object.Has("ray")) {
      const JsonReader ray = object.Child("ray");
      ray.ExpectOnlyKeys({"from_m", "dir"});
      RaySpec ray_spec{ray.Vector3("from_m"), ray.Vector3("dir")};
      if (ray_spec.direction.norm() < 1e-9) ray.FailAt("dir", "must not be the zero vector");
      ray_spec.direction.normalize();
      spec.ray = ray_spec;
    }
    ReadPhotographicDirection(object, &spec);
  } else if (type == "line") {
    spec.type = ObjectType::kLine;
    object.ExpectOnlyKeys(allowed({"from_m", "to_m", "pitch_deg", "heading_deg"}));
    spec.from_m = object.Vector3("from_m");
    spec.to_m = object.Vector3("to_m");
    if ((spec.to_m - spec.from_m).norm() < 1e-6) object.FailAt("to_m", "equals from_m (a line needs two distinct points)");
    ReadPhotographicDirection(object, &spec);
  } else if (type == "plane") {
    spec.type = ObjectType::kPlane;
    object.ExpectOnlyKeys(allowed({"polygon_m", "group"}));
    if (object.Has("polygon_m") == object.Has("group")) {
      object.Fail("a plane needs exactly one of \"polygon_m\" or \"group\"");
    }
    if (object.Has("group")) {
      spec.group = object.String("group");
      if (spec.group.empty()) object.FailAt("group", "must not be empty");
    } else {
      CheckListSize(object, "polygon_m", kMaxPolygonPoints, "points");
      spec.polygon_m = object.Vector3List("polygon_m");
      if (spec.polygon_m.size() < 3) {
        object.FailAt("polygon_m", "needs at least 3 points, got " + std::to_string(spec.polygon_m.size()));
      }
      // Newell's normal: zero for collinear or coincident points.
      Eigen::Vector3d normal = Eigen::Vector3d::Zero();
      for (size_t i = 0; i < spec.polygon_m.size(); ++i) {
        normal += spec.polygon_m[i].cross(spec.polygon_m[(i + 1) % spec.polygon_m.size()]);
      }
      if (normal.norm() < 1e-6) object.FailAt("polygon_m", "polygon is degenerate (collinear points, zero area)");
      normal.normalize();
      for (size_t i = 0; i < spec.polygon_m.size(); ++i) {
        const double off_plane = std::abs((spec.polygon_m[i] - spec.polygon_m[0]).dot(normal));
        const double size = (spec.polygon_m[i] - spec.polygon_m[0]).norm();
        if (off_plane > std::max(0.05, 0.02 * size)) {
          std::ostringstream message;
          message << "point lies " << off_plane << " m off the polygon's plane (must be roughly planar)";
          object.FailAt("polygon_m[" + std::to_string(i) + "]", message.str());
        }
      }
    }
  } else if (type == "body") {
    spec.type = ObjectType::kBody;
    object.ExpectOnlyKeys(allowed({"regular", "footprint_m", "region_m", "z_min_m", "z_max_m", "top"}));
    const int definitions = (object.Has("regular") ? 1 : 0) + (object.Has("footprint_m") ? 1 : 0);
    if (definitions != 1) object.Fail("a body needs exactly one of \"regular\" or \"footprint_m\"");
    if (object.Has("regular")) {
      const JsonReader regular = object.Child("regular");
      regular.ExpectOnlyKeys({"sides", "center_m", "radius_m", "corner_m", "rotation_deg"});
      RegularPrism prism;
      prism.sides = regular.Integer("sides");
      if (prism.sides < 3) regular.FailAt("sides", "= " + std::to_string(prism.sides) + ": must be at least 3");
      if (prism.sides > kMaxRegularSides) {
        regular.FailAt("sides", "= " + std::to_string(prism.sides) + ": must be at most " +
                                    std::to_string(kMaxRegularSides) + " (docs/limits.md)");
      }
      prism.center_m = regular.Vector2("center_m");
      if (regular.Has("radius_m") == regular.Has("corner_m")) {
        regular.Fail("needs exactly one of \"radius_m\" or \"corner_m\"");
      }
      prism.rotation_deg = regular.Number("rotation_deg", 0.0);
      if (regular.Has("radius_m")) {
        prism.radius_m = regular.Positive("radius_m");
      } else {
        if (regular.Has("rotation_deg")) regular.FailAt("rotation_deg", "corner_m sets the rotation; give one of them");
        const Eigen::Vector2d corner = regular.Vector2("corner_m") - prism.center_m;
        prism.radius_m = corner.norm();
        if (prism.radius_m < 1e-6) regular.FailAt("corner_m", "coincides with center_m");
        prism.rotation_deg = RadToDeg(std::atan2(corner.x(), corner.y()));
      }
      spec.regular = prism;
      spec.footprint_m = prism.Corners();
      ReadHeights(object, &spec, true);
    } else if (object.Child("footprint_m").value().is_string()) {
      const std::string value = object.String("footprint_m");
      if (value != "auto") object.FailAt("footprint_m", "= \"" + value + "\": must be a polygon or \"auto\"");
      spec.footprint_auto = true;
      ReadHeights(object, &spec, false);
    } else {
      spec.footprint_m = ReadFootprint(object, "footprint_m");
      ReadHeights(object, &spec, true);
    }
    if (object.Has("region_m")) spec.region_m = ReadFootprint(object, "region_m");
    spec.top = object.Bool("top", false);
  } else if (type == "auto") {
    spec.type = ObjectType::kAuto;
    object.ExpectOnlyKeys(allowed({"region_m", "z_min_m", "z_max_m", "top"}));
    if (object.Has("region_m")) spec.region_m = ReadFootprint(object, "region_m");
    ReadHeights(object, &spec, false);
    spec.top = object.Bool("top", true);
  } else {
    object.FailAt("type", "= \"" + type + "\": must be one of point, line, plane, body, auto");
  }
  ReadConvergent(object, &spec);
  return spec;
}

// Whether the mission's CRS `mission` agrees with the CityJSON file's `file` (both "EPSG:N..."):
// the same, or a compound CRS that adds heights to the file's ("EPSG:2056+5728" for "EPSG:2056").
// A CRS given as a PROJ string or WKT cannot be compared without PROJ and is taken as it is.
bool SameCrs(const std::string& mission, const std::string& file) {
  std::string upper = mission;
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (upper.rfind("EPSG:", 0) != 0) return true;
  return upper == file || upper.rfind(file + "+", 0) == 0;
}

// A path of the mission file: absolute, or relative to the mission's folder.
fs::path ResolveBeside(const fs::path& mission_dir, const std::string& path) {
  return (fs::path(path).is_absolute() ? fs::path(path) : mission_dir / path).lexically_normal();
}

// Keys of proxy that do not apply to its format: each refused with `why`.
void RefuseKeys(const JsonReader& proxy, std::initializer_list<const char*> keys, const std::string& why) {
  for (const char* key : keys) {
    if (proxy.Has(key)) proxy.FailAt(key, why);
  }
}

// The georeference a file carries where the mission gives none: `read(crs)` returns its frame
// (crs, default_offset_m); a refusal names proxy.crs when the mission gave one, else proxy.path.
template <typename ReadFrame>
void TakeFrameWhereMissing(const JsonReader& proxy, ProxySpec* spec, ReadFrame&& read) {
  decltype(read(spec->crs)) frame;
  try {
    frame = read(spec->crs);
  } catch (const InputError& error) {
    proxy.FailAt(proxy.Has("crs") ? "crs" : "path", error.what());
  }
  if (!proxy.Has("crs")) spec->crs = frame.crs;
  if (!proxy.Has("offset_m")) spec->offset_m = frame.default_offset_m;
}

// A CityJSON proxy's keys: its LoD, no up axis or unit scale (Z up, CRS units), and its
// georeference from the file where the mission gives none.
void ReadCityJsonProxy(const JsonReader& proxy, ProxySpec* spec) {
  RefuseKeys(proxy, {"up", "unit_scale"}, "does not apply to a CityJSON proxy (Z up, in its CRS's units): leave it out");
  if (proxy.Has("lod")) {
    const nlohmann::json& value = proxy.value()["lod"];
    std::string lod;
    if (value.is_string()) {
      lod = value.get<std::string>();
    } else if (value.is_number_integer()) {
      lod = std::to_string(value.get<long long>());
    } else if (value.is_number_float()) {
      std::ostringstream text;
      text << value.get<double>();
      lod = text.str();
    }
    if (!IsLodName(lod)) {
      proxy.FailAt("lod", "= " + ShortJson(value) + ": must be a LoD such as \"2\" or \"2.2\" (0 to 3, one refinement digit)");
    }
    spec->lod = lod;
  }
  CityJsonHeader header;
  try {
    header = ReadCityJsonHeader(spec->path);
  } catch (const InputError& error) {
    proxy.FailAt("path", error.what());
  }
  if (!header.reference_system.empty() && header.crs.empty()) {
    NOOK_LOG(kWarning) << spec->path.filename().string() << ": metadata.referenceSystem \"" << header.reference_system
                       << "\" names no EPSG code; set proxy.crs for geo-referenced exports";
  }
  if (!proxy.Has("crs")) {
    spec->crs = header.crs;
  } else if (!header.crs.empty() && !SameCrs(spec->crs, header.crs)) {
    proxy.FailAt("crs", "= \"" + spec->crs + "\": the CityJSON file is in " + header.crs + " (metadata.referenceSystem \"" +
                            header.reference_system + "\"); leave proxy.crs out or give " + header.crs);
  }
  if (!proxy.Has("offset_m")) spec->offset_m = header.default_offset_m;
}

// proxy.lod_error_m of a tiled proxy (3D Tiles, OSGB): where to stop descending.
void ReadLodError(const JsonReader& proxy, ProxySpec* spec) {
  if (!proxy.Has("lod_error_m")) return;
  const double lod_error_m = proxy.Number("lod_error_m");
  if (!(lod_error_m >= 0)) proxy.FailAt("lod_error_m", "= " + ShortJson(proxy.value()["lod_error_m"]) + ": must be >= 0");
  spec->lod_error_m = lod_error_m;
}

// A 3D Tiles proxy's keys: its lod_error_m, no up axis, unit scale or LoD (ECEF metres), and its
// georeference from the tileset where the mission gives none: the UTM zone of its centre and the
// centre rounded to whole metres, so the proxy frame holds the tileset near its origin.
void ReadTiles3dProxy(const JsonReader& proxy, ProxySpec* spec) {
  RefuseKeys(proxy, {"up", "unit_scale"}, "does not apply to a 3D Tiles proxy (ECEF metres, converted to proxy.crs): leave it out");
  RefuseKeys(proxy, {"lod"}, "applies to CityJSON proxies; a 3D Tiles proxy takes proxy.lod_error_m");
  ReadLodError(proxy, spec);
  TilesetHeader header;
  try {
    header = ReadTilesetHeader(spec->path, spec->crs);
  } catch (const InputError& error) {
    if (std::string(error.what()).rfind("proxy.crs", 0) == 0) throw InputError(proxy.file() + ": " + error.what());
    proxy.FailAt("path", error.what());
  }
  if (!proxy.Has("crs")) spec->crs = header.crs;
  if (!proxy.Has("offset_m")) spec->offset_m = header.default_offset_m;
}

// A DEM proxy's keys: its grid step and extent, no up axis, unit scale or LoD, and its
// georeference from the raster where the mission gives none (its CRS, its centre rounded).
void ReadDemProxy(const JsonReader& proxy, ProxySpec* spec) {
  RefuseKeys(proxy, {"up", "unit_scale", "lod"}, "does not apply to a DEM proxy (heights in its CRS): leave it out");
  if (proxy.Has("resolution_m")) {
    spec->resolution_m = proxy.Number("resolution_m");
    if (!(spec->resolution_m >= 0)) proxy.FailAt("resolution_m", "must be >= 0 (0 = the DEM's pixel)");
  }
  if (proxy.Has("extent")) {
    const std::vector<double> e = proxy.NumberList("extent");
    if (e.size() != 4 || !(e[0] < e[2]) || !(e[1] < e[3])) {
      proxy.FailAt("extent", "must be [min_x, min_y, max_x, max_y] in proxy.crs, min below max");
    }
    spec->extent = std::array<double, 4>{e[0], e[1], e[2], e[3]};
  }
  TakeFrameWhereMissing(proxy, spec, [&](const std::string& crs) { return ReadDemFrame(spec->path, crs); });
}

// An OSGB proxy's keys: its lod_error_m, no up axis, unit scale or LoD (metres, Z up), and its
// georeference from metadata.xml where the mission gives none (the SRS, or the UTM zone of an
// ENU origin, and the SRSOrigin rounded).
void ReadOsgbProxy(const JsonReader& proxy, ProxySpec* spec) {
  RefuseKeys(proxy, {"up", "unit_scale"}, "does not apply to an OSGB proxy (metres, Z up): leave it out");
  RefuseKeys(proxy, {"lod"}, "applies to CityJSON proxies; an OSGB proxy takes proxy.lod_error_m");
  ReadLodError(proxy, spec);
  TakeFrameWhereMissing(proxy, spec, [&](const std::string& crs) { return ReadOsgbFrame(spec->path, crs); });
}

// A point-cloud proxy's keys: how it is reconstructed, no up axis, unit scale or LoD, and its
// georeference from a LAS header where the mission gives none (its CRS, its bounds' centre).
void ReadPointCloudProxy(const JsonReader& proxy, ProxySpec* spec) {
  RefuseKeys(proxy, {"up", "unit_scale", "lod"}, "does not apply to a point-cloud proxy (Z up, in its CRS): leave it out");
  if (proxy.Has("reconstruction")) {
    const JsonReader reconstruction = proxy.Child("reconstruction");
    reconstruction.ExpectOnlyKeys({"method", "resolution_m", "drop_classes"});
    ReconstructionSpec& r = spec->reconstruction;
    r.method = reconstruction.String("method", r.method);
    if (!ReconstructionMethodFromName(r.method)) {
      reconstruction.FailAt("method", "= \"" + r.method + "\": must be \"alpha_wrap\", \"poisson\" or \"advancing_front\"");
    }
    if (reconstruction.Has("resolution_m")) r.resolution_m = reconstruction.Positive("resolution_m");
    if (r.resolution_m < kMinReconstructionResolutionM) {
      reconstruction.FailAt("resolution_m", "must be at least " + ShortJson(kMinReconstructionResolutionM) + " m");
    }
    if (reconstruction.Has("drop_classes")) {
      r.drop_classes.clear();
      for (double c : reconstruction.NumberList("drop_classes")) {
        if (c != std::floor(c) || c < 0 || c > 255) reconstruction.FailAt("drop_classes", "must list LAS classes, integers 0 to 255");
        r.drop_classes.push_back(static_cast<int>(c));
      }
    }
  }
  PointCloudFileInfo info;
  try {
    info = ReadPointCloudInfo(spec->path);
  } catch (const InputError& error) {
    proxy.FailAt("path", error.what());
  }
  if (info.compressed) {
    proxy.FailAt("path", "a LAZ file: Debian has no LASzip; convert it first (pdal translate in.laz out.las, or las2las)");
  }
  if (!proxy.Has("crs")) spec->crs = info.crs;
  if (!proxy.Has("offset_m") && info.format == PointCloudFormat::kLas && info.bounds) {
    const Eigen::Vector3d centre = info.bounds->center();
    spec->offset_m = Eigen::Vector3d(std::round(centre.x()), std::round(centre.y()), 0.0);
  }
}

// proxy.terrain: a DEM merged as ground, in the proxy's CRS.
TerrainSource ReadTerrain(const JsonReader& terrain, const fs::path& mission_dir, const ProxySpec& spec) {
  terrain.ExpectOnlyKeys({"path", "resolution_m", "margin_m"});
  TerrainSource source;
  const std::string relative = terrain.String("path");
  source.path = ResolveBeside(mission_dir, relative);
  if (!fs::exists(source.path)) terrain.FailAt("path", "DEM file not found: " + source.path.string());
  source.resolution_m = terrain.Number("resolution_m", 0.0);
  if (!(source.resolution_m >= 0)) terrain.FailAt("resolution_m", "must be >= 0 (0 = the DEM's pixel)");
  source.margin_m = terrain.Number("margin_m", source.margin_m);
  if (!(source.margin_m >= 0)) terrain.FailAt("margin_m", "must be >= 0");
  if (spec.crs.empty()) {
    terrain.Fail("a DEM merged as ground needs the proxy's CRS: give proxy.crs (and proxy.offset_m) so the DEM can be placed");
  }
  try {
    (void)ReadDemFrame(source.path, spec.crs);
  } catch (const InputError& error) {
    terrain.FailAt("path", error.what());
  }
  return source;
}

ProxySpec ReadProxy(const JsonReader& proxy, const fs::path& mission_dir) {
  proxy.ExpectOnlyKeys({"path", "format", "lod", "lod_error_m", "up", "unit_scale", "offset_m", "crs",
                        "allow_outside_files", "resolution_m", "extent", "terrain", "reconstruction"});
  ProxySpec spec;
  const std::string relative = proxy.String("path");
  if (relative.empty()) proxy.FailAt("path", "must not be empty");
  spec.path = ResolveBeside(mission_dir, relative);
  if (!fs::exists(spec.path)) proxy.FailAt("path", "mesh file not found: " + spec.path.string());
  try {
    CheckRegularFile(spec.path, "mesh file", kMaxMeshBytes);
  } catch (const InputError& error) {
    proxy.FailAt("path", error.what());
  }
  if (!std::ifstream(spec.path)) proxy.FailAt("path", "mesh file cannot be read: " + spec.path.string());
  const std::string format = proxy.String("format", "auto");
  const std::optional<MeshFormat> requested = MeshFormatFromName(format);
  if (!requested) {
    proxy.FailAt("format", "= \"" + format + "\": must be \"auto\", \"assimp\", \"cityjson\", \"3dtiles\", \"osgb\", \"dem\" or \"points\"");
  }
  try {
    spec.format = ResolveMeshFormat(spec.path, *requested);
  } catch (const InputError& error) {
    proxy.FailAt("path", error.what());
  }
  const std::string up = proxy.String("up", "z");
  if (up != "z" && up != "y") proxy.FailAt("up", "= \"" + up + "\": must be \"z\" or \"y\"");
  spec.up = up[0];
  if (proxy.Has("unit_scale")) {
    spec.unit_scale = proxy.Positive("unit_scale");
    // From micrometres to kilometres: anything else is a typo.
    if (spec.unit_scale < 1e-6 || spec.unit_scale > 1e3) {
      proxy.FailAt("unit_scale", "= " + ShortJson(proxy.value()["unit_scale"]) + ": must be in [1e-06, 1000]");
    }
  }
  spec.allow_outside_files = proxy.Bool("allow_outside_files", false);
  if (proxy.Has("offset_m")) spec.offset_m = proxy.Vector3("offset_m");
  spec.crs = proxy.String("crs", "");
  if (spec.format != MeshFormat::kTiles3d && spec.format != MeshFormat::kOsgb && proxy.Has("lod_error_m")) {
    proxy.FailAt("lod_error_m", "applies to 3D Tiles and OSGB proxies; " + spec.path.filename().string() + " is read as " +
                                    MeshFormatName(spec.format));
  }
  if (spec.format != MeshFormat::kPointCloud && proxy.Has("reconstruction")) {
    proxy.FailAt("reconstruction", "applies to point-cloud proxies (LAS, PLY points, pnts); " + spec.path.filename().string() +
                                       " is read as " + MeshFormatName(spec.format));
  }
  if (spec.format != MeshFormat::kDem) {
    for (const char* key : {"resolution_m", "extent"}) {
      if (proxy.Has(key)) {
        proxy.FailAt(key, std::string("applies to DEM proxies; ") + spec.path.filename().string() + " is read as " +
                              MeshFormatName(spec.format) + " (proxy.terrain merges a DEM as ground)");
      }
    }
  }
  if (spec.format == MeshFormat::kCityJson) {
    ReadCityJsonProxy(proxy, &spec);
  } else if (spec.format == MeshFormat::kTiles3d) {
    ReadTiles3dProxy(proxy, &spec);
  } else if (spec.format == MeshFormat::kDem) {
    ReadDemProxy(proxy, &spec);
  } else if (spec.format == MeshFormat::kOsgb) {
    ReadOsgbProxy(proxy, &spec);
  } else if (spec.format == MeshFormat::kPointCloud) {
    ReadPointCloudProxy(proxy, &spec);
  } else if (proxy.Has("lod")) {
    proxy.FailAt("lod", "applies to CityJSON proxies; " + spec.path.filename().string() + " is read by assimp" +
                            (format == "auto" ? " (proxy.format \"auto\": not a .city.json, nor .json of \"type\": \"CityJSON\")" : ""));
  }
  if (proxy.Has("terrain")) spec.terrain = ReadTerrain(proxy.Child("terrain"), mission_dir, spec);
  return spec;
}

Camera ReadCamera(const JsonReader& camera) {
  camera.ExpectOnlyKeys({"preset", "sensor_width_mm", "sensor_height_mm", "focal_length_mm",
                         "width_px", "height_px", "cx_px", "cy_px", "distortion", "name"});
  Camera result;
  if (camera.Has("preset")) {
    for (const char* key : {"sensor_width_mm", "sensor_height_mm", "focal_length_mm", "width_px", "height_px"}) {
      if (camera.Has(key)) camera.FailAt(key, "give either \"preset\" or an explicit camera, not both");
    }
    try {
      result = CameraPreset(camera.String("preset"));
    } catch (const InputError& error) {
      camera.FailAt("preset", error.what());
    }
  } else {
    auto millimetres = [&](const char* key, double limit) {
      const double value = camera.Positive(key);
      if (value > limit) {
        std::ostringstream message;
        message << "= " << ShortJson(camera.value()[key]) << ": must be in (0, " << limit << "] mm (docs/limits.md)";
        camera.FailAt(key, message.str());
      }
      return value;
    };
    auto pixels = [&](const char* key) {
      camera.InRange(key, kMinImageSidePx, kMaxImageSidePx, false);
      return camera.Integer(key);
    };
    // One after the other, so the first bad key in reading order is the one named.
    const double sensor_width_mm = millimetres("sensor_width_mm", kMaxSensorMm);
    const double sensor_height_mm = millimetres("sensor_height_mm", kMaxSensorMm);
    const double focal_length_mm = millimetres("focal_length_mm", kMaxFocalLengthMm);
    const int width_px = pixels("width_px");
    const int height_px = pixels("height_px");
    result = Camera::FromSensor(camera.String("name", "custom"), sensor_width_mm, sensor_height_mm, focal_length_mm,
                                width_px, height_px);
    const double image_pixels = double(result.width_px) * result.height_px;
    if (image_pixels > kMaxImagePixels) {
      std::ostringstream message;
      message << "= " << result.height_px << ": " << result.width_px << " x " << result.height_px << " = "
              << image_pixels / 1e6 << " Mpx per image; at most " << kMaxImagePixels / 1e6 << " Mpx (docs/limits.md)";
      camera.FailAt("height_px", message.str());
    }
  }
  if (camera.Has("cx_px")) result.cx_px = camera.InRange("cx_px", 0, result.width_px, false);
  if (camera.Has("cy_px")) result.cy_px = camera.InRange("cy_px", 0, result.height_px, false);
  if (camera.Has("distortion")) {
    const JsonReader distortion = camera.Child("distortion");
    distortion.ExpectOnlyKeys({"k1", "k2", "p1", "p2", "k3"});
    auto coefficient = [&](const char* key) {
      return distortion.Has(key) ? distortion.InRange(key, -kMaxDistortion, kMaxDistortion, false) : 0.0;
    };
    result.distortion = {coefficient("k1"), coefficient("k2"), coefficient("p1"), coefficient("p2"), coefficient("k3")};
  }
  return result;
}

Requirements ReadRequirements(const JsonReader& requirements) {
  requirements.ExpectOnlyKeys({"gsd_m", "side_overlap", "forward_overlap", "min_clearance_m"});
  Requirements result;
  // A number over the field's own limit is named with it before the +-1e8 m bound of every *_m
  // number (core/json_reader.h): "min_clearance_m = 1e+308: must be in (0, 100] m".
  auto above = [&](const char* key, double limit) {
    const nlohmann::json& object = requirements.value();
    return object.contains(key) && object.at(key).is_number() && object.at(key).get<double>() > limit;
  };
  if (above("gsd_m", 1.0) || (result.gsd_m = requirements.Positive("gsd_m")) > 1.0) {
    requirements.FailAt("gsd_m", "= " + ShortJson(requirements.value()["gsd_m"]) + ": must be at most 1 m (is it in metres?)");
  }
  if (result.gsd_m < kMinGsdM) {
    requirements.FailAt("gsd_m", "= " + ShortJson(requirements.value()["gsd_m"]) +
                                     ": must be at least 0.0001 m (0.1 mm; docs/limits.md)");
  }
  // Overlaps up to kMaxOverlap: at 0.999999 a strip would need a million photos per footprint.
  if (requirements.Has("side_overlap")) {
    result.side_overlap = requirements.InRange("side_overlap", 0, kMaxOverlap, false);
  }
  if (requirements.Has("forward_overlap")) {
    result.forward_overlap = requirements.InRange("forward_overlap", 0, kMaxOverlap, false);
  }
  if (requirements.Has("min_clearance_m")) {
    if (above("min_clearance_m", kMaxClearanceM) ||
        (result.min_clearance_m = requirements.Positive("min_clearance_m")) > kMaxClearanceM) {
      requirements.FailAt("min_clearance_m", "= " + ShortJson(requirements.value()["min_clearance_m"]) +
                                                 ": must be in (0, 100] m (docs/limits.md)");
    }
  }
  return result;
}

FlightSpec ReadFlight(const JsonReader& flight) {
  flight.ExpectOnlyKeys({"takeoff_m", "speed_mps", "transition_speed_mps", "acceleration_mps2",
                         "photo_stop_s", "no_fly", "min_altitude_m", "max_altitude_m", "battery_minutes",
                         "battery_reserve", "max_waypoints", "cost_alpha", "cost_beta", "cost_gamma",
                         "gimbal_pitch_min_deg", "gimbal_pitch_max_deg", "height_reference", "min_agl_m"});
  FlightSpec result;
  if (flight.Has("takeoff_m")) {
    // One site [x, y, z], or a list of sites [[x, y, z], ...].
    const nlohmann::json& value = flight.value()["takeoff_m"];
    if (value.is_array() && !value.empty() && value.front().is_array()) {
      CheckListSize(flight, "takeoff_m", 1000, "take-off sites");
      result.takeoff_sites_m = flight.Vector3List("takeoff_m");
    } else {
      result.takeoff_sites_m = {flight.Vector3("takeoff_m")};
    }
  }
  if (flight.Has("min_agl_m")) result.min_agl_m = flight.InRange("min_agl_m", 0, 500, false);
  if (flight.Has("speed_mps")) result.speed_mps = flight.InRange("speed_mps", 0.1, 25, false);
  if (flight.Has("transition_speed_mps")) result.transition_speed_mps = flight.InRange("transition_speed_mps", 0.1, 25, false);
  if (flight.Has("acceleration_mps2")) {
    result.acceleration_mps2 = flight.InRange("acceleration_mps2", kMinAccelerationMps2, kMaxAccelerationMps2, false);
  }
  if (flight.Has("photo_stop_s")) result.photo_stop_s = flight.InRange("photo_stop_s", 0, 60, false);
  if (flight.Has("no_fly")) {
    const JsonReader list = flight.Child("no_fly");
    list.ExpectArray();
    CheckListSize(flight, "no_fly", kMaxNoFlyVolumes, "volumes");
    for (size_t i = 0; i < list.Size(); ++i) {
      const JsonReader volume = list.Element(i);
      volume.ExpectOnlyKeys({"polygon_m", "z_min_m", "z_max_m"});
      NoFlyVolume spec;
      spec.polygon_m = ReadFootprint(volume, "polygon_m");
      spec.z_min_m = volume.Number("z_min_m");
      spec.z_max_m = volume.Number("z_max_m");
      if (!(spec.z_max_m > spec.z_min_m)) volume.FailAt("z_max_m", "must be greater than z_min_m");
      result.no_fly.push_back(spec);
    }
  }
  if (flight.Has("min_altitude_m")) {
    result.min_altitude_m = flight.InRange("min_altitude_m", -kMaxAltitudeM, kMaxAltitudeM, false);
  }
  result.max_altitude_m = flight.Has("max_altitude_m")
                              ? flight.InRange("max_altitude_m", -kMaxAltitudeM, kMaxAltitudeM, false)
                              : 120.0;
  if (result.min_altitude_m && !(*result.max_altitude_m > *result.min_altitude_m)) {
    flight.FailAt("max_altitude_m", "must be greater than min_altitude_m");
  }
  if (flight.Has("battery_minutes")) {
    result.battery_minutes = flight.Positive("battery_minutes");
    if (result.battery_minutes > kMaxBatteryMinutes) {
      flight.FailAt("battery_minutes", "= " + ShortJson(flight.value()["battery_minutes"]) +
                                           ": must be in (0, 180] (docs/limits.md)");
    }
  }
  if (flight.Has("battery_reserve")) result.battery_reserve = flight.InRange("battery_reserve", 0, 1, true);
  if (flight.Has("max_waypoints")) {
    flight.InRange("max_waypoints", 2, 1e6, false);
    result.max_waypoints = flight.Integer("max_waypoints");
  }
  if (flight.Has("cost_alpha")) result.cost_alpha = flight.InRange("cost_alpha", 0, 1e6, false);
  if (flight.Has("cost_beta")) result.cost_beta = flight.InRange("cost_beta", 0, 1e6, false);
  if (flight.Has("cost_gamma")) result.cost_gamma = flight.InRange("cost_gamma", 0, 1e6, false);
  if (flight.Has("gimbal_pitch_min_deg")) result.gimbal_pitch_min_deg = flight.InRange("gimbal_pitch_min_deg", -120, 0, false);
  if (flight.Has("gimbal_pitch_max_deg")) result.gimbal_pitch_max_deg = flight.InRange("gimbal_pitch_max_deg", 0, 90, false);
  const std::string height = flight.String("height_reference", "relative");
  if (height == "relative") result.height_reference = HeightReference::kRelativeToTakeoff;
  else if (height == "egm96") result.height_reference = HeightReference::kEgm96;
  else if (height == "ellipsoid") result.height_reference = HeightReference::kEllipsoid;
  else flight.FailAt("height_reference", "= \"" + height + "\": must be relative, egm96 or ellipsoid");
  return result;
}

// A non-empty list of non-empty names.
std::vector<std::string> ReadNames(const JsonReader& list) {
  list.ExpectArray();
  if (list.Size() == 0) list.Fail("must list at least one name");
  std::vector<std::string> names;
  for (size_t i = 0; i < list.Size(); ++i) {
    const JsonReader name = list.Element(i);
    if (!name.value().is_string() || name.value().get<std::string>().empty()) {
      name.Fail("= " + ShortJson(name.value()) + ": must be a non-empty string");
    }
    names.push_back(name.value().get<std::string>());
  }
  return names;
}

EvaluationTargetSpec ReadEvaluationTarget(const JsonReader& target) {
  target.ExpectObject();
  target.ExpectOnlyKeys({"groups", "materials", "region_m", "normal", "normal_max_angle_deg", "all"});
  EvaluationTargetSpec result;
  if (target.Has("groups")) result.groups = ReadNames(target.Child("groups"));
  if (target.Has("materials")) result.materials = ReadNames(target.Child("materials"));
  if (target.Has("region_m")) {
    CheckListSize(target, "region_m", kMaxPolygonPoints, "points");
    result.region_m = target.Vector2List("region_m");
    if (result.region_m.size() < 3) target.FailAt("region_m", "needs at least 3 [x, y] points");
    double twice_area = 0;
    for (size_t i = 0; i < result.region_m.size(); ++i) {
      const Eigen::Vector2d& a = result.region_m[i];
      const Eigen::Vector2d& b = result.region_m[(i + 1) % result.region_m.size()];
      twice_area += a.x() * b.y() - b.x() * a.y();
    }
    if (!(std::abs(twice_area) > 1e-9)) target.FailAt("region_m", "encloses no area (collinear or repeated points)");
  }
  if (target.Has("normal")) {
    const Eigen::Vector3d normal = target.Vector3("normal");
    if (!(normal.norm() > 0)) target.FailAt("normal", "= [0, 0, 0]: must not be the zero vector");
    result.normal = normal.normalized();
  }
  if (target.Has("normal_max_angle_deg")) {
    if (!result.normal) target.FailAt("normal_max_angle_deg", "applies to evaluation.target.normal, which is not given");
    result.normal_max_angle_deg = target.InRange("normal_max_angle_deg", 0, 180, false);
    if (!(result.normal_max_angle_deg > 0)) target.FailAt("normal_max_angle_deg", "= 0: must be greater than 0");
  }
  result.all = target.Bool("all", false);
  if (result.Empty()) {
    target.Fail("selects nothing: give groups, materials, region_m, normal or \"all\": true (or leave the key out)");
  }
  return result;
}

EvaluationSpec ReadEvaluation(const JsonReader& evaluation) {
  evaluation.ExpectOnlyKeys({"max_incidence_deg", "min_views", "gsd_tolerance", "min_parallax_deg",
                             "region_margin_m", "samples_per_m2", "target"});
  EvaluationSpec result;
  if (evaluation.Has("max_incidence_deg")) result.max_incidence_deg = evaluation.InRange("max_incidence_deg", 0, 90, false);
  if (evaluation.Has("min_views")) {
    evaluation.InRange("min_views", 1, 100, false);
    result.min_views = evaluation.Integer("min_views");
  }
  if (evaluation.Has("gsd_tolerance")) result.gsd_tolerance = evaluation.InRange("gsd_tolerance", 0, 10, false);
  if (evaluation.Has("min_parallax_deg")) result.min_parallax_deg = evaluation.InRange("min_parallax_deg", 0, 90, false);
  if (evaluation.Has("region_margin_m")) result.region_margin_m = evaluation.InRange("region_margin_m", 0, 1e4, false);
  if (evaluation.Has("samples_per_m2")) {
    // 1e4 per m2 is a sample every centimetre: finer is minutes of work for no better number.
    result.samples_per_m2 = evaluation.Positive("samples_per_m2");
    if (result.samples_per_m2 > 1e4) {
      evaluation.FailAt("samples_per_m2", "= " + ShortJson(evaluation.value()["samples_per_m2"]) + ": must be in (0, 10000]");
    }
  }
  if (evaluation.Has("target")) result.target = ReadEvaluationTarget(evaluation.Child("target"));
  return result;
}

}  // namespace

Mission ParseMission(const json& document, const fs::path& file) {
  const std::string name = file.string();
  const JsonReader root(document, name);
  root.ExpectOnlyKeys({"proxy", "camera", "requirements", "objects", "flight", "evaluation", "run",
                       "ortho", "name", "description", "version"});
  Mission mission;
  mission.file = fs::absolute(file).lexically_normal();
  mission.raw = document;
  mission.proxy = ReadProxy(root.Child("proxy"), mission.file.parent_path());
  mission.camera = ReadCamera(root.Child("camera"));
  mission.requirements = ReadRequirements(root.Child("requirements"));
  const JsonReader objects = root.Child("objects");
  objects.ExpectArray();
  if (objects.Size() == 0) objects.Fail("must list at least one object (use {\"type\": \"auto\"} to extract them)");
  CheckListSize(root, "objects", kMaxObjects, "objects");
  for (size_t i = 0; i < objects.Size(); ++i) {
    mission.objects.push_back(ReadObject(objects.Element(i), static_cast<int>(i)));
  }
  {
    // The stand-off every strip is flown at: farther than kMaxStandOffM is a unit mistake in the
    // camera or the GSD, and its rays and footprints would overflow the ray caster's bounds.
    const double stand_off_m = mission.StandOffDistanceM();
    if (!(stand_off_m <= kMaxStandOffM)) {
      std::ostringstream message;
      message << "= " << mission.requirements.gsd_m << ": the stand-off d = f_px x GSD = " << stand_off_m
              << " m (f_px " << mission.camera.FocalPx() << "); at most " << kMaxStandOffM
              << " m: check the camera's focal_length_mm and sensor size, or the GSD (docs/limits.md)";
      root.Child("requirements").FailAt("gsd_m", message.str());
    }
  }
  if (root.Has("flight")) mission.flight = ReadFlight(root.Child("flight"));
  // proxy.crs must be a usable CRS and give the absolute heights flight.height_reference asks for
  // (core/georeference.h); relative heights work with any projected CRS.
  if (!mission.proxy.crs.empty()) {
    const HeightReference height = mission.flight.height_reference;
    try {
      CheckGeoreference(mission.proxy.crs, mission.proxy.offset_m,
                        height == HeightReference::kEgm96       ? AbsoluteHeight::kEgm96
                        : height == HeightReference::kEllipsoid ? AbsoluteHeight::kEllipsoid
                                                                : AbsoluteHeight::kNone);
    } catch (const InputError& error) {
      throw InputError(name + ": " + error.what());
    }
  }
  if (root.Has("evaluation")) mission.evaluation = ReadEvaluation(root.Child("evaluation"));
  for (const char* label : {"name", "description", "version"}) {
    if (root.Has(label)) root.String(label);  // must be a string
  }
  // The stages' sections are checked here too, so no command starts work on a mission whose later
  // stage would refuse it: `run` with the function `nook run` reads it with; `ortho` must be an
  // object here and its keys are checked by ReadOrthoOptions (ortho/ortho.h, `nook validate`).
  if (root.Has("run")) {
    mission.run = document["run"];
    ReadRunSpec(mission.run, name);
  }
  if (root.Has("ortho")) {
    root.Child("ortho").ExpectObject();
    mission.ortho = document["ortho"];
  }
  return mission;
}

Mission LoadMission(const fs::path& file) {
  return ParseMission(ReadJsonFile(file, "mission file", kMaxMissionBytes), file);
}

}  // namespace nook
