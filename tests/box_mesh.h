// Closed axis-aligned boxes for tests of orientation and exposure.
#pragma once

#include <Eigen/Core>

#include "core/mesh.h"

namespace nook::testing {

// A mesh with one material and one group ("all"), ready for AddBox.
inline Mesh EmptyBoxMesh() {
  Mesh mesh;
  mesh.materials.emplace_back();
  mesh.groups.push_back("all");
  return mesh;
}

// Appends the box [lo, hi] as 12 triangles wound counter-clockwise seen from outside, faces in the
// order -Z, +Z, -Y, +Y, -X, +X (two triangles each); returns the index of the first triangle.
inline int AddBox(Mesh* mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const int first_triangle = mesh->NumTriangles();
  const int first = mesh->NumVertices();
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d p((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z());
    mesh->positions.push_back((p - mesh->origin_m).cast<float>());
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    mesh->triangles.emplace_back(first + q[0], first + q[1], first + q[2]);
    mesh->triangles.emplace_back(first + q[0], first + q[2], first + q[3]);
    mesh->triangle_material.insert(mesh->triangle_material.end(), 2, 0);
    mesh->triangle_group.insert(mesh->triangle_group.end(), 2, 0);
  }
  return first_triangle;
}

}  // namespace nook::testing
