#include "core/cityjson.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_file.h"
#include "core/json_reader.h"
#include "core/limits.h"
#include "core/logging.h"
#include "core/orientation.h"
#include "core/polygon_triangulation.h"
#include "core/ray_caster.h"

namespace nook {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr char kUnclassified[] = "unclassified";

// The colours (linear RGB) CityJSON-to-OBJ converters give these `usemtl` names, so a CityJSON
// proxy renders as its OBJ conversion does; other types get the default grey.
Eigen::Vector3f TypeColour(const std::string& type) {
  static const std::map<std::string, Eigen::Vector3f> kColours = {
      {"RoofSurface", {0.75f, 0.25f, 0.2f}},  {"WallSurface", {0.85f, 0.82f, 0.75f}},
      {"GroundSurface", {0.4f, 0.4f, 0.4f}},  {"Window", {0.3f, 0.5f, 0.8f}},
      {"Door", {0.45f, 0.3f, 0.15f}},         {"TINRelief", {0.55f, 0.6f, 0.4f}},
      {"Road", {0.35f, 0.35f, 0.35f}},        {"WaterBody", {0.2f, 0.4f, 0.8f}},
      {"PlantCover", {0.2f, 0.6f, 0.2f}},     {"LandUse", {0.6f, 0.6f, 0.45f}},
      {"Bridge", {0.5f, 0.5f, 0.55f}},        {"Building", {0.85f, 0.8f, 0.7f}},
      {"BuildingPart", {0.85f, 0.8f, 0.7f}}};
  const auto it = kColours.find(type);
  return it == kColours.end() ? Eigen::Vector3f(0.8f, 0.8f, 0.8f) : it->second;
}

bool IsSurfaceType(const std::string& type) {
  return type == "MultiSurface" || type == "CompositeSurface" || type == "Solid" || type == "MultiSolid" ||
         type == "CompositeSolid";
}

// Array levels above a polygon in `boundaries` (and in `semantics.values` above an index).
int BoundaryLevels(const std::string& type) {
  if (type == "MultiSurface" || type == "CompositeSurface") return 1;  // [surface]
  if (type == "Solid") return 2;                                        // [shell][surface]
  return 3;                                                             // [solid][shell][surface]
}

// "<file>: <path>: <message>", or "<file>: <path> = <value>: ..." as JsonReader writes them.
[[noreturn]] void Fail(const std::string& file, const std::string& path, const std::string& message) {
  if (path.empty()) throw InputError(file + ": " + message);
  throw InputError(file + ": " + path + (message.rfind("= ", 0) == 0 ? " " : ": ") + message);
}

// `CityObjects["id"]`: ids are arbitrary strings, so quoted as JSON.
std::string ObjectPath(const std::string& id) { return "CityObjects[" + json(id).dump() + "]"; }

std::string Indices(const std::vector<size_t>& indices) {
  std::string text;
  for (size_t i : indices) text += "[" + std::to_string(i) + "]";
  return text;
}

// A LoD as the file writes it: a string ("2.2", CityJSON 1.1+) or a number (2, 1.0). Returns its
// value; *name gets the string form ("2" for the number 2). std::nullopt when it is neither.
std::optional<double> LodValue(const json& lod, std::string* name) {
  if (lod.is_number()) {
    const double value = lod.get<double>();
    if (!(value >= 0 && value <= 10)) return std::nullopt;
    std::ostringstream text;
    text << value;
    *name = text.str();
    return value;
  }
  if (!lod.is_string()) return std::nullopt;
  *name = lod.get<std::string>();
  if (name->empty() || !std::isdigit(static_cast<unsigned char>((*name)[0]))) return std::nullopt;
  char* end = nullptr;
  const double value = std::strtod(name->c_str(), &end);
  if (*end != '\0' || !(value >= 0 && value <= 10)) return std::nullopt;
  return value;
}

// The document with its vertices in CRS coordinates (transform applied).
struct Document {
  json root;
  CityJsonHeader header;
  std::vector<Eigen::Vector3d> vertices_crs;
};

Document ReadDocument(const fs::path& path) {
  const std::string file = path.string();
  Document document;
  document.root = ReadJsonFile(path, "CityJSON file", kMaxMeshBytes);
  const json& root = document.root;
  if (!root.is_object()) Fail(file, "", "not a CityJSON file (the top level is not an object)");
  const auto type = root.find("type");
  if (type == root.end()) Fail(file, "type", "missing: not a CityJSON file");
  if (*type != "CityJSON") Fail(file, "type", "= " + ShortJson(*type) + ": must be \"CityJSON\"");
  const JsonReader reader(root, file);
  CityJsonHeader& header = document.header;
  header.version = reader.String("version");
  if (header.version.rfind("1.", 0) != 0 && header.version.rfind("2.", 0) != 0) {
    reader.FailAt("version", "= \"" + header.version + "\": CityJSON 1.0, 1.1 and 2.0 are read");
  }
  if (reader.Has("metadata")) {
    const JsonReader metadata = reader.Child("metadata");
    metadata.ExpectObject();
    if (metadata.Has("referenceSystem")) {
      header.reference_system = metadata.String("referenceSystem");
      header.crs = CrsFromReferenceSystem(header.reference_system);
    }
  }
  Eigen::Vector3d scale = Eigen::Vector3d::Ones(), translate = Eigen::Vector3d::Zero();
  if (reader.Has("transform")) {
    const JsonReader transform = reader.Child("transform");
    transform.ExpectObject();
    scale = transform.Vector3("scale");
    translate = transform.Vector3("translate");
    for (int k = 0; k < 3; ++k) {
      if (!(scale[k] != 0)) transform.FailAt("scale", "must not be 0");
      if (std::abs(translate[k]) > kMaxCrsCoordinateM) transform.FailAt("translate", "beyond +-1e8 m (docs/limits.md)");
    }
  }
  const JsonReader vertices = reader.Child("vertices");
  vertices.ExpectArray();
  if (vertices.Size() > kMaxMeshElements) {
    reader.FailAt("vertices", "lists " + std::to_string(vertices.Size()) + " vertices; at most " +
                                  std::to_string(kMaxMeshElements) + " are read (docs/limits.md)");
  }
  header.vertices = static_cast<int>(vertices.Size());
  document.vertices_crs.reserve(vertices.Size());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY);
  for (size_t i = 0; i < vertices.Size(); ++i) {
    const json& v = vertices.value()[i];
    const std::string where = "vertices[" + std::to_string(i) + "]";
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number()) {
      Fail(file, where, "= " + ShortJson(v) + ": must be [x, y, z] (three numbers)");
    }
    const Eigen::Vector3d p(v[0].get<double>() * scale.x() + translate.x(), v[1].get<double>() * scale.y() + translate.y(),
                            v[2].get<double>() * scale.z() + translate.z());
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxCrsCoordinateM) {
      Fail(file, where, "= " + ShortJson(v) + ": beyond +-1e8 m after the transform (docs/limits.md)");
    }
    lo = lo.cwiseMin(p);
    document.vertices_crs.push_back(p);
  }
  // Whole metres, so the proxy frame's coordinates are the CRS's less round numbers; z = 0 keeps
  // heights as the CRS has them.
  if (!document.vertices_crs.empty()) header.default_offset_m = Eigen::Vector3d(std::floor(lo.x()), std::floor(lo.y()), 0);
  return document;
}

