// The proxy model: a triangle mesh with materials, textures and groups.
//
// Frames: vertices are stored in float relative to `origin_m` (double), in the proxy frame: Z up,
// metres, after the loader applied the file's up axis and unit scale. Real models sit at UTM
// coordinates near 10^6 m, where float32 steps are ~6 cm; relative floats keep sub-millimetre
// precision. Point of vertex i in the proxy frame: origin_m + positions[i].cast<double>().
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace nook {

struct Material {
  std::string name;
  Eigen::Vector3f diffuse_rgb{0.8f, 0.8f, 0.8f};  // linear [0,1]
  // Resolved absolute path of the diffuse texture; empty when the material has none.
  std::string diffuse_texture;
  // Texture name as written in the model file (for messages).
  std::string diffuse_texture_name;
  bool diffuse_texture_found = false;
};

struct Mesh {
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3f> positions;  // relative to origin_m
  std::vector<Eigen::Vector3f> normals;    // per vertex, unit; empty or positions.size()
  std::vector<Eigen::Vector2f> uvs;        // per vertex, OpenGL convention (v up); empty or positions.size()
  std::vector<Eigen::Vector3f> colors;     // per vertex linear RGB; empty or positions.size()
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise seen from outside
  std::vector<int> triangle_material;      // index into materials, one per triangle
  std::vector<int> triangle_group;         // index into groups, one per triangle
  std::vector<Material> materials;         // at least one
  std::vector<std::string> groups;         // OBJ groups / assimp node or mesh names; at least one

  int NumTriangles() const { return static_cast<int>(triangles.size()); }
  int NumVertices() const { return static_cast<int>(positions.size()); }

  // Vertex i in the proxy frame (double).
  Eigen::Vector3d Vertex(int i) const { return origin_m + positions[i].cast<double>(); }
  // The three corners of triangle t in the proxy frame.
  void TriangleCorners(int t, Eigen::Vector3d* a, Eigen::Vector3d* b, Eigen::Vector3d* c) const;
  // Unit geometric normal (right-hand rule on the winding); zero for a degenerate triangle.
  Eigen::Vector3d FaceNormal(int t) const;
  double TriangleArea(int t) const;
  Eigen::Vector3d TriangleCentroid(int t) const;

  // Checks the invariants above (array sizes, index ranges); throws nook::InternalError.
  void Validate() const;
};

// Appends `other` to `mesh` (re-expressing its vertices relative to mesh.origin_m, merging
// materials and groups by name).
void AppendMesh(const Mesh& other, Mesh* mesh);

}  // namespace nook
