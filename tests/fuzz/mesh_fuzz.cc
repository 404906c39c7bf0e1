// Fuzzes mesh loading: the first byte picks the format (OBJ, PLY, glTF, STL, GLB, CityJSON, b3dm,
// 3D Tiles tileset), the rest is the file -> LoadMesh (the pre-checks of core/model_files.h,
// assimp, vertex and index checks; the CityJSON reader and its polygon triangulation; the 3D Tiles
// reader: a lone b3dm, or a tileset whose contents may name the b3dm of an earlier input).
#include "core/error.h"
#include "core/mesh_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  // Appended, so the seeds' selector bytes 0-5 keep their formats.
  static const char* const kExtensions[] = {".obj", ".ply", ".gltf", ".stl", ".glb", ".city.json", ".b3dm", ".tileset.json"};
  const auto path = nook::fuzz::WriteInput(std::string("mesh") + kExtensions[data[0] % 8], data + 1, size - 1);
  nook::MeshLoadOptions options;
  options.orient_outward = false;  // Embree's BVH is not what is fuzzed here
  try {
    (void)nook::LoadMesh(path, options);
  } catch (const nook::InputError&) {
  }
  return 0;
}