// Reads the city objects' surfaces into a mesh in the proxy frame.
class MeshBuilder {
 public:
  MeshBuilder(std::string file, const Document& document, const Eigen::Vector3d& offset_m, std::string lod,
              CityJsonReport* report)
      : file_(std::move(file)),
        vertices_crs_(document.vertices_crs),
        offset_m_(offset_m),
        lod_(std::move(lod)),
        report_(report),
        mesh_vertex_(document.vertices_crs.size(), -1) {
    if (!lod_.empty()) {
      std::string name;
      lod_value_ = *LodValue(json(lod_), &name);
    }
  }

  void ReadCityObjects(const json& root) {
    const auto objects = root.find("CityObjects");
    if (objects == root.end()) Fail(file_, "CityObjects", "missing");
    if (!objects->is_object()) Fail(file_, "CityObjects", "must be an object of city objects by id");
    report_->city_objects = static_cast<int>(objects->size());
    for (const auto& [id, object] : objects->items()) ReadObject(id, object);
  }

  // The mesh: vertices relative to their bounding box's centre rounded to whole metres, as
  // LoadMesh places them.
  Mesh Finish() {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
    for (const Eigen::Vector3d& p : positions_) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    if (!positions_.empty()) mesh_.origin_m = ((lo + hi) / 2).array().round().matrix();
    mesh_.positions.reserve(positions_.size());
    for (const Eigen::Vector3d& p : positions_) mesh_.positions.push_back((p - mesh_.origin_m).cast<float>());
    return std::move(mesh_);
  }

