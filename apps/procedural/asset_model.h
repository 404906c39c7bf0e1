// What an asset generator produces before anything is written: the mesh, its textures (as render
// jobs), and the mission file that goes with it. Internal to nook_procedural.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/procedural/mesh_builder.h"
#include "apps/procedural/shapes.h"
#include "apps/procedural/textures.h"
#include "core/mesh.h"

namespace nook::procedural {

// Texture side in pixels: 1024 px keep every tile detailed (4 mm/px on a 4 m tile) while the three
// assets together stay a few MB as JPEG.
inline constexpr int kTextureSizePx = 1024;
inline constexpr int kJpegQuality = 85;

struct TextureJob {
  std::string file_name;  // beside the OBJ
  std::function<RgbImage()> render;
};

struct AssetModel {
  std::string name;
  Mesh mesh;  // materials name their texture files (diffuse_texture_name)
  std::vector<TextureJob> textures;
  nlohmann::ordered_json mission;  // mission.json (proxy.path = "<name>.obj")
};

AssetModel BuildTower();
AssetModel BuildCityWall();
AssetModel BuildCourtyard();

// Declares material `name` with texture "<name>.jpg" covering tile_m and queues its render job.
void AddTexturedMaterial(MeshBuilder* builder, std::vector<TextureJob>* textures, const std::string& name,
                         double tile_m, std::function<RgbImage()> render);

// Paved ground at z = 0 under everything built so far, `margin_m` beyond its XY bounds (rounded out
// to whole metres), in group "ground" with material `material`.
void AddGround(MeshBuilder* builder, double margin_m, const std::string& material);

// Mission file pieces (README "Mission file"); coordinates are rounded to millimetres.
nlohmann::ordered_json MissionFile(const std::string& asset_name, const Eigen::Vector3d& offset_m,
                                   const std::string& crs, double gsd_m,
                                   const nlohmann::ordered_json& objects, const Eigen::Vector3d& takeoff_m);
nlohmann::ordered_json RegularBodyObject(const std::string& name, int sides, const Eigen::Vector2d& center_m,
                                         double radius_m, double rotation_deg, double z_min_m, double z_max_m,
                                         bool top);
nlohmann::ordered_json FootprintBodyObject(const std::string& name, const Polygon2& footprint_m,
                                           double z_min_m, double z_max_m, bool top);
nlohmann::ordered_json LineObject(const std::string& name, const Eigen::Vector3d& from_m,
                                  const Eigen::Vector3d& to_m);
nlohmann::ordered_json PlaneObject(const std::string& name, const std::vector<Eigen::Vector3d>& polygon_m);

// JSON text for people: objects indented by two, arrays without objects on one line when they fit
// in 100 columns (points stay "[x, y, z]"), a final newline.
std::string FormatJson(const nlohmann::ordered_json& json);

}  // namespace nook::procedural
