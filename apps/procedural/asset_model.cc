#include "apps/procedural/asset_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace nook::procedural {

namespace {
double RoundMm(double value) {
  const double rounded = std::round(value * 1000.0) / 1000.0;
  return rounded == 0.0 ? 0.0 : rounded;  // no "-0.0" in the file
}
nlohmann::ordered_json Json2(const Eigen::Vector2d& p) { return {RoundMm(p.x()), RoundMm(p.y())}; }
nlohmann::ordered_json Json3(const Eigen::Vector3d& p) {
  return {RoundMm(p.x()), RoundMm(p.y()), RoundMm(p.z())};
}
}  // namespace

void AddTexturedMaterial(MeshBuilder* builder, std::vector<TextureJob>* textures, const std::string& name,
                         double tile_m, std::function<RgbImage()> render) {
  MaterialSpec spec;
  spec.name = name;
  spec.diffuse_rgb = Eigen::Vector3f::Ones();  // MTL multiplies map_Kd by Kd: keep the texture as is
  spec.texture_file = name + ".jpg";
  spec.texture_size_m = tile_m;
  builder->AddMaterial(spec);
  textures->push_back({spec.texture_file, std::move(render)});
}

void AddGround(MeshBuilder* builder, double margin_m, const std::string& material) {
  const Mesh& mesh = builder->mesh();
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (int i = 0; i < mesh.NumVertices(); ++i) {
    const Eigen::Vector2d p = mesh.Vertex(i).head<2>();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  lo = (lo.array() - margin_m).floor().matrix();
  hi = (hi.array() + margin_m).ceil().matrix();
  builder->UseGroup("ground");
  builder->UseMaterial(material);
  builder->AddQuad({lo.x(), lo.y(), 0}, {hi.x(), lo.y(), 0}, {hi.x(), hi.y(), 0}, {lo.x(), hi.y(), 0});
}

nlohmann::ordered_json MissionFile(const std::string& asset_name, const Eigen::Vector3d& offset_m,
                                   const std::string& crs, double gsd_m,
                                   const nlohmann::ordered_json& objects, const Eigen::Vector3d& takeoff_m) {
  nlohmann::ordered_json mission;
  mission["proxy"] = {{"path", asset_name + ".obj"},
                      {"up", "z"},
                      {"unit_scale", 1.0},
                      {"offset_m", Json3(offset_m)},
                      {"crs", crs}};
  mission["camera"] = {{"preset", "dji_p4rtk"}};
  mission["requirements"] = {
      {"gsd_m", gsd_m}, {"side_overlap", 0.5}, {"forward_overlap", 0.7}, {"min_clearance_m", 3.0}};
  mission["objects"] = objects;
  mission["flight"] = {{"takeoff_m", Json3(takeoff_m)}, {"speed_mps", 3}};
  return mission;
}

nlohmann::ordered_json RegularBodyObject(const std::string& name, int sides, const Eigen::Vector2d& center_m,
                                         double radius_m, double rotation_deg, double z_min_m, double z_max_m,
                                         bool top) {
  nlohmann::ordered_json object;
  object["type"] = "body";
  object["name"] = name;
  object["regular"] = {{"sides", sides},
                       {"center_m", Json2(center_m)},
                       {"radius_m", RoundMm(radius_m)},
                       {"rotation_deg", RoundMm(rotation_deg)}};
  object["z_min_m"] = RoundMm(z_min_m);
  object["z_max_m"] = RoundMm(z_max_m);
  object["top"] = top;
  return object;
}

nlohmann::ordered_json FootprintBodyObject(const std::string& name, const Polygon2& footprint_m,
                                           double z_min_m, double z_max_m, bool top) {
  nlohmann::ordered_json object;
  object["type"] = "body";
  object["name"] = name;
  object["footprint_m"] = nlohmann::ordered_json::array();
  for (const Eigen::Vector2d& p : footprint_m) object["footprint_m"].push_back(Json2(p));
  object["z_min_m"] = RoundMm(z_min_m);
  object["z_max_m"] = RoundMm(z_max_m);
  object["top"] = top;
  return object;
}

nlohmann::ordered_json LineObject(const std::string& name, const Eigen::Vector3d& from_m,
                                  const Eigen::Vector3d& to_m) {
  nlohmann::ordered_json object;
  object["type"] = "line";
  object["name"] = name;
  object["from_m"] = Json3(from_m);
  object["to_m"] = Json3(to_m);
  return object;
}

nlohmann::ordered_json PlaneObject(const std::string& name, const std::vector<Eigen::Vector3d>& polygon_m) {
  nlohmann::ordered_json object;
  object["type"] = "plane";
  object["name"] = name;
  object["polygon_m"] = nlohmann::ordered_json::array();
  for (const Eigen::Vector3d& p : polygon_m) object["polygon_m"].push_back(Json3(p));
  return object;
}

namespace {

bool HasObject(const nlohmann::ordered_json& json) {
  if (json.is_object()) return true;
  if (!json.is_array()) return false;
  for (const auto& element : json) {
    if (HasObject(element)) return true;
  }
  return false;
}

std::string Inline(const nlohmann::ordered_json& json) {
  if (!json.is_array()) return json.dump();
  std::string out = "[";
  for (size_t i = 0; i < json.size(); ++i) out += (i ? ", " : "") + Inline(json[i]);
  return out + "]";
}

void Format(const nlohmann::ordered_json& json, int indent, std::string* out) {
  const std::string pad(static_cast<size_t>(indent) + 2, ' ');
  if (json.is_object() && !json.empty()) {
    *out += "{\n";
    size_t i = 0;
    for (const auto& [key, value] : json.items()) {
      *out += pad + nlohmann::ordered_json(key).dump() + ": ";
      Format(value, indent + 2, out);
      *out += (++i < json.size() ? ",\n" : "\n");
    }
    *out += std::string(static_cast<size_t>(indent), ' ') + "}";
  } else if (json.is_array() && !json.empty()) {
    const std::string line = Inline(json);
    if (!HasObject(json) && indent + line.size() <= 100) {
      *out += line;
      return;
    }
    *out += "[\n";
    for (size_t i = 0; i < json.size(); ++i) {
      *out += pad;
      Format(json[i], indent + 2, out);
      *out += (i + 1 < json.size() ? ",\n" : "\n");
    }
    *out += std::string(static_cast<size_t>(indent), ' ') + "]";
  } else {
    *out += json.dump();
  }
}

}  // namespace

std::string FormatJson(const nlohmann::ordered_json& json) {
  std::string out;
  Format(json, 0, &out);
  return out + "\n";
}

}  // namespace nook::procedural