 private:
  int GroupIndex(const std::string& name) {
    auto [it, inserted] = groups_.emplace(name, static_cast<int>(mesh_.groups.size()));
    if (inserted) mesh_.groups.push_back(name);
    return it->second;
  }
  int MaterialIndex(const std::string& name) {
    auto [it, inserted] = materials_.emplace(name, static_cast<int>(mesh_.materials.size()));
    if (inserted) {
      Material material;
      material.name = name;
      material.diffuse_rgb = TypeColour(name);
      mesh_.materials.push_back(material);
    }
    return it->second;
  }
  int MeshVertex(size_t index) {
    int& vertex = mesh_vertex_[index];
    if (vertex < 0) {
      const Eigen::Vector3d p = vertices_crs_[index] - offset_m_;  // in double: CRS coordinates are ~1e6 m
      if (p.cwiseAbs().maxCoeff() > kMaxCoordinateM) {
        std::ostringstream message;
        message << "(" << p.x() << ", " << p.y() << ", " << p.z()
                << ") in the proxy frame (less proxy.offset_m): beyond +-1e8 m (docs/limits.md)";
        Fail(file_, "vertices[" + std::to_string(index) + "]", message.str());
      }
      vertex = static_cast<int>(positions_.size());
      positions_.push_back(p);
    }
    return vertex;
  }

