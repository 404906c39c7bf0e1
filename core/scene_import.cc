#include "core/scene_import.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/limits.h"
#include "core/logging.h"
#include "core/model_files.h"
#include "core/orientation.h"
#include "core/ray_caster.h"

namespace nook {
namespace fs = std::filesystem;

namespace {

// assimp's OBJ/MTL reader cuts texture names at the first space ("Wood 02.jpg" -> "Wood"), and real
// exports are full of such names. Read the MTL files' map_Kd lines ourselves to restore them.
std::map<std::string, std::string> ReadMtlDiffuseMaps(const fs::path& obj_path) {
  std::map<std::string, std::string> map_by_material;
  std::ifstream obj(obj_path);
  std::string line;
  std::vector<fs::path> libraries;
  while (std::getline(obj, line)) {
    if (line.rfind("mtllib", 0) == 0 && line.size() > 7) {
      std::string name = line.substr(7);
      while (!name.empty() && (name.back() == '\r' || name.back() == ' ')) name.pop_back();
      libraries.push_back(obj_path.parent_path() / name);
    }
  }
  for (const fs::path& library : libraries) {
    std::ifstream mtl(library);
    std::string material;
    while (std::getline(mtl, line)) {
      while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
      const size_t start = line.find_first_not_of(" \t");
      if (start == std::string::npos) continue;
      line = line.substr(start);
      if (line.rfind("newmtl ", 0) == 0) {
        material = line.substr(7);
      } else if (line.rfind("map_Kd ", 0) == 0 && !material.empty()) {
        std::string value = line.substr(7);
        // Options such as "-s 1 1 1" precede the name; names themselves may contain spaces.
        while (value.rfind("-", 0) == 0) {
          std::istringstream options(value);
          std::string flag;
          options >> flag;
          const int arguments = (flag == "-s" || flag == "-o" || flag == "-t") ? 3
                                : (flag == "-mm") ? 2 : 1;
          for (int i = 0; i < arguments; ++i) options >> flag;
          std::getline(options, value);
          const size_t first = value.find_first_not_of(" \t");
          value = first == std::string::npos ? "" : value.substr(first);
        }
        map_by_material[material] = value;
      }
    }
  }
  return map_by_material;
}

std::string LowerExtension(const fs::path& path) {
  std::string extension = path.extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return extension;
}

struct SceneCollector {
  const aiScene* scene;
  const SceneFrame& frame;
  fs::path file;  // for messages
  std::vector<Eigen::Vector3d> positions;  // double until the origin is known
  Mesh mesh;
  std::map<std::string, int> group_index;
  bool has_normals = false, has_uvs = false, has_colors = false;
  int skipped_faces = 0;

  int GroupIndex(const std::string& name) {
    auto [it, inserted] = group_index.emplace(name, static_cast<int>(mesh.groups.size()));
    if (inserted) mesh.groups.push_back(name);
    return it->second;
  }

  void Visit(const aiNode* node, const aiMatrix4x4& parent) {
    const aiMatrix4x4 transform = parent * node->mTransformation;
    aiMatrix3x3 normal_transform(transform);
    normal_transform.Inverse().Transpose();
    for (unsigned k = 0; k < node->mNumMeshes; ++k) {
      const aiMesh* source = scene->mMeshes[node->mMeshes[k]];
      std::string group = node->mName.length ? node->mName.C_Str() : "";
      if (group.empty() || group == "defaultobject" || node == scene->mRootNode) {
        group = source->mName.length ? source->mName.C_Str() : "default";
      }
      AddMesh(*source, transform, normal_transform, GroupIndex(group));
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) Visit(node->mChildren[c], transform);
  }

