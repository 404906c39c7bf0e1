#include "core/tiles3d.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"
#include "core/georeference.h"
#include "core/json_file.h"
#include "core/json_reader.h"
#include "core/limits.h"
#include "core/logging.h"
#include "core/point_cloud.h"
#include "core/surface_reconstruction.h"
#include "core/model_files.h"
#include "core/scene_import.h"
#include "core/tile_formats.h"

namespace nook {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegreesPerRadian = 180.0 / kPi;
// A tileset's centre farther than this from the ellipsoid is not on the Earth: a tileset in a
// local frame (no ECEF placement), or a broken transform.
constexpr double kMaxCentreHeightM = 100000.0;

// "<file>: <path>: <message>", or "<file>: <path> = <value>: ..." as JsonReader writes them.
[[noreturn]] void Fail(const std::string& file, const std::string& path, const std::string& message) {
  if (path.empty()) throw InputError(file + ": " + message);
  throw InputError(file + ": " + path + (message.rfind("= ", 0) == 0 ? " " : ": ") + message);
}

std::string Lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

std::string Index(const std::string& path, const char* list, size_t i) {
  return path + "." + list + "[" + std::to_string(i) + "]";
}

// WGS84 geodetic -> ECEF, closed form (only for a region's centre, which the tileset gives in
// radians; every vertex goes through PROJ).
Eigen::Vector3d EcefFromGeodetic(double latitude_rad, double longitude_rad, double height_m) {
  constexpr double a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f);
  const double n = a / std::sqrt(1 - e2 * std::sin(latitude_rad) * std::sin(latitude_rad));
  return Eigen::Vector3d((n + height_m) * std::cos(latitude_rad) * std::cos(longitude_rad),
                         (n + height_m) * std::cos(latitude_rad) * std::sin(longitude_rad),
                         (n * (1 - e2) + height_m) * std::sin(latitude_rad));
}

// `count` finite numbers at tile[key].
std::vector<double> Numbers(const json& value, size_t count, const std::string& file, const std::string& path) {
  if (!value.is_array() || value.size() != count) {
    Fail(file, path, "= " + ShortJson(value) + ": must be an array of " + std::to_string(count) + " numbers");
  }
  std::vector<double> numbers;
  for (size_t i = 0; i < count; ++i) {
    if (!value[i].is_number() || !std::isfinite(value[i].get<double>())) {
      Fail(file, path + "[" + std::to_string(i) + "]", "= " + ShortJson(value[i]) + ": must be a finite number");
    }
    numbers.push_back(value[i].get<double>());
  }
  return numbers;
}

// A tile's `transform` (4x4, column major; identity when absent): affine, its translation within
// the CRS limit.
Eigen::Matrix4d TileTransform(const json& tile, const std::string& file, const std::string& path) {
  const auto found = tile.find("transform");
  if (found == tile.end()) return Eigen::Matrix4d::Identity();
  const std::vector<double> numbers = Numbers(*found, 16, file, path + ".transform");
  const Eigen::Matrix4d transform = Eigen::Map<const Eigen::Matrix4d>(numbers.data());  // column major, as Eigen
  if (transform.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
    Fail(file, path + ".transform", "is not affine: its last row (elements 3, 7, 11, 15) must be 0 0 0 1");
  }
  if (transform.topRightCorner<3, 1>().cwiseAbs().maxCoeff() > kMaxCrsCoordinateM) {
    Fail(file, path + ".transform", "translation beyond +-1e8 m (docs/limits.md)");
  }
  return transform;
}

// What a tileset JSON holds at the top, checked.
struct TilesetFile {
  fs::path path;
  std::string version;
  bool gltf_y_up = true;  // asset.gltfUpAxis (Cesium's 1.0 extension): "Y" (default) or "Z"
};

TilesetFile CheckTileset(const json& document, const fs::path& path) {
  const std::string file = path.string();
  if (!document.is_object()) Fail(file, "", "not a 3D Tiles tileset (the top level is not an object)");
  const auto asset = document.find("asset");
  if (asset == document.end() || !asset->is_object()) Fail(file, "asset", "missing: not a 3D Tiles tileset");
  const auto version = asset->find("version");
  if (version == asset->end() || !version->is_string()) Fail(file, "asset.version", "must be the 3D Tiles version (a string)");
  TilesetFile tileset{path, version->get<std::string>()};
  if (tileset.version.rfind("1.", 0) != 0 && tileset.version != "0.0") {
    Fail(file, "asset.version", "= \"" + tileset.version + "\": 3D Tiles 1.0 and 1.1 are read");
  }
  const auto up = asset->find("gltfUpAxis");
  if (up != asset->end()) {
    if (*up != "Y" && *up != "Z") Fail(file, "asset.gltfUpAxis", "= " + ShortJson(*up) + ": \"Y\" and \"Z\" are read");
    tileset.gltf_y_up = *up == "Y";
  }
  const auto root = document.find("root");
  if (root == document.end() || !root->is_object()) Fail(file, "root", "missing: a tileset has a root tile (an object)");
  return tileset;
}