  void ReadObject(const std::string& id, const json& object) {
    const std::string path = ObjectPath(id);
    if (!object.is_object()) Fail(file_, path, "must be an object");
    const auto type = object.find("type");
    if (type == object.end() || !type->is_string()) Fail(file_, path + ".type", "must be the city object's type (a string)");
    const auto geometries = object.find("geometry");
    if (geometries == object.end() || geometries->is_null() || geometries->empty()) {
      ++report_->objects_without_geometry;
      return;
    }
    if (!geometries->is_array()) Fail(file_, path + ".geometry", "must be an array of geometries");
    // The LoD of each surface geometry; the one read is lod_ or the highest.
    std::vector<std::pair<double, std::string>> lods(geometries->size(), {-1.0, ""});
    double highest = -1;
    std::string highest_name;
    for (size_t g = 0; g < geometries->size(); ++g) {
      const json& geometry = (*geometries)[g];
      const std::string where = path + ".geometry[" + std::to_string(g) + "]";
      if (!geometry.is_object()) Fail(file_, where, "must be an object");
      const auto kind = geometry.find("type");
      if (kind == geometry.end() || !kind->is_string()) Fail(file_, where + ".type", "must be the geometry type (a string)");
      const std::string name = kind->get<std::string>();
      if (name == "MultiPoint" || name == "MultiLineString" || name == "GeometryInstance") {
        ++report_->geometries_skipped;
        continue;
      }
      if (!IsSurfaceType(name)) {
        Fail(file_, where + ".type", "= \"" + name + "\": not a CityJSON geometry type (MultiSurface, CompositeSurface, "
                                     "Solid, MultiSolid, CompositeSolid, MultiPoint, MultiLineString, GeometryInstance)");
      }
      const auto lod = geometry.find("lod");
      std::string lod_name;
      const std::optional<double> value = lod == geometry.end() ? std::nullopt : LodValue(*lod, &lod_name);
      if (!value) {
        Fail(file_, where + ".lod", lod == geometry.end() ? "missing (every surface geometry has a LoD)"
                                                          : "= " + ShortJson(*lod) + ": must be a LoD such as \"2\" or \"2.2\"");
      }
      lods[g] = {*value, lod_name};
      if (*value > highest) {
        highest = *value;
        highest_name = lod_name;
      }
    }
    if (highest < 0) {
      ++report_->objects_without_geometry;
      return;
    }
    const double chosen = lod_.empty() ? highest : lod_value_;
    bool read = false;
    for (size_t g = 0; g < geometries->size(); ++g) {
      if (lods[g].first < 0 || std::abs(lods[g].first - chosen) > 1e-9) continue;
      ReadGeometry((*geometries)[g], path + ".geometry[" + std::to_string(g) + "]", type->get<std::string>());
      if (!read) ++report_->objects_per_lod[lods[g].second];
      read = true;
    }
    if (read) ++report_->objects_read;
    else ++report_->objects_without_lod;
  }

  void ReadGeometry(const json& geometry, const std::string& path, const std::string& object_type) {
    const std::string type = geometry["type"].get<std::string>();
    const auto boundaries = geometry.find("boundaries");
    if (boundaries == geometry.end()) Fail(file_, path + ".boundaries", "missing");
    surface_types_.clear();
    const json* values = nullptr;
    const auto semantics = geometry.find("semantics");
    if (semantics != geometry.end() && !semantics->is_null()) {
      if (!semantics->is_object()) Fail(file_, path + ".semantics", "must be an object");
      const auto list = semantics->find("surfaces");
      if (list == semantics->end() || !list->is_array()) Fail(file_, path + ".semantics.surfaces", "must be an array");
      for (size_t s = 0; s < list->size(); ++s) {
        const json& surface = (*list)[s];
        const auto kind = surface.is_object() ? surface.find("type") : surface.end();
        if (!surface.is_object() || kind == surface.end() || !kind->is_string() || kind->get<std::string>().empty()) {
          Fail(file_, path + ".semantics.surfaces[" + std::to_string(s) + "].type", "must be the surface type (a string)");
        }
        surface_types_.push_back(kind->get<std::string>());
      }
      const auto found = semantics->find("values");
      if (found != semantics->end() && !found->is_null()) values = &*found;
    }
    geometry_path_ = path;
    object_type_ = object_type;
    indices_.clear();
    Walk(*boundaries, values, BoundaryLevels(type));
  }

  // Descends `levels` arrays of `boundaries` to its polygons, `values` (semantics.values, or
  // null) alongside.
  void Walk(const json& node, const json* values, int levels) {
    if (!node.is_array()) Fail(file_, geometry_path_ + ".boundaries" + Indices(indices_), "must be an array");
    if (levels == 0) {
      ReadPolygon(node, SemanticType(values));
      return;
    }
    if (values && (!values->is_array() || values->size() != node.size())) {
      Fail(file_, geometry_path_ + ".semantics.values" + Indices(indices_),
           "= " + ShortJson(*values) + ": must be an array of " + std::to_string(node.size()) +
               " entries, one for each element of boundaries" + Indices(indices_));
    }
    for (size_t i = 0; i < node.size(); ++i) {
      indices_.push_back(i);
      const json* child = values ? &(*values)[i] : nullptr;
      Walk(node[i], child && !child->is_null() ? child : nullptr, levels - 1);
      indices_.pop_back();
    }
  }