  void AddMesh(const aiMesh& source, const aiMatrix4x4& transform, const aiMatrix3x3& normal_transform,
               int group) {
    const int base = static_cast<int>(positions.size());
    const std::string mesh_name = source.mName.length ? source.mName.C_Str() : "unnamed";
    if (positions.size() + source.mNumVertices > kMaxMeshElements) {
      throw InputError(file.string() + ": more than " + std::to_string(kMaxMeshElements) +
                       " vertices; at most that many are read (docs/limits.md)");
    }
    for (unsigned i = 0; i < source.mNumVertices; ++i) {
      const aiVector3D v = transform * source.mVertices[i];
      const Eigen::Vector3d position = frame.point(Eigen::Vector3d(v.x, v.y, v.z));
      if (!position.allFinite() || position.cwiseAbs().maxCoeff() > kMaxCoordinateM) {
        std::ostringstream message;
        message << file.string() << ": mesh \"" << mesh_name << "\" vertex " << i << " = (" << position.x() << ", "
                << position.y() << ", " << position.z() << "): "
                << (position.allFinite() ? "beyond +-1e8 m (docs/limits.md)" : "not a finite number");
        throw InputError(message.str());
      }
      positions.push_back(position);
      Eigen::Vector3f normal = Eigen::Vector3f::Zero();
      if (source.HasNormals()) {
        aiVector3D n = normal_transform * source.mNormals[i];
        n.Normalize();
        const Eigen::Vector3d nd = frame.normal * Eigen::Vector3d(n.x, n.y, n.z);
        if (nd.norm() > 0) normal = nd.normalized().cast<float>();  // else zero: NaN or degenerate
        has_normals = true;
      }
      mesh.normals.push_back(normal);
      Eigen::Vector2f uv = Eigen::Vector2f::Zero();
      if (source.HasTextureCoords(0)) {
        uv = Eigen::Vector2f(source.mTextureCoords[0][i].x, source.mTextureCoords[0][i].y);
        has_uvs = true;
      }
      mesh.uvs.push_back(uv);
      Eigen::Vector3f color = Eigen::Vector3f::Ones();
      if (source.HasVertexColors(0)) {
        const aiColor4D& c = source.mColors[0][i];
        color = Eigen::Vector3f(c.r, c.g, c.b);
        has_colors = true;
      }
      mesh.colors.push_back(color);
    }
    for (unsigned f = 0; f < source.mNumFaces; ++f) {
      const aiFace& face = source.mFaces[f];
      if (face.mNumIndices != 3) {
        ++skipped_faces;
        continue;
      }
      for (unsigned k = 0; k < 3; ++k) {
        if (face.mIndices[k] >= source.mNumVertices) {
          throw InputError(file.string() + ": mesh \"" + mesh_name + "\" face " + std::to_string(f) +
                           " refers to vertex " + std::to_string(face.mIndices[k]) + "; the mesh has " +
                           std::to_string(source.mNumVertices) + " vertices");
        }
      }
      if (source.mMaterialIndex >= scene->mNumMaterials && scene->mNumMaterials > 0) {
        throw InputError(file.string() + ": mesh \"" + mesh_name + "\" refers to material " +
                         std::to_string(source.mMaterialIndex) + "; the file has " +
                         std::to_string(scene->mNumMaterials));
      }
      mesh.triangles.emplace_back(base + static_cast<int>(face.mIndices[0]),
                                  base + static_cast<int>(face.mIndices[1]),
                                  base + static_cast<int>(face.mIndices[2]));
      mesh.triangle_material.push_back(static_cast<int>(source.mMaterialIndex));
      mesh.triangle_group.push_back(group);
    }
  }
};

// The faces as the file has them, before assimp triangulates: its TriangulateProcess fails an
// assertion (abort) on a face without corners, which its lenient text readers make of a broken
// line (a PLY face count "x"), and a polygon of more corners would take quadratic time.
void CheckFaces(const aiScene& scene, const fs::path& path) {
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[m];
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const unsigned corners = mesh.mFaces[f].mNumIndices;
      if (corners == 0 || corners > kMaxPolygonCorners) {
        throw InputError(path.string() + ": mesh \"" + (mesh.mName.length ? mesh.mName.C_Str() : "unnamed") +
                         "\" face " + std::to_string(f) + " has " + std::to_string(corners) + " corners; 1 to " +
                         std::to_string(kMaxPolygonCorners) + " are read (docs/limits.md)");
      }
    }
  }
}

std::vector<Material> ReadMaterials(const aiScene& scene, const fs::path& path, bool allow_outside_files) {
  const bool is_obj = LowerExtension(path) == ".obj";
  const auto mtl_maps = is_obj ? ReadMtlDiffuseMaps(path) : std::map<std::string, std::string>{};
  std::vector<Material> materials;
  for (unsigned m = 0; m < scene.mNumMaterials; ++m) {
    const aiMaterial& source = *scene.mMaterials[m];
    Material material;
    aiString name;
    if (source.Get(AI_MATKEY_NAME, name) == AI_SUCCESS) material.name = name.C_Str();
    aiColor3D diffuse;
    if (source.Get(AI_MATKEY_COLOR_DIFFUSE, diffuse) == AI_SUCCESS) {
      material.diffuse_rgb = Eigen::Vector3f(diffuse.r, diffuse.g, diffuse.b);
    }
    aiString texture;
    if (source.GetTexture(aiTextureType_DIFFUSE, 0, &texture) == AI_SUCCESS ||
        source.GetTexture(aiTextureType_BASE_COLOR, 0, &texture) == AI_SUCCESS) {
      material.diffuse_texture_name = texture.C_Str();
    }
    if (auto it = mtl_maps.find(material.name); it != mtl_maps.end()) {
      material.diffuse_texture_name = it->second;
    }
    if (!material.diffuse_texture_name.empty()) {
      if (material.diffuse_texture_name[0] == '*') {
        material.diffuse_texture = "";  // embedded (GLB): not supported as a file
      } else {
        std::string relative = material.diffuse_texture_name;
        for (char& c : relative) if (c == '\\') c = '/';
        const fs::path resolved = fs::path(relative).is_absolute() ? fs::path(relative)
                                                                    : path.parent_path() / relative;
        material.diffuse_texture = resolved.lexically_normal().string();
        std::error_code error;
        material.diffuse_texture_found = fs::is_regular_file(resolved, error);
        // A texture outside the model's folder is refused unless the mission allows it, as OBJ and
        // glTF references are before assimp reads them (core/model_files.h): this is where FBX,
        // DAE, 3DS and the other formats' textures are known.
        const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
        if (material.diffuse_texture_found && !allow_outside_files && !IsInsideFolder(resolved, folder)) {
          throw InputError(path.string() + ": material \"" + material.name + "\": texture \"" +
                           material.diffuse_texture_name + "\" lies outside the model's folder " +
                           fs::absolute(folder).lexically_normal().string() +
                           "; refused (set proxy.allow_outside_files: true to allow it)");
        }
      }
    }
    materials.push_back(material);
  }
  if (materials.empty()) materials.push_back(Material{"default"});
  return materials;
}