// The centre of a bounding volume as latitude/longitude (degrees), height and ECEF.
struct Centre {
  double latitude_deg = 0, longitude_deg = 0, height_m = 0;
  Eigen::Vector3d ecef_m = Eigen::Vector3d::Zero();
};

Centre CentreOf(const Eigen::Vector3d& ecef_m) {
  const GeodeticPoint point = GeodeticFromEcef(ecef_m);
  return {point.latitude_deg, point.longitude_deg, point.ellipsoidal_height_m, ecef_m};
}

Centre BoundingVolumeCentre(const json& tile, const Eigen::Matrix4d& ecef_from_tile, const std::string& file) {
  const auto volume = tile.find("boundingVolume");
  if (volume == tile.end() || !volume->is_object()) Fail(file, "root.boundingVolume", "missing (every tile has one)");
  if (volume->contains("region")) {
    // Radians and metres on WGS84, not transformed (the specification's "Region").
    const std::vector<double> r = Numbers((*volume)["region"], 6, file, "root.boundingVolume.region");
    const double west = r[0], south = r[1], north = r[3];
    double east = r[2];
    if (!(std::abs(west) <= kPi && std::abs(east) <= kPi && south >= -kPi / 2 && north <= kPi / 2 && south <= north)) {
      Fail(file, "root.boundingVolume.region", "= " + ShortJson((*volume)["region"]) +
                                                  ": must be [west, south, east, north, min height, max height] in "
                                                  "radians (longitudes in [-pi, pi], latitudes in [-pi/2, pi/2])");
    }
    if (east < west) east += 2 * kPi;  // across the antimeridian
    Centre centre;
    centre.latitude_deg = (south + north) / 2 * kDegreesPerRadian;
    centre.longitude_deg = std::remainder((west + east) / 2 * kDegreesPerRadian, 360.0);
    centre.height_m = (r[4] + r[5]) / 2;
    centre.ecef_m = EcefFromGeodetic((south + north) / 2, (west + east) / 2, centre.height_m);
    return centre;
  }
  for (const auto& [key, count] : {std::pair{"box", 12}, std::pair{"sphere", 4}}) {
    if (!volume->contains(key)) continue;
    const std::vector<double> v = Numbers((*volume)[key], count, file, std::string("root.boundingVolume.") + key);
    return CentreOf((ecef_from_tile * Eigen::Vector4d(v[0], v[1], v[2], 1)).head<3>());
  }
  Fail(file, "root.boundingVolume", "must have a region, box or sphere (other bounding volumes are not read)");
}

// Finds the top-level "asset" (with a "version") and "root" objects without building the
// document; stops when both are seen.
class TilesetKeys : public json::json_sax_t {
 public:
  bool has_asset_version = false, has_root = false;

  bool null() override { return Value(); }
  bool boolean(bool) override { return Value(); }
  bool number_integer(number_integer_t) override { return Value(); }
  bool number_unsigned(number_unsigned_t) override { return Value(); }
  bool number_float(number_float_t, const string_t&) override { return Value(); }
  bool string(string_t&) override {
    if (depth_ == 2 && in_asset_ && key_ == "version") has_asset_version = true;
    return Value() && !(has_asset_version && has_root);
  }
  bool binary(binary_t&) override { return Value(); }
  bool start_object(std::size_t) override {
    if (depth_ == 1 && key_ == "root") has_root = true;
    if (depth_ == 1) in_asset_ = key_ == "asset";
    ++depth_;
    key_.clear();
    return !(has_asset_version && has_root);
  }
  bool key(string_t& key) override {
    key_ = key;
    return true;
  }
  bool end_object() override { return Close(); }
  bool start_array(std::size_t) override {
    if (depth_ == 1) in_asset_ = false;
    ++depth_;
    key_.clear();
    return true;
  }
  bool end_array() override { return Close(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }

 private:
  bool Value() {
    key_.clear();
    return true;
  }
  bool Close() {
    --depth_;
    key_.clear();
    return true;
  }
  int depth_ = 0;
  bool in_asset_ = false;
  std::string key_;
};

bool IsLoneB3dm(const fs::path& path) { return Lower(path.extension().string()) == ".b3dm"; }

// A lone b3dm's centre: its ECEF bounding box's (it has no tileset to say where it is).
Centre LoneB3dmCentre(const fs::path& path) {
  const std::string bytes = ReadFile(path, kMaxMeshBytes);
  const B3dmTile tile = ParseB3dm(bytes, path.string());
  const Eigen::Vector3d rtc = tile.rtc_center.value_or(Eigen::Vector3d::Zero());
  SceneFrame frame;
  frame.point = [&](const Eigen::Vector3d& p) { return Eigen::Vector3d(Eigen::Vector3d(p.x(), -p.z(), p.y()) + rtc); };
  const ImportedScene scene = ImportSceneBytes(tile.glb, "glb", path, true, frame);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const Eigen::Vector3d& p : scene.positions_in_frame) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (scene.positions_in_frame.empty()) throw InputError(path.string() + ": the b3dm holds no vertices");
  return CentreOf((lo + hi) / 2);
}

