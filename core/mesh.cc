#include "core/mesh.h"

#include <Eigen/Geometry>
#include <map>

#include "core/error.h"

namespace nook {

void Mesh::TriangleCorners(int t, Eigen::Vector3d* a, Eigen::Vector3d* b, Eigen::Vector3d* c) const {
  const Eigen::Vector3i& tri = triangles[t];
  *a = Vertex(tri[0]);
  *b = Vertex(tri[1]);
  *c = Vertex(tri[2]);
}

Eigen::Vector3d Mesh::FaceNormal(int t) const {
  // Edges from the float positions directly: relative coordinates keep full precision.
  const Eigen::Vector3i& tri = triangles[t];
  const Eigen::Vector3d a = positions[tri[0]].cast<double>();
  const Eigen::Vector3d n = (positions[tri[1]].cast<double>() - a).cross(positions[tri[2]].cast<double>() - a);
  const double length = n.norm();
  return length > 0 ? Eigen::Vector3d(n / length) : Eigen::Vector3d::Zero();
}

double Mesh::TriangleArea(int t) const {
  const Eigen::Vector3i& tri = triangles[t];
  const Eigen::Vector3d a = positions[tri[0]].cast<double>();
  return 0.5 * (positions[tri[1]].cast<double>() - a).cross(positions[tri[2]].cast<double>() - a).norm();
}

Eigen::Vector3d Mesh::TriangleCentroid(int t) const {
  const Eigen::Vector3i& tri = triangles[t];
  return origin_m + (positions[tri[0]].cast<double>() + positions[tri[1]].cast<double>() +
                     positions[tri[2]].cast<double>()) / 3.0;
}

void Mesh::Validate() const {
  const size_t n = positions.size();
  NOOK_CHECK(normals.empty() || normals.size() == n) << "normals " << normals.size() << " vs " << n;
  NOOK_CHECK(uvs.empty() || uvs.size() == n) << "uvs " << uvs.size() << " vs " << n;
  NOOK_CHECK(colors.empty() || colors.size() == n) << "colors " << colors.size() << " vs " << n;
  NOOK_CHECK(triangle_material.size() == triangles.size());
  NOOK_CHECK(triangle_group.size() == triangles.size());
  NOOK_CHECK(!materials.empty());
  NOOK_CHECK(!groups.empty());
  for (size_t t = 0; t < triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      NOOK_CHECK(triangles[t][k] >= 0 && static_cast<size_t>(triangles[t][k]) < n)
          << "triangle " << t << " index " << triangles[t][k];
    }
    NOOK_CHECK(triangle_material[t] >= 0 && static_cast<size_t>(triangle_material[t]) < materials.size());
    NOOK_CHECK(triangle_group[t] >= 0 && static_cast<size_t>(triangle_group[t]) < groups.size());
  }
}

void AppendMesh(const Mesh& other, Mesh* mesh) {
  if (mesh->positions.empty() && mesh->materials.empty() && mesh->groups.empty()) {
    *mesh = other;  // appending to an empty mesh is a copy (keeps the origin)
    return;
  }
  const int vertex_offset = mesh->NumVertices();
  const Eigen::Vector3d shift = other.origin_m - mesh->origin_m;
  // A per-vertex attribute that only one side has is padded with `fill` on the other.
  auto pad = [&](auto& target, const auto& source, auto fill) {
    if (source.empty() && target.empty()) return;
    if (target.empty()) target.assign(vertex_offset, fill);
    if (source.empty()) {
      target.insert(target.end(), other.positions.size(), fill);
    } else {
      target.insert(target.end(), source.begin(), source.end());
    }
  };
  pad(mesh->normals, other.normals, Eigen::Vector3f::Zero().eval());
  pad(mesh->uvs, other.uvs, Eigen::Vector2f::Zero().eval());
  pad(mesh->colors, other.colors, Eigen::Vector3f::Ones().eval());
  for (const Eigen::Vector3f& p : other.positions) {
    mesh->positions.push_back((p.cast<double>() + shift).cast<float>());
  }
  auto index_by_name = [](auto& list, const std::string& name, auto make) {
    for (size_t i = 0; i < list.size(); ++i) {
      if (make(list[i]) == name) return static_cast<int>(i);
    }
    return -1;
  };
  std::vector<int> material_map, group_map;
  for (const Material& material : other.materials) {
    int index = index_by_name(mesh->materials, material.name, [](const Material& m) { return m.name; });
    if (index < 0) {
      index = static_cast<int>(mesh->materials.size());
      mesh->materials.push_back(material);
    }
    material_map.push_back(index);
  }
  for (const std::string& group : other.groups) {
    int index = index_by_name(mesh->groups, group, [](const std::string& g) { return g; });
    if (index < 0) {
      index = static_cast<int>(mesh->groups.size());
      mesh->groups.push_back(group);
    }
    group_map.push_back(index);
  }
  for (size_t t = 0; t < other.triangles.size(); ++t) {
    mesh->triangles.push_back(other.triangles[t] + Eigen::Vector3i::Constant(vertex_offset));
    mesh->triangle_material.push_back(material_map[other.triangle_material[t]]);
    mesh->triangle_group.push_back(group_map[other.triangle_group[t]]);
  }
}

}  // namespace nook
