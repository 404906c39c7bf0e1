#include "apps/procedural/assets.h"

#include <functional>

#include "apps/procedural/asset_model.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/logging.h"
#include "core/obj_writer.h"
#include "renderer/world_detail.h"

namespace nook::procedural {

namespace fs = std::filesystem;

namespace {

struct Entry {
  const char* name;
  const char* description;
  AssetModel (*build)();
};

constexpr Entry kEntries[] = {
    {"tower", "five-storey octagonal pavilion tower on a stone terrace (Yellow Crane Tower style), 55 m",
     &BuildTower},
    {"city_wall",
     "Ping Yao style city wall: 125 m battered wall turning 90 deg, merlons, gate and corner towers",
     &BuildCityWall},
    {"courtyard", "block of four Beijing courtyard houses (siheyuan), 60 x 40 m, gable roofs",
     &BuildCourtyard},
};

AssetModel Build(const std::string& name) {
  for (const Entry& entry : kEntries) {
    if (name == entry.name) return entry.build();
  }
  std::string known;
  for (const Entry& entry : kEntries) known += std::string(known.empty() ? "" : ", ") + entry.name;
  throw InputError("unknown asset \"" + name + "\" (known: " + known + ")");
}

}  // namespace

std::vector<AssetInfo> Assets() {
  std::vector<AssetInfo> assets;
  for (const Entry& entry : kEntries) assets.push_back({entry.name, entry.description});
  return assets;
}

std::vector<std::string> AssetNames() {
  std::vector<std::string> names;
  for (const Entry& entry : kEntries) names.emplace_back(entry.name);
  return names;
}

Mesh BuildAssetMesh(const std::string& name) { return Build(name).mesh; }

GeneratedAsset GenerateAsset(const std::string& name, const fs::path& out_dir) {
  AssetModel model = Build(name);
  CreateDirectories(out_dir);
  const fs::path dir = fs::absolute(out_dir).lexically_normal();
  GeneratedAsset result;
  result.name = model.name;
  for (const TextureJob& job : model.textures) {
    const fs::path path = dir / job.file_name;
    NOOK_LOG(kDebug) << "rendering texture " << path.string();
    // The textures tile every few metres: they ask the renderer for detail unique over the model.
    WriteFileAtomically(path, EncodeJpeg(job.render(), kJpegQuality, kWorldDetailMarker));
    result.texture_paths.push_back(path);
  }
  for (Material& material : model.mesh.materials) {
    if (material.diffuse_texture_name.empty()) continue;
    material.diffuse_texture = (dir / material.diffuse_texture_name).string();
    material.diffuse_texture_found = fs::is_regular_file(material.diffuse_texture);
  }
  result.obj_path = dir / (model.name + ".obj");
  result.mtl_path = dir / (model.name + ".mtl");
  result.mission_path = dir / "mission.json";
  WriteObj(model.mesh, result.obj_path);
  WriteFileAtomically(result.mission_path, FormatJson(model.mission));
  result.mesh = std::move(model.mesh);
  return result;
}

}  // namespace nook::procedural