// Reads the tile tree into a mesh in the proxy frame.
class TilesetReader {
 public:
  // A tile's content, resolved to a file and told by its first bytes.
  struct Content {
    fs::path path;          // absolute, normal
    std::string where;      // "<tileset>: root.children[0].content.uri \"a.b3dm\"", for messages
    TileContentType type;
    bool gltf_json;         // a .gltf (JSON content that is not a tileset)
  };

  TilesetReader(const fs::path& root, const MeshLoadOptions& options, const Georeference& georeference,
                const Eigen::Vector3d& centre_ecef_m, Tiles3dReport* report)
      : root_folder_(fs::absolute(root).lexically_normal().parent_path()),
        options_(options),
        georeference_(georeference),
        report_(report) {
    // Normals turn with the local frame at the centre: across a tileset of a few km the frame's
    // rotation changes by hundredths of a degree.
    const Content centre{root, root.string() + ": the tileset's centre", TileContentType::kJson, false};
    const Eigen::Vector3d at_centre = ProxyFromEcef(centre_ecef_m, centre);
    for (int k = 0; k < 3; ++k) {
      local_from_ecef_.col(k) = ProxyFromEcef(centre_ecef_m + Eigen::Vector3d::Unit(k), centre) - at_centre;
    }
  }

  // Walks a tileset file in a tile's place (the root, or a tile whose content is this file).
  // `referrer`: where it is referred to from ("" for the root), for messages.
  void WalkTileset(const fs::path& path, const Eigen::Matrix4d& ecef_from_parent, const std::string& referrer) {
    // Compared by their canonical paths (a link or "./a.json" is the same file); named as written.
    const fs::path canonical = fs::weakly_canonical(fs::absolute(path));
    const fs::path named = fs::absolute(path).lexically_normal();
    if (std::find(stack_.begin(), stack_.end(), canonical) != stack_.end()) {
      std::string chain;
      for (const fs::path& tileset : named_stack_) chain += Relative(tileset) + " -> ";
      throw InputError(referrer + ": refers back to " + named.string() + ": a cycle of external tilesets (" + chain +
                       Relative(named) + ")");
    }
    if (static_cast<int>(stack_.size()) >= kMaxTilesetNesting) {
      throw InputError(referrer + ": external tilesets nested more than " + std::to_string(kMaxTilesetNesting) +
                       " deep; at most that many are read (docs/limits.md)");
    }
    if (!referrer.empty() && ++report_->external_tilesets > static_cast<int>(kMaxExternalTilesets)) {
      throw InputError(referrer + ": more than " + std::to_string(kMaxExternalTilesets) +
                       " external tilesets followed; at most that many are read (docs/limits.md)");
    }
    auto cached = documents_.find(canonical);
    if (cached == documents_.end()) {
      try {
        json document = ReadJsonFile(path, "tileset file", kMaxTilesetBytes);
        const TilesetFile tileset = CheckTileset(document, path);
        cached = documents_.emplace(canonical, std::pair{std::move(document), tileset}).first;
      } catch (const InputError& error) {
        if (referrer.empty()) throw;
        throw InputError(referrer + ": " + error.what());
      }
    }
    ++report_->tilesets;
    stack_.push_back(canonical);
    named_stack_.push_back(named);
    WalkTile(cached->second.first["root"], "root", cached->second.second, ecef_from_parent, Refine::kReplace);
    stack_.pop_back();
    named_stack_.pop_back();
  }

  // Walks a lone b3dm as the one content of a tile without transform.
  void ReadLoneContent(const fs::path& path) {
    ++report_->tiles;
    const Content content{fs::absolute(path).lexically_normal(), "", TileContentType::kB3dm, false};
    ReadGeometry(content, TilesetFile{path, "1.0"}, Eigen::Matrix4d::Identity());
  }

