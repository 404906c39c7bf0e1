// Writing a Mesh as Wavefront OBJ + MTL, the format the bundled demo proxies ship in.
#pragma once

#include <filesystem>

#include "core/mesh.h"

namespace nook {

// Writes `mesh` to `obj_path` and its materials to the MTL file of the same stem beside it, both
// atomically (core/file_util.h).
//
// OBJ: `mtllib`, then per group (in Mesh::groups order, empty groups skipped) `o NAME` and `g NAME`
// followed by its triangles in mesh order, with `usemtl` whenever the material changes. `v` are
// proxy-frame points (origin_m + position, %.6f: micrometres at UTM magnitudes), `vt` the
// per-vertex UVs (OpenGL convention, v up, %.6f), `vn` the normals (%.5f); faces are `f v/vt/vn`
// (the attributes the mesh lacks are left out). MTL: per material `Kd` and, when it has a texture,
// `map_Kd` with the texture path relative to the OBJ folder. Whitespace in names becomes '_'.
// Output is deterministic: the same mesh gives byte-identical files.
//
// Throws nook::InternalError for a mesh that fails Mesh::Validate(), nook::Error when a file cannot
// be written.
void WriteObj(const Mesh& mesh, const std::filesystem::path& obj_path);

}  // namespace nook