  // The polygon's semantic surface type; nullptr when it has none.
  const std::string* SemanticType(const json* value) const {
    if (!value) return nullptr;
    if (!value->is_number_unsigned() || value->get<size_t>() >= surface_types_.size()) {
      Fail(file_, geometry_path_ + ".semantics.values" + Indices(indices_),
           "= " + ShortJson(*value) + ": must be null or an index into semantics.surfaces (" +
               std::to_string(surface_types_.size()) + " surfaces)");
    }
    return &surface_types_[value->get<size_t>()];
  }

  // Triangulates one polygon into groups and materials named as the header says; a polygon
  // without a semantic surface is unclassified and takes its city object's type as material.
  void ReadPolygon(const json& polygon, const std::string* semantic_type) {
    const std::string where = geometry_path_ + ".boundaries" + Indices(indices_);
    ++report_->polygons;
    if (polygon.empty()) Fail(file_, where, "must be a polygon: a list of rings");
    std::vector<std::vector<Eigen::Vector3d>> rings;
    std::vector<size_t> corner_vertex;  // the rings' corners in order -> CityJSON vertex
    for (size_t r = 0; r < polygon.size(); ++r) {
      const json& ring = polygon[r];
      if (!ring.is_array()) Fail(file_, where + "[" + std::to_string(r) + "]", "must be a ring: a list of vertex indices");
      if (corner_vertex.size() + ring.size() > kMaxPolygonCorners) {
        Fail(file_, where, "a polygon of " + std::to_string(corner_vertex.size() + ring.size()) + "+ corners; at most " +
                               std::to_string(kMaxPolygonCorners) + " are read (docs/limits.md)");
      }
      rings.emplace_back();
      for (size_t k = 0; k < ring.size(); ++k) {
        const json& index = ring[k];
        const std::string corner = where + "[" + std::to_string(r) + "][" + std::to_string(k) + "]";
        if (!index.is_number_unsigned()) Fail(file_, corner, "= " + ShortJson(index) + ": must be a vertex index (an integer >= 0)");
        const size_t vertex = index.get<size_t>();
        if (vertex >= vertices_crs_.size()) {
          Fail(file_, corner, "vertex index " + std::to_string(vertex) + " out of range (" +
                                  std::to_string(vertices_crs_.size()) + " vertices)");
        }
        rings.back().push_back(vertices_crs_[vertex] - offset_m_);
        corner_vertex.push_back(vertex);
      }
    }
    const PolygonTriangulation triangulation = TriangulatePolygon(rings);
    report_->holes_dropped += triangulation.holes_dropped;
    report_->forced_clips += triangulation.forced_clips;
    if (triangulation.triangles.empty()) {
      ++report_->degenerate_polygons;
      return;
    }
    if (mesh_.triangles.size() + triangulation.triangles.size() > kMaxMeshElements) {
      Fail(file_, where, "more than " + std::to_string(kMaxMeshElements) + " triangles; at most that many are read (docs/limits.md)");
    }
    const int group = GroupIndex(semantic_type ? *semantic_type : kUnclassified);
    const int material = MaterialIndex(semantic_type ? *semantic_type : object_type_);
    for (const Eigen::Vector3i& t : triangulation.triangles) {
      mesh_.triangles.emplace_back(MeshVertex(corner_vertex[t[0]]), MeshVertex(corner_vertex[t[1]]),
                                   MeshVertex(corner_vertex[t[2]]));
      mesh_.triangle_group.push_back(group);
      mesh_.triangle_material.push_back(material);
    }
  }

