#include "apps/procedural/mesh_builder.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"

namespace nook::procedural {

namespace {
constexpr double kMinTriangleArea_m2 = 1e-6;

Eigen::Vector3d QuadNormal(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                           const Eigen::Vector3d& d) {
  // Cross product of the diagonals: twice the vector area, also for quads with a collapsed edge.
  return (c - a).cross(d - b);
}
}  // namespace

void FaceUvFrame(const Eigen::Vector3d& normal, Eigen::Vector3d* u_axis, Eigen::Vector3d* v_axis) {
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d u = up.cross(normal);
  if (u.norm() < 0.15) {  // within ~9 degrees of horizontal: map like a plan
    u = Eigen::Vector3d::UnitX();
    u = (u - normal * normal.dot(u)).normalized();
  } else {
    u.normalize();
  }
  *u_axis = u;
  *v_axis = normal.cross(u).normalized();
}

MeshBuilder::MeshBuilder(double max_cell_m) : max_cell_m_(max_cell_m) {
  NOOK_CHECK(max_cell_m > 0) << max_cell_m;
}

void MeshBuilder::AddMaterial(const MaterialSpec& spec) {
  for (const MaterialSpec& existing : material_specs_) {
    NOOK_CHECK(existing.name != spec.name) << "material declared twice: " << spec.name;
  }
  NOOK_CHECK(spec.texture_size_m > 0) << spec.name;
  material_specs_.push_back(spec);
  Material material;
  material.name = spec.name;
  material.diffuse_rgb = spec.diffuse_rgb;
  material.diffuse_texture_name = spec.texture_file;
  mesh_.materials.push_back(material);
  if (material_ < 0) material_ = 0;
}

void MeshBuilder::UseMaterial(const std::string& name) {
  for (size_t i = 0; i < material_specs_.size(); ++i) {
    if (material_specs_[i].name == name) {
      material_ = static_cast<int>(i);
      return;
    }
  }
  NOOK_CHECK(false) << "unknown material " << name;
}

const std::string& MeshBuilder::CurrentMaterial() const {
  NOOK_CHECK(material_ >= 0) << "no material declared";
  return material_specs_[material_].name;
}

void MeshBuilder::UseGroup(const std::string& name) {
  NOOK_CHECK(!name.empty());
  const auto it = std::find(mesh_.groups.begin(), mesh_.groups.end(), name);
  if (it != mesh_.groups.end()) {
    group_ = static_cast<int>(it - mesh_.groups.begin());
    return;
  }
  group_ = static_cast<int>(mesh_.groups.size());
  mesh_.groups.push_back(name);
}

int MeshBuilder::AddVertex(const Eigen::Vector3d& p, const Eigen::Vector3d& normal,
                           const Eigen::Vector3d& u_axis, const Eigen::Vector3d& v_axis) {
  const double scale = 1.0 / material_specs_[material_].texture_size_m;
  mesh_.positions.push_back((p - mesh_.origin_m).cast<float>());
  mesh_.normals.push_back(normal.cast<float>());
  const Eigen::Vector3d q = p - uv_origin_m_;
  mesh_.uvs.emplace_back(static_cast<float>(q.dot(u_axis) * scale),
                         static_cast<float>(q.dot(v_axis) * scale));
  return mesh_.NumVertices() - 1;
}

bool MeshBuilder::KeepTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                               const Eigen::Vector3d& normal) const {
  const Eigen::Vector3d cross = (b - a).cross(c - a);
  if (0.5 * cross.norm() < kMinTriangleArea_m2) return false;
  NOOK_CHECK(material_ >= 0 && group_ >= 0) << "UseMaterial/UseGroup before adding faces";
  NOOK_CHECK(cross.normalized().dot(normal) > 0.5)
      << "folded face: triangle normal " << cross.normalized().transpose() << " vs face normal "
      << normal.transpose();
  return true;
}

void MeshBuilder::PushTriangle(int i0, int i1, int i2) {
  mesh_.triangles.emplace_back(i0, i1, i2);
  mesh_.triangle_material.push_back(material_);
  mesh_.triangle_group.push_back(group_);
}

void MeshBuilder::Emit(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                       const Eigen::Vector3d& normal, const Eigen::Vector3d& u_axis,
                       const Eigen::Vector3d& v_axis) {
  if (!KeepTriangle(a, b, c, normal)) return;
  // Flat shading per triangle (a non-planar quad's halves differ a little); the UV frame stays the
  // face's, so the texture runs on across the diagonal.
  const Eigen::Vector3d triangle_normal = (b - a).cross(c - a).normalized();
  const int i0 = AddVertex(a, triangle_normal, u_axis, v_axis);
  const int i1 = AddVertex(b, triangle_normal, u_axis, v_axis);
  const int i2 = AddVertex(c, triangle_normal, u_axis, v_axis);
  PushTriangle(i0, i1, i2);
}