  // The mesh: vertices relative to their bounding box's centre rounded to whole metres.
  Mesh Finish(const fs::path& path) {
    if (mesh_.materials.empty()) mesh_.materials.push_back(Material{"default"});
    if (!has_normals_) mesh_.normals.clear();
    if (!has_uvs_) mesh_.uvs.clear();
    if (!has_colors_) mesh_.colors.clear();
    Mesh points = ReconstructPoints(path);
    if (mesh_.triangles.empty() && points.triangles.empty()) {
      throw InputError(path.string() + ": no content holds triangles (" + report_->BriefReport() + ")");
    }
    if (mesh_.triangles.empty()) return points;
    PlaceVertices(positions_, options_.orient_outward, path.filename().string(), &mesh_);
    if (!points.triangles.empty()) AppendMesh(points, &mesh_);
    return std::move(mesh_);
  }

 private:
  enum class Refine { kAdd, kReplace };
  std::vector<Eigen::Vector3d> cloud_points_;  // pnts contents, proxy frame

  std::string Relative(const fs::path& path) const {
    const fs::path relative = path.lexically_relative(root_folder_);
    return relative.empty() ? path.generic_string() : relative.generic_string();
  }

  void WalkTile(const json& tile, const std::string& path, const TilesetFile& tileset, const Eigen::Matrix4d& ecef_from_parent,
                Refine inherited) {
    const std::string file = tileset.path.string();
    if (++report_->tiles > static_cast<int>(kMaxTiles)) {
      Fail(file, path, "more than " + std::to_string(kMaxTiles) + " tiles visited; at most that many are read (docs/limits.md)");
    }
    if (!tile.is_object()) Fail(file, path, "must be a tile (an object)");
    if (tile.contains("implicitTiling") ||
        (tile.contains("extensions") && tile["extensions"].is_object() && tile["extensions"].contains("3DTILES_implicit_tiling"))) {
      Fail(file, path, "implicit tiling (3D Tiles 1.1 implicitTiling, 3DTILES_implicit_tiling) is not read; convert the "
                       "tileset to explicit tiles (3d-tiles-tools)");
    }
    const Eigen::Matrix4d ecef_from_tile = ecef_from_parent * TileTransform(tile, file, path);
    Refine refine = inherited;
    if (const auto found = tile.find("refine"); found != tile.end()) {
      const std::string value = found->is_string() ? Lower(found->get<std::string>()) : "";
      if (value != "add" && value != "replace") Fail(file, path + ".refine", "= " + ShortJson(*found) + ": must be \"ADD\" or \"REPLACE\"");
      refine = value == "add" ? Refine::kAdd : Refine::kReplace;
    }
    std::optional<double> geometric_error;
    if (const auto found = tile.find("geometricError"); found != tile.end()) {
      if (!found->is_number() || !(found->get<double>() >= 0)) {
        Fail(file, path + ".geometricError", "= " + ShortJson(*found) + ": must be a number >= 0");
      }
      geometric_error = found->get<double>();
    }
    std::vector<Content> contents;
    if (tile.contains("content")) contents.push_back(Resolve(tile["content"], path + ".content", tileset));
    if (tile.contains("contents")) {
      const json& list = tile["contents"];
      if (!list.is_array()) Fail(file, path + ".contents", "must be an array of contents");
      for (size_t i = 0; i < list.size(); ++i) contents.push_back(Resolve(list[i], Index(path, "contents", i), tileset));
    }
    const json* children = nullptr;
    if (const auto found = tile.find("children"); found != tile.end()) {
      if (!found->is_array()) Fail(file, path + ".children", "must be an array of tiles");
      children = &*found;
    }
    const bool has_geometry = std::any_of(contents.begin(), contents.end(), [](const Content& c) { return c.type != TileContentType::kJson || c.gltf_json; });
    // The first tile with content fine enough ends the descent; a tile without content (or with
    // only an external tileset) leaves it to the tiles below.
    const bool stop = options_.lod_error_m && geometric_error && *geometric_error <= *options_.lod_error_m && has_geometry;
    if (stop && children && !children->empty()) ++report_->tiles_stopped_by_lod;
    const bool leaf = stop || !children || children->empty();
    for (const Content& content : contents) {
      if (content.type == TileContentType::kJson && !content.gltf_json) {
        WalkTileset(content.path, ecef_from_tile, content.where);
      } else if (leaf || refine == Refine::kAdd) {
        ReadGeometry(content, tileset, ecef_from_tile);
      } else {
        ++report_->replaced_contents;
      }
    }
    if (stop || !children) return;
    for (size_t i = 0; i < children->size(); ++i) {
      WalkTile((*children)[i], Index(path, "children", i), tileset, ecef_from_tile, refine);
    }
  }