  const std::string file_;
  const std::vector<Eigen::Vector3d>& vertices_crs_;
  const Eigen::Vector3d offset_m_;
  const std::string lod_;
  double lod_value_ = -1;
  CityJsonReport* report_;
  std::vector<int> mesh_vertex_;         // CityJSON vertex -> mesh vertex; -1 while unused
  std::vector<Eigen::Vector3d> positions_;  // proxy frame, double until the origin is known
  Mesh mesh_;
  std::map<std::string, int> groups_, materials_;
  // The geometry being walked.
  std::string geometry_path_;
  std::string object_type_;
  std::vector<std::string> surface_types_;  // semantics.surfaces[i].type
  std::vector<size_t> indices_;
};

// Finds the top-level "type" without building the document; stops there.
class TopLevelType : public json::json_sax_t {
 public:
  std::string type;

  bool null() override { return Value(); }
  bool boolean(bool) override { return Value(); }
  bool number_integer(number_integer_t) override { return Value(); }
  bool number_unsigned(number_unsigned_t) override { return Value(); }
  bool number_float(number_float_t, const string_t&) override { return Value(); }
  bool string(string_t& value) override {
    if (depth_ == 1 && type_key_) {
      type = value;
      return false;  // found: stop reading
    }
    return Value();
  }
  bool binary(binary_t&) override { return Value(); }
  bool start_object(std::size_t) override { return Open(); }
  bool key(string_t& key) override {
    type_key_ = depth_ == 1 && key == "type";
    return true;
  }
  bool end_object() override { return Close(); }
  bool start_array(std::size_t) override { return Open(); }
  bool end_array() override { return Close(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }

 private:
  bool Value() {
    type_key_ = false;
    return true;
  }
  bool Open() {
    ++depth_;
    type_key_ = false;
    return true;
  }
  bool Close() {
    --depth_;
    return true;
  }
  int depth_ = 0;
  bool type_key_ = false;
};

std::string AsciiLower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

namespace {
// The EPSG code ending one CRS name ("https://www.opengis.net/def/crs/EPSG/0/7415",
// "urn:ogc:def:crs:EPSG::7415", "EPSG:7415"); "" when it ends otherwise.
std::string EpsgCode(const std::string& name) {
  const size_t epsg = AsciiLower(name).find("epsg");
  if (epsg == std::string::npos) return "";
  size_t start = name.size();
  while (start > epsg + 4 && std::isdigit(static_cast<unsigned char>(name[start - 1]))) --start;
  if (start == name.size() || (name[start - 1] != '/' && name[start - 1] != ':')) return "";
  const std::string code = name.substr(start);
  return code.size() <= 9 ? std::to_string(std::stol(code)) : "";
}
}  // namespace

std::string CrsFromReferenceSystem(const std::string& reference_system) {
  // A compound CRS as OGC writes it: ".../crs-compound?1=<horizontal>&2=<vertical>" -> "EPSG:A+B".
  if (AsciiLower(reference_system).find("crs-compound") != std::string::npos) {
    std::string codes;
    std::istringstream parts(reference_system.substr(reference_system.find('?') + 1));
    std::string part;
    while (std::getline(parts, part, '&')) {
      const std::string code = EpsgCode(part);
      if (code.empty()) return "";
      codes += (codes.empty() ? "" : "+") + code;
    }
    return codes.empty() ? "" : "EPSG:" + codes;
  }
  const std::string code = EpsgCode(reference_system);
  return code.empty() ? "" : "EPSG:" + code;
}

bool IsLodName(const std::string& lod) {
  if (lod.size() == 1) return lod[0] >= '0' && lod[0] <= '3';
  return lod.size() == 3 && lod[0] >= '0' && lod[0] <= '3' && lod[1] == '.' && std::isdigit(static_cast<unsigned char>(lod[2]));
}

bool IsCityJsonFile(const fs::path& path) {
  const std::string name = AsciiLower(path.filename().string());
  if (EndsWith(name, ".city.json")) return true;
  if (!EndsWith(name, ".json")) return false;
  CheckRegularFile(path, "mesh file", kMaxMeshBytes);  // never block on a FIFO
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": mesh file cannot be opened for reading");
  TopLevelType handler;
  json::sax_parse(in, &handler);
  return handler.type == "CityJSON";
}

