// The bundled demo proxies of nook, generated procedurally: `nook asset NAME --out DIR`.
//
// Each asset is a textured OBJ/MTL proxy in its own frame (Z up, metres, origin at ground level near
// the model's centre, every surface counter-clockwise seen from outside, every triangle in a named
// group), its JPEG textures and a mission.json whose photographic objects match the geometry. The
// committed copies live in assets/<name>/ (assets/README.md). Generation is deterministic: the same
// name gives byte-identical files on every run.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace nook::procedural {

struct AssetInfo {
  std::string name;
  std::string description;  // one line
};

// The known assets, in a fixed order ("tower", "city_wall", "courtyard").
std::vector<AssetInfo> Assets();
std::vector<std::string> AssetNames();

// The mesh of an asset without writing anything (materials name their textures but no file exists).
// Throws nook::InputError listing the known names for an unknown one.
Mesh BuildAssetMesh(const std::string& name);

struct GeneratedAsset {
  std::string name;
  std::filesystem::path obj_path;      // <out_dir>/<name>.obj
  std::filesystem::path mtl_path;      // <out_dir>/<name>.mtl
  std::filesystem::path mission_path;  // <out_dir>/mission.json
  std::vector<std::filesystem::path> texture_paths;
  Mesh mesh;  // as written; material textures resolved to the written files
};

// Writes asset `name` into `out_dir` (created when missing; existing files replaced atomically).
// Throws nook::InputError listing the known names for an unknown one, nook::Error when a file cannot
// be written.
GeneratedAsset GenerateAsset(const std::string& name, const std::filesystem::path& out_dir);

}  // namespace nook::procedural
