#include "core/obj_writer.h"

#include <cctype>
#include <cstdio>
#include <string>

#include "core/error.h"
#include "core/file_util.h"

namespace nook {
namespace fs = std::filesystem;

namespace {

// OBJ and MTL names end at whitespace; keep them one token.
std::string ObjName(const std::string& name) {
  std::string result = name.empty() ? std::string("unnamed") : name;
  for (char& c : result) {
    if (std::isspace(static_cast<unsigned char>(c))) c = '_';
  }
  return result;
}

void AppendFormatted(std::string* out, const char* format, double a, double b, double c) {
  char buffer[128];
  const int n = std::snprintf(buffer, sizeof(buffer), format, a, b, c);
  out->append(buffer, static_cast<size_t>(n));
}

// The texture path as MTL should name it: relative to the OBJ folder when it lies below it.
std::string TextureReference(const Material& material, const fs::path& obj_dir) {
  if (!material.diffuse_texture.empty()) {
    const fs::path texture(material.diffuse_texture);
    if (!texture.is_absolute()) return texture.generic_string();
    const fs::path relative =
        texture.lexically_normal().lexically_relative(fs::absolute(obj_dir).lexically_normal());
    if (!relative.empty()) return relative.generic_string();
    return texture.generic_string();
  }
  return material.diffuse_texture_name;
}

std::string MtlText(const Mesh& mesh, const fs::path& obj_dir) {
  std::string out = "# nook: materials\n";
  for (const Material& material : mesh.materials) {
    out += "\nnewmtl " + ObjName(material.name) + "\n";
    AppendFormatted(&out, "Ka %.4f %.4f %.4f\n", 0.0, 0.0, 0.0);
    AppendFormatted(&out, "Kd %.4f %.4f %.4f\n", material.diffuse_rgb.x(), material.diffuse_rgb.y(),
                    material.diffuse_rgb.z());
    AppendFormatted(&out, "Ks %.4f %.4f %.4f\n", 0.0, 0.0, 0.0);
    out += "d 1\nillum 1\n";
    const std::string texture = TextureReference(material, obj_dir);
    if (!texture.empty()) out += "map_Kd " + texture + "\n";
  }
  return out;
}

std::string ObjText(const Mesh& mesh, const std::string& mtl_name) {
  const bool has_uvs = !mesh.uvs.empty();
  const bool has_normals = !mesh.normals.empty();
  std::string out;
  out.reserve(static_cast<size_t>(mesh.NumVertices()) * 100 + static_cast<size_t>(mesh.NumTriangles()) * 40);
  out += "# nook: " + std::to_string(mesh.NumVertices()) + " vertices, " +
         std::to_string(mesh.NumTriangles()) + " triangles\n";
  out += "mtllib " + mtl_name + "\n";
  for (int i = 0; i < mesh.NumVertices(); ++i) {
    const Eigen::Vector3d p = mesh.Vertex(i);
    AppendFormatted(&out, "v %.6f %.6f %.6f\n", p.x(), p.y(), p.z());
  }
  if (has_uvs) {
    for (const Eigen::Vector2f& uv : mesh.uvs) {
      char buffer[96];
      const int n = std::snprintf(buffer, sizeof(buffer), "vt %.6f %.6f\n", uv.x(), uv.y());
      out.append(buffer, static_cast<size_t>(n));
    }
  }
  if (has_normals) {
    for (const Eigen::Vector3f& n : mesh.normals) {
      AppendFormatted(&out, "vn %.5f %.5f %.5f\n", n.x(), n.y(), n.z());
    }
  }
  // Triangles grouped by group (Mesh::groups order), then in mesh order within a group.
  std::vector<std::vector<int>> triangles_of_group(mesh.groups.size());
  for (int t = 0; t < mesh.NumTriangles(); ++t) triangles_of_group[mesh.triangle_group[t]].push_back(t);
  for (size_t g = 0; g < mesh.groups.size(); ++g) {
    if (triangles_of_group[g].empty()) continue;
    const std::string name = ObjName(mesh.groups[g]);
    out += "o " + name + "\ng " + name + "\n";
    int material = -1;
    for (const int t : triangles_of_group[g]) {
      if (mesh.triangle_material[t] != material) {
        material = mesh.triangle_material[t];
        out += "usemtl " + ObjName(mesh.materials[material].name) + "\n";
      }
      out += "f";
      for (int k = 0; k < 3; ++k) {
        const std::string index = std::to_string(mesh.triangles[t][k] + 1);  // OBJ counts from 1
        out += " " + index;
        if (has_uvs && has_normals) {
          out += "/" + index + "/" + index;
        } else if (has_uvs) {
          out += "/" + index;
        } else if (has_normals) {
          out += "//" + index;
        }
      }
      out += "\n";
    }
  }
  return out;
}

}  // namespace

void WriteObj(const Mesh& mesh, const fs::path& obj_path) {
  mesh.Validate();
  fs::path mtl_path = obj_path;
  mtl_path.replace_extension(".mtl");
  const fs::path obj_dir = obj_path.has_parent_path() ? obj_path.parent_path() : fs::path(".");
  WriteFileAtomically(mtl_path, MtlText(mesh, obj_dir));
  WriteFileAtomically(obj_path, ObjText(mesh, mtl_path.filename().string()));
}

}  // namespace nook