CityJsonHeader ReadCityJsonHeader(const fs::path& path) { return ReadDocument(path).header; }

std::string CityJsonReport::BriefReport() const {
  std::ostringstream out;
  out << "CityJSON " << version << ", " << (crs.empty() ? "no EPSG CRS" : crs) << ": " << objects_read << " of "
      << city_objects << " city objects at LoD ";
  if (objects_per_lod.empty()) out << (lod_requested.empty() ? "-" : lod_requested);
  bool first = true;
  for (auto it = objects_per_lod.rbegin(); it != objects_per_lod.rend(); ++it) {
    out << (first ? "" : ", ") << it->first;
    if (objects_per_lod.size() > 1) out << " (" << it->second << ")";
    first = false;
  }
  std::vector<std::string> notes;
  if (objects_without_geometry) notes.push_back(std::to_string(objects_without_geometry) + " without surfaces");
  if (objects_without_lod) {
    notes.push_back(std::to_string(objects_without_lod) + " without LoD " + lod_requested + " skipped");
  }
  if (!notes.empty()) {
    out << " (";
    for (size_t i = 0; i < notes.size(); ++i) out << (i ? ", " : "") << notes[i];
    out << ")";
  }
  out << ", " << polygons << " polygons -> " << triangles << " triangles";
  if (degenerate_polygons) out << ", " << degenerate_polygons << " degenerate polygons skipped";
  if (holes_dropped) out << ", " << holes_dropped << " holes dropped";
  if (forced_clips) out << ", " << forced_clips << " corners of self-intersecting rings clipped";
  if (geometries_skipped) out << ", " << geometries_skipped << " point/line/template geometries skipped";
  return out.str();
}

Mesh LoadCityJson(const fs::path& path, const MeshLoadOptions& options, CityJsonReport* report_out) {
  const std::string file = path.string();
  if (options.up != 'z') throw InputError(file + ": a CityJSON file is Z up; the up axis 'y' does not apply to it");
  if (options.unit_scale != 1.0) {
    throw InputError(file + ": a CityJSON file is in its CRS's units; unit_scale does not apply to it");
  }
  if (!options.lod.empty() && !IsLodName(options.lod)) {
    throw InputError(file + ": LoD \"" + options.lod + "\": must be a LoD such as \"2\" or \"2.2\"");
  }
  const Document document = ReadDocument(path);
  CityJsonReport report;
  report.version = document.header.version;
  report.crs = document.header.crs;
  report.reference_system = document.header.reference_system;
  report.offset_m = options.offset_m.value_or(document.header.default_offset_m);
  report.lod_requested = options.lod;

  MeshBuilder builder(file, document, report.offset_m, options.lod, &report);
  builder.ReadCityObjects(document.root);
  Mesh mesh = builder.Finish();
  if (mesh.triangles.empty()) {
    throw InputError(file + ": no city object has surfaces" +
                     (options.lod.empty() ? std::string() : " of LoD " + options.lod) + " (" + report.BriefReport() + ")");
  }
  mesh.Validate();
  if (options.orient_outward) {
    const RayCaster caster(mesh);
    const OrientationReport oriented = OrientFacesOutward(&mesh, caster);
    if (oriented.flipped > 0) {
      NOOK_LOG(kInfo) << path.filename().string() << ": " << oriented.flipped << " faces ("
                      << std::round(oriented.flipped_area_m2 * 10) / 10 << " m2) were wound inwards; turned round";
    }
  }
  report.triangles = mesh.NumTriangles();
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    CityJsonReport::Surface& surface = report.per_group[mesh.groups[mesh.triangle_group[t]]];
    ++surface.triangles;
    surface.area_m2 += mesh.TriangleArea(t);
  }
  if (report_out) *report_out = std::move(report);
  return mesh;
}

}  // namespace nook