  Content Resolve(const json& content, const std::string& path, const TilesetFile& tileset) {
    const std::string file = tileset.path.string();
    if (!content.is_object()) Fail(file, path, "must be a content (an object with a uri)");
    const char* key = content.contains("uri") ? "uri" : content.contains("url") ? "url" : nullptr;  // url: 1.0 drafts
    if (!key) Fail(file, path + ".uri", "missing");
    const std::string where = path + "." + key;
    const json& value = content[key];
    if (!value.is_string() || value.get<std::string>().empty()) Fail(file, where, "= " + ShortJson(value) + ": must be a file name");
    std::string uri = value.get<std::string>();
    if (uri.find("://") != std::string::npos || uri.rfind("data:", 0) == 0) {
      Fail(file, where, "= " + ShortJson(value) + ": only files beside the tileset are read (no URLs, no data: URIs)");
    }
    uri = uri.substr(0, uri.find_first_of("?#"));  // a query or fragment names no file
    std::string relative = PercentDecode(uri);
    if (relative.find('\0') != std::string::npos) Fail(file, where, "contains a NUL character");
    for (char& c : relative) if (c == '\\') c = '/';
    const fs::path folder = tileset.path.parent_path().empty() ? fs::path(".") : tileset.path.parent_path();
    const fs::path resolved = fs::absolute(fs::path(relative).is_absolute() ? fs::path(relative) : folder / relative).lexically_normal();
    const std::string named = file + ": " + where + " " + json(value).dump();
    if (!options_.allow_outside_files && !IsInsideFolder(resolved, root_folder_)) {
      throw InputError(named + ": lies outside the tileset's folder " + root_folder_.string() +
                       "; refused (set proxy.allow_outside_files: true to allow it)");
    }
    try {
      CheckRegularFile(resolved, "tile content", kMaxMeshBytes);
    } catch (const InputError& error) {
      throw InputError(named + ": " + error.what());
    }
    char first[16] = {};
    std::ifstream in(resolved, std::ios::binary);
    in.read(first, sizeof first);
    const TileContentType type = SniffTileContent(std::string_view(first, static_cast<size_t>(in.gcount())));
    if (type == TileContentType::kUnknown) {
      throw InputError(named + ": " + resolved.string() +
                       ": not a tile content read here (b3dm, glb, gltf, pnts, a tileset JSON; i3dm and cmpt are skipped)");
    }
    return Content{resolved, named, type, type == TileContentType::kJson && Lower(resolved.extension().string()) == ".gltf"};
  }

  // A pnts content's points, through the tile transforms to ECEF and then to the proxy frame,
  // gathered for one reconstruction of all of them (Finish).
  void ReadPoints(const Content& content, const Eigen::Matrix4d& ecef_from_tile) {
    try {
      const std::string bytes = ReadFile(content.path, kMaxMeshBytes);
      const PntsTile tile = ParsePnts(bytes, content.path.string());
      for (const Eigen::Vector3d& p : tile.positions) {
        cloud_points_.push_back(ProxyFromEcef((ecef_from_tile * p.homogeneous()).head<3>(), content));
      }
      ++report_->contents_read["pnts"];
      report_->points += static_cast<int>(tile.positions.size());
      if (cloud_points_.size() > static_cast<size_t>(kMaxPointCloudPoints)) {
        throw InputError("more than " + std::to_string(kMaxPointCloudPoints) + " points in the tileset's pnts contents (docs/limits.md)");
      }
    } catch (const InputError& error) {
      if (content.where.empty()) throw;
      throw InputError(content.where + ": " + error.what());
    }
  }

  // The pnts contents' surface (proxy.reconstruction), its own group "points".
  Mesh ReconstructPoints(const fs::path& path) {
    if (cloud_points_.empty()) return Mesh();
    PointCloud cloud;
    Eigen::Vector3d lo = cloud_points_.front(), hi = lo;
    for (const Eigen::Vector3d& p : cloud_points_) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    cloud.origin_m = (0.5 * (lo + hi)).array().round().matrix();
    cloud.positions.reserve(cloud_points_.size());
    for (const Eigen::Vector3d& p : cloud_points_) cloud.positions.push_back((p - cloud.origin_m).cast<float>());
    const ReconstructionSpec& spec = options_.reconstruction;
    ReconstructionOptions reconstruction;
    reconstruction.method = ReconstructionMethodFromName(spec.method).value_or(ReconstructionMethod::kAlphaWrap);
    reconstruction.resolution_m = spec.resolution_m;
    reconstruction.source = path.string() + " (pnts contents)";
    ReconstructionReport report;
    Mesh mesh = ReconstructSurface(cloud, reconstruction, &report);
    for (std::string& group : mesh.groups) group = "points";
    report_->point_triangles = mesh.NumTriangles();
    NOOK_LOG(kInfo) << path.filename().string() << ": pnts contents: " << report.BriefReport();
    return mesh;
  }

