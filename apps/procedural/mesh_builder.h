// Incremental construction of a textured, grouped proxy mesh from flat polygons.
//
// Faces are flat-shaded: each gets its own vertices (a subdivided planar quad shares them within
// the face), its geometric normal and planar UVs in metres divided by the material's texture size,
// so textures show at their real scale: u runs horizontally along the face (to the right seen from
// outside), v up the face (for horizontal faces: u = +X and v = +Y seen from above). Faces are given
// counter-clockwise seen from outside (or with an outward hint); degenerate triangles (area below
// 1e-6 m^2) are dropped.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace nook::procedural {

// A material of a generated asset: colour, texture file (beside the OBJ) and the side of the square
// the texture covers, which sets the UV scale.
struct MaterialSpec {
  std::string name;
  Eigen::Vector3f diffuse_rgb{0.8f, 0.8f, 0.8f};
  std::string texture_file;     // e.g. "brick.jpg"; empty for an untextured material
  double texture_size_m = 4.0;  // metres covered by one repetition of the texture
};

class MeshBuilder {
 public:
  // Quads longer than `max_cell_m` along an edge are split into a grid of cells, so big walls and
  // grounds do not end up as two huge triangles (per-triangle metrics, ray-caster precision).
  explicit MeshBuilder(double max_cell_m = 6.0);

  // Declares a material (names unique). The first one becomes current.
  void AddMaterial(const MaterialSpec& spec);
  // Selects the material (declared) and group (created on first use) of the following faces.
  void UseMaterial(const std::string& name);
  void UseGroup(const std::string& name);
  const std::string& CurrentMaterial() const;
  // UVs are measured from this point (default the origin), e.g. a storey's floor so that a wall
  // texture's dado starts at the floor.
  void SetUvOrigin(const Eigen::Vector3d& origin_m) { uv_origin_m_ = origin_m; }

  // Faces, counter-clockwise seen from outside; quads may be slightly non-planar (split a-c).
  void AddTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);
  void AddQuad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
               const Eigen::Vector3d& d);
  // Same, reversing the corner order when the winding normal points against `outward`.
  void AddTriangleFacing(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                         const Eigen::Vector3d& outward);
  void AddQuadFacing(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                     const Eigen::Vector3d& d, const Eigen::Vector3d& outward);
  // A convex planar polygon (fan triangulation), counter-clockwise seen from outside.
  void AddConvexPolygon(const std::vector<Eigen::Vector3d>& corners);

  const Mesh& mesh() const { return mesh_; }
  const std::vector<MaterialSpec>& materials() const { return material_specs_; }
  // The finished mesh (validated); the builder is left empty.
  Mesh TakeMesh();

 private:
  int AddVertex(const Eigen::Vector3d& p, const Eigen::Vector3d& normal, const Eigen::Vector3d& u_axis,
                const Eigen::Vector3d& v_axis);
  // False for a degenerate triangle; throws for one folded against the face normal.
  bool KeepTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                    const Eigen::Vector3d& normal) const;
  void PushTriangle(int i0, int i1, int i2);
  // Emits one triangle (own vertices, its own normal) with UVs from the face frame (u_axis, v_axis).
  void Emit(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
            const Eigen::Vector3d& normal, const Eigen::Vector3d& u_axis, const Eigen::Vector3d& v_axis);

  double max_cell_m_;
  Mesh mesh_;
  std::vector<MaterialSpec> material_specs_;
  int material_ = -1;
  int group_ = -1;
  Eigen::Vector3d uv_origin_m_ = Eigen::Vector3d::Zero();
};

// The UV frame of a face with unit normal `normal`: u horizontal (to the right seen from outside),
// v = normal x u (up the face); for (near-)horizontal faces u = +X.
void FaceUvFrame(const Eigen::Vector3d& normal, Eigen::Vector3d* u_axis, Eigen::Vector3d* v_axis);

}  // namespace nook::procedural