// Reads the scene assimp made of `path` (a file, or the bytes it names) into the caller's frame.
ImportedScene Collect(const aiScene& scene, const fs::path& path, bool allow_outside_files, const SceneFrame& frame) {
  SceneCollector collector{&scene, frame, path, {}, {}, {}};
  collector.mesh.materials = ReadMaterials(scene, path, allow_outside_files);
  collector.Visit(scene.mRootNode, aiMatrix4x4());
  ImportedScene imported;
  imported.mesh = std::move(collector.mesh);
  imported.positions_in_frame = std::move(collector.positions);
  imported.skipped_faces = collector.skipped_faces;
  if (!collector.has_normals) imported.mesh.normals.clear();
  if (!collector.has_uvs) imported.mesh.uvs.clear();
  if (!collector.has_colors) imported.mesh.colors.clear();
  return imported;
}

// Reads with `read` (ReadFile or ReadFileFromMemory, no post-processing), checks the faces as the
// file has them, then triangulates: keep every triangle as written (no degenerate removal, no
// vertex welding that could drop faces), so counts match the file; node transforms are applied
// by the collector.
template <typename Read>
ImportedScene Import(Read read, const fs::path& path, bool allow_outside_files, const SceneFrame& frame) {
  Assimp::Importer importer;
  auto fail_unless_read = [&](const aiScene* scene) {
    if (scene && scene->mRootNode && !(scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) return scene;
    std::string reason = importer.GetErrorString();
    if (reason.empty()) reason = "unknown error";
    throw InputError(path.string() + ": cannot read this model (assimp: " + reason + ")");
  };
  CheckFaces(*fail_unless_read(read(importer)), path);
  const aiScene* scene = fail_unless_read(importer.ApplyPostProcessing(aiProcess_Triangulate));
  return Collect(*scene, path, allow_outside_files, frame);
}

}  // namespace

ImportedScene ImportSceneFile(const fs::path& path, bool allow_outside_files, const SceneFrame& frame) {
  CheckModelFiles(path, allow_outside_files);
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw InputError(path.string() + ": mesh file cannot be opened for reading");
  }
  return Import([&](Assimp::Importer& importer) { return importer.ReadFile(path.string(), 0); }, path,
                allow_outside_files, frame);
}

ImportedScene ImportSceneBytes(std::string_view bytes, const char* hint, const fs::path& source, bool allow_outside_files,
                               const SceneFrame& frame) {
  if (std::string_view(hint) == "glb") CheckGlbBytes(bytes, source, allow_outside_files);
  return Import(
      [&](Assimp::Importer& importer) { return importer.ReadFileFromMemory(bytes.data(), bytes.size(), 0, hint); },
      source, allow_outside_files, frame);
}

void PlaceVertices(const std::vector<Eigen::Vector3d>& positions_in_frame, bool orient_outward, const std::string& name,
                   Mesh* mesh) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const Eigen::Vector3d& p : positions_in_frame) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  mesh->origin_m = positions_in_frame.empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(((lo + hi) / 2).array().round());
  mesh->positions.clear();
  mesh->positions.reserve(positions_in_frame.size());
  for (const Eigen::Vector3d& p : positions_in_frame) mesh->positions.push_back((p - mesh->origin_m).cast<float>());
  mesh->Validate();
  if (orient_outward) {
    const RayCaster caster(*mesh);
    const OrientationReport oriented = OrientFacesOutward(mesh, caster);
    if (oriented.flipped > 0) {
      NOOK_LOG(kInfo) << name << ": " << oriented.flipped << " faces (" << std::round(oriented.flipped_area_m2 * 10) / 10
                      << " m2) were wound inwards; turned round";
    }
  }
}

}  // namespace nook