  void ReadGeometry(const Content& content, const TilesetFile& tileset, const Eigen::Matrix4d& ecef_from_tile) {
    const std::string type = content.gltf_json ? "gltf" : TileContentTypeName(content.type);
    if (content.type == TileContentType::kPnts) {
      ReadPoints(content, ecef_from_tile);
      return;
    }
    if (content.type == TileContentType::kI3dm || content.type == TileContentType::kCmpt) {
      ++report_->contents_skipped[type];
      return;
    }
    try {
      std::string bytes;
      B3dmTile b3dm;
      if (content.type == TileContentType::kB3dm || content.type == TileContentType::kGlb) {
        bytes = ReadFile(content.path, kMaxMeshBytes);
        if (content.type == TileContentType::kB3dm) {
          b3dm = ParseB3dm(bytes, content.path.string());
        } else {
          b3dm.glb = bytes;
        }
      }
      // The specification's order: glTF node transforms (assimp's), y up -> z up, RTC_CENTER, the
      // tile transforms.
      Eigen::Matrix4d tile_from_gltf = Eigen::Matrix4d::Identity();
      if (tileset.gltf_y_up) tile_from_gltf.topLeftCorner<3, 3>() << 1, 0, 0, 0, 0, -1, 0, 1, 0;
      if (b3dm.rtc_center) tile_from_gltf.topRightCorner<3, 1>() = *b3dm.rtc_center;
      const Eigen::Matrix4d ecef_from_gltf = ecef_from_tile * tile_from_gltf;
      SceneFrame frame;
      frame.point = [&](const Eigen::Vector3d& p) { return ProxyFromEcef((ecef_from_gltf * p.homogeneous()).head<3>(), content); };
      frame.normal = (local_from_ecef_ * ecef_from_gltf.topLeftCorner<3, 3>()).inverse().transpose();
      ImportedScene scene = content.type == TileContentType::kJson
                                ? ImportSceneFile(content.path, options_.allow_outside_files, frame)
                                : ImportSceneBytes(b3dm.glb, "glb", content.path, options_.allow_outside_files, frame);
      Append(std::move(scene), Relative(content.path), type, b3dm.rtc_center.has_value(), content);
    } catch (const InputError& error) {
      if (content.where.empty()) throw;  // a lone b3dm: the message names it
      throw InputError(content.where + ": " + error.what());
    }
  }

  Eigen::Vector3d ProxyFromEcef(const Eigen::Vector3d& ecef_m, const Content& content) const {
    // ECEF coordinates are within 6.4e6 m of the Earth's centre; PROJ is not asked about others.
    if (!ecef_m.allFinite() || ecef_m.cwiseAbs().maxCoeff() > kMaxCrsCoordinateM) {
      std::ostringstream message;
      message << content.path.string() << ": a vertex at ECEF (" << ecef_m.x() << ", " << ecef_m.y() << ", " << ecef_m.z()
              << "): " << (ecef_m.allFinite() ? "beyond +-1e8 m (docs/limits.md)" : "not a finite number");
      throw InputError(message.str());
    }
    try {
      return georeference_.FromEcef(ecef_m);
    } catch (const InputError&) {
      throw;
    } catch (const Error&) {
      std::ostringstream message;
      message.precision(12);
      message << content.path.string() << ": a vertex at ECEF (" << ecef_m.x() << ", " << ecef_m.y() << ", " << ecef_m.z()
              << ") cannot be converted to " << georeference_.crs() << " (outside its domain)";
      throw InputError(message.str());
    }
  }

  int GroupIndex(const std::string& name) {
    auto [it, inserted] = groups_.emplace(name, static_cast<int>(mesh_.groups.size()));
    if (inserted) mesh_.groups.push_back(name);
    return it->second;
  }