void MeshBuilder::AddTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  if (n.norm() < 2 * kMinTriangleArea_m2) return;
  const Eigen::Vector3d normal = n.normalized();
  Eigen::Vector3d u, v;
  FaceUvFrame(normal, &u, &v);
  Emit(a, b, c, normal, u, v);
}

void MeshBuilder::AddQuad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                          const Eigen::Vector3d& d) {
  const Eigen::Vector3d n = QuadNormal(a, b, c, d);
  if (n.norm() < 4 * kMinTriangleArea_m2) return;
  const Eigen::Vector3d normal = n.normalized();
  Eigen::Vector3d u_axis, v_axis;
  FaceUvFrame(normal, &u_axis, &v_axis);
  const int nu =
      std::max(1, static_cast<int>(std::ceil(std::max((b - a).norm(), (c - d).norm()) / max_cell_m_)));
  const int nv =
      std::max(1, static_cast<int>(std::ceil(std::max((d - a).norm(), (c - b).norm()) / max_cell_m_)));
  auto at = [&](int i, int j) -> Eigen::Vector3d {
    const double s = static_cast<double>(i) / nu, t = static_cast<double>(j) / nv;
    return (1 - s) * (1 - t) * a + s * (1 - t) * b + s * t * c + (1 - s) * t * d;
  };
  // A planar quad shares its grid's vertices (one normal); a bent one gets flat triangles.
  const double bend_m =
      std::max({std::abs((b - a).dot(normal)), std::abs((c - a).dot(normal)), std::abs((d - a).dot(normal))});
  const bool planar = bend_m < 1e-6;
  std::vector<int> grid(planar ? (nu + 1) * (nv + 1) : 0, -1);
  auto vertex = [&](int i, int j) {
    int& index = grid[j * (nu + 1) + i];
    if (index < 0) index = AddVertex(at(i, j), normal, u_axis, v_axis);
    return index;
  };
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const Eigen::Vector3d p00 = at(i, j), p10 = at(i + 1, j), p11 = at(i + 1, j + 1), p01 = at(i, j + 1);
      if (!planar) {
        Emit(p00, p10, p11, normal, u_axis, v_axis);
        Emit(p00, p11, p01, normal, u_axis, v_axis);
        continue;
      }
      if (KeepTriangle(p00, p10, p11, normal))
        PushTriangle(vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1));
      if (KeepTriangle(p00, p11, p01, normal))
        PushTriangle(vertex(i, j), vertex(i + 1, j + 1), vertex(i, j + 1));
    }
  }
}

void MeshBuilder::AddTriangleFacing(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c, const Eigen::Vector3d& outward) {
  if ((b - a).cross(c - a).dot(outward) >= 0) {
    AddTriangle(a, b, c);
  } else {
    AddTriangle(a, c, b);
  }
}

void MeshBuilder::AddQuadFacing(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                const Eigen::Vector3d& d, const Eigen::Vector3d& outward) {
  if (QuadNormal(a, b, c, d).dot(outward) >= 0) {
    AddQuad(a, b, c, d);
  } else {
    AddQuad(a, d, c, b);
  }
}

void MeshBuilder::AddConvexPolygon(const std::vector<Eigen::Vector3d>& corners) {
  NOOK_CHECK(corners.size() >= 3) << corners.size();
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (size_t i = 1; i + 1 < corners.size(); ++i) {
    n += (corners[i] - corners[0]).cross(corners[i + 1] - corners[0]);
  }
  if (n.norm() < 2 * kMinTriangleArea_m2) return;
  const Eigen::Vector3d normal = n.normalized();
  Eigen::Vector3d u, v;
  FaceUvFrame(normal, &u, &v);
  for (size_t i = 1; i + 1 < corners.size(); ++i) Emit(corners[0], corners[i], corners[i + 1], normal, u, v);
}

Mesh MeshBuilder::TakeMesh() {
  Mesh result = std::move(mesh_);
  mesh_ = Mesh();
  material_ = -1;
  group_ = -1;
  material_specs_.clear();
  uv_origin_m_.setZero();
  result.Validate();
  return result;
}

}  // namespace nook::procedural
