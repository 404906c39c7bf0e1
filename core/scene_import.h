// Reading a model with assimp into a Mesh: what LoadMesh (core/mesh_io.h) and the 3D Tiles reader
// (core/tiles3d.h, its glTF contents) share. No assimp type appears here: its scene stays in the .cc.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/mesh.h"

namespace nook {

// Where the caller wants the vertices. `point` maps a point of the file (after the glTF/FBX/...
// node transforms, in the file's own axes and units) to the caller's frame, in double; it may
// throw nook::InputError. `normal` maps a normal the same way (the result is normalised).
struct SceneFrame {
  std::function<Eigen::Vector3d(const Eigen::Vector3d&)> point;
  Eigen::Matrix3d normal = Eigen::Matrix3d::Identity();
};

// A model as assimp read it, in the caller's frame.
struct ImportedScene {
  // Triangles, per-triangle groups (the node holding each mesh, else the mesh name) and materials
  // (textures resolved against the source's folder; refused outside it unless allowed), per-vertex
  // normals, uvs and colours (each empty when the source has none). `positions` is empty: the
  // vertices are in `positions_in_frame` until the caller picks the mesh origin.
  Mesh mesh;
  std::vector<Eigen::Vector3d> positions_in_frame;
  int skipped_faces = 0;  // points and lines
};

// Reads a model file: the checks of core/model_files.h first, then assimp (faces checked before it
// triangulates). Throws nook::InputError naming the file when it cannot be read, a face has 0 or
// more than kMaxPolygonCorners corners, an index or material is out of range, or a vertex maps
// to a non-finite point or one beyond kMaxCoordinateM ("mesh \"roof\" vertex 12 = (...)").
ImportedScene ImportSceneFile(const std::filesystem::path& path, bool allow_outside_files, const SceneFrame& frame);

// The same for a model held in memory (an embedded GLB): `hint` is its format's extension
// ("glb"); `source` names it in messages, and its folder is where its textures are looked for.
// The bytes are checked as CheckGlbBytes (core/model_files.h) does when `hint` is "glb".
ImportedScene ImportSceneBytes(std::string_view bytes, const char* hint, const std::filesystem::path& source,
                               bool allow_outside_files, const SceneFrame& frame);

// Stores `positions_in_frame` in mesh->positions relative to their bounding-box centre rounded to
// whole metres (mesh->origin_m), checks the mesh (Mesh::Validate) and, when `orient_outward`,
// turns round faces wound inwards, logging how many with `name`.
void PlaceVertices(const std::vector<Eigen::Vector3d>& positions_in_frame, bool orient_outward, const std::string& name,
                   Mesh* mesh);

}  // namespace nook