  void Append(ImportedScene scene, const std::string& name, const std::string& type, bool rtc_center, const Content& content) {
    const Mesh& part = scene.mesh;
    const size_t vertices = scene.positions_in_frame.size();
    if (positions_.size() + vertices > kMaxMeshElements || mesh_.triangles.size() + part.triangles.size() > kMaxMeshElements) {
      throw InputError(content.path.string() + ": more than " + std::to_string(kMaxMeshElements) +
                       " vertices or triangles in all; at most that many are read (docs/limits.md)");
    }
    const int base = static_cast<int>(positions_.size());
    // Only the materials the content's triangles use (assimp adds a default one to every glTF).
    std::vector<int> material_index(part.materials.size(), -1);
    for (int m : part.triangle_material) {
      if (material_index[m] >= 0) continue;
      Material material = part.materials[m];
      if (material.name.empty() || material.name == "default" || material.name == "DefaultMaterial") {
        material.name = name + "#" + std::to_string(m);
      }
      material_index[m] = static_cast<int>(mesh_.materials.size());
      mesh_.materials.push_back(material);
    }
    const int group = GroupIndex(name);
    for (size_t t = 0; t < part.triangles.size(); ++t) {
      mesh_.triangles.push_back(part.triangles[t] + Eigen::Vector3i::Constant(base));
      mesh_.triangle_material.push_back(material_index[part.triangle_material[t]]);
      mesh_.triangle_group.push_back(group);
    }
    positions_.insert(positions_.end(), scene.positions_in_frame.begin(), scene.positions_in_frame.end());
    has_normals_ |= !part.normals.empty();
    has_uvs_ |= !part.uvs.empty();
    has_colors_ |= !part.colors.empty();
    auto extend = [&](auto* all, const auto& some, const auto& fill) {
      if (some.empty()) {
        all->insert(all->end(), vertices, fill);
      } else {
        all->insert(all->end(), some.begin(), some.end());
      }
    };
    extend(&mesh_.normals, part.normals, Eigen::Vector3f::Zero().eval());
    extend(&mesh_.uvs, part.uvs, Eigen::Vector2f::Zero().eval());
    extend(&mesh_.colors, part.colors, Eigen::Vector3f::Ones().eval());
    ++report_->contents_read[type];
    report_->contents.push_back({name, type, static_cast<int>(part.triangles.size()), rtc_center});
  }

  const fs::path root_folder_;
  const MeshLoadOptions& options_;
  const Georeference& georeference_;
  Tiles3dReport* report_;
  Eigen::Matrix3d local_from_ecef_ = Eigen::Matrix3d::Identity();  // the proxy frame's linear part at the centre
  std::vector<fs::path> stack_;        // the tileset files being walked, root first: canonical
  std::vector<fs::path> named_stack_;  // the same, absolute as referred to
  std::map<fs::path, std::pair<json, TilesetFile>> documents_;  // parsed once, however often referred to
  std::vector<Eigen::Vector3d> positions_;  // proxy frame, double until the origin is known
  Mesh mesh_;
  std::map<std::string, int> groups_;
  bool has_normals_ = false, has_uvs_ = false, has_colors_ = false;
};

}  // namespace

TilesetHeader ReadTilesetHeader(const fs::path& path, const std::string& crs) {
  TilesetHeader header;
  Centre centre;
  if (IsLoneB3dm(path)) {
    CheckRegularFile(path, "mesh file", kMaxMeshBytes);
    header.version = "1.0";
    centre = LoneB3dmCentre(path);
  } else {
    const json document = ReadJsonFile(path, "tileset file", kMaxTilesetBytes);
    const TilesetFile tileset = CheckTileset(document, path);
    header.version = tileset.version;
    const json& root = document["root"];
    centre = BoundingVolumeCentre(root, TileTransform(root, path.string(), "root"), path.string());
  }
  if (!(std::abs(centre.height_m) <= kMaxCentreHeightM)) {
    std::ostringstream message;
    message << (IsLoneB3dm(path) ? "the b3dm's centre (ECEF " : "the tileset's centre (ECEF ") << centre.ecef_m.x() << ", "
            << centre.ecef_m.y() << ", " << centre.ecef_m.z() << ") lies " << static_cast<long long>(std::round(centre.height_m))
            << " m from the WGS84 ellipsoid: not placed on the Earth (a tileset in a local frame, without an ECEF root "
            << "transform or RTC_CENTER, is not read)";
    Fail(path.string(), IsLoneB3dm(path) ? "" : "root.boundingVolume", message.str());
  }
  header.centre_ecef_m = centre.ecef_m;
  header.centre_latitude_deg = centre.latitude_deg;
  header.centre_longitude_deg = centre.longitude_deg;
  header.centre_height_m = centre.height_m;
  header.crs = crs;
  if (crs.empty()) {
    try {
      header.crs = UtmCrs(centre.latitude_deg, centre.longitude_deg);
    } catch (const InputError& error) {
      throw InputError(path.string() + ": the tileset's centre is at " + error.what());
    }
    header.crs_from_location = true;
  }
  const Eigen::Vector2d xy = CrsHorizontalFromWgs84(header.crs, centre.latitude_deg, centre.longitude_deg);
  // Whole metres, so the proxy frame's coordinates are the CRS's less round numbers; z = 0 keeps
  // heights as they are (ellipsoidal, or the CRS's).
  header.default_offset_m = Eigen::Vector3d(std::round(xy.x()), std::round(xy.y()), 0);
  return header;
}

bool Is3dTilesFile(const fs::path& path) {
  const std::string name = Lower(path.filename().string());
  if (IsLoneB3dm(path)) return true;
  if (name.size() < 5 || name.compare(name.size() - 5, 5, ".json") != 0) return false;
  CheckRegularFile(path, "mesh file", kMaxMeshBytes);  // never block on a FIFO
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": mesh file cannot be opened for reading");
  TilesetKeys handler;
  json::sax_parse(in, &handler);
  return handler.has_asset_version && handler.has_root;
}

std::string Tiles3dReport::BriefReport() const {
  std::ostringstream out;
  out << "3D Tiles " << version << " -> " << crs << (crs_from_location ? " (UTM zone of the centre)" : "") << ": "
      << tilesets << " tileset" << (tilesets == 1 ? "" : "s") << " (" << external_tilesets << " external), " << tiles
      << " tiles, ";
  int read = 0, skipped = 0;
  for (const auto& [type, count] : contents_read) read += count;
  for (const auto& [type, count] : contents_skipped) skipped += count;
  out << read << " contents read (";
  bool first = true;
  for (const auto& [type, count] : contents_read) {
    out << (first ? "" : ", ") << count << " " << type;
    first = false;
  }
  out << ")";
  if (skipped) {
    out << ", " << skipped << " skipped (";
    first = true;
    for (const auto& [type, count] : contents_skipped) {
      out << (first ? "" : ", ") << count << " " << type;
      first = false;
    }
    out << ")";
  }
  if (replaced_contents) out << ", " << replaced_contents << " coarser contents replaced by their children's";
  if (lod_error_m) out << ", stopped at geometricError <= " << *lod_error_m << " m (" << tiles_stopped_by_lod << " tiles)";
  out << " -> " << triangles << " triangles";
  return out.str();
}

Mesh LoadTiles3d(const fs::path& path, const MeshLoadOptions& options, Tiles3dReport* report_out) {
  const std::string file = path.string();
  if (options.up != 'z') throw InputError(file + ": a 3D Tiles tileset is Z up (ECEF); the up axis 'y' does not apply to it");
  if (options.unit_scale != 1.0) throw InputError(file + ": a 3D Tiles tileset is in metres; unit_scale does not apply to it");
  if (!options.lod.empty()) throw InputError(file + ": lod applies to CityJSON; a 3D Tiles tileset takes lod_error_m");
  if (options.lod_error_m && !(*options.lod_error_m >= 0)) throw InputError(file + ": lod_error_m must be >= 0");
  const TilesetHeader header = ReadTilesetHeader(path, options.crs);
  Tiles3dReport report;
  report.version = header.version;
  report.crs = header.crs;
  report.crs_from_location = header.crs_from_location;
  report.offset_m = options.offset_m.value_or(header.default_offset_m);
  report.centre_latitude_deg = header.centre_latitude_deg;
  report.centre_longitude_deg = header.centre_longitude_deg;
  report.lod_error_m = options.lod_error_m;
  const Georeference georeference(header.crs, report.offset_m);
  if (georeference.HasHeight(AbsoluteHeight::kEllipsoid)) {
    const json vertical = georeference.Report()["vertical"];
    report.heights = "the CRS's heights (" + (vertical["crs"].is_string() ? vertical["crs"].get<std::string>() : header.crs) +
                     "), converted from WGS84 ellipsoidal heights by PROJ";
  } else {
    report.heights = "WGS84 ellipsoidal heights (" + header.crs +
                     " has no vertical datum: nook treats them as relative; a compound CRS such as " + header.crs +
                     "+5773 gives EGM96 heights)";
  }

  TilesetReader reader(path, options, georeference, header.centre_ecef_m, &report);
  if (IsLoneB3dm(path)) {
    reader.ReadLoneContent(path);
  } else {
    reader.WalkTileset(path, Eigen::Matrix4d::Identity(), "");
  }
  Mesh mesh = reader.Finish(path);
  report.triangles = mesh.NumTriangles();
  if (report_out) *report_out = std::move(report);
  return mesh;
}

}  // namespace nook
