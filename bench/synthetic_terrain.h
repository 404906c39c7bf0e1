// A rolling height field of about `triangles` triangles over 200 x 200 m, vertex-coloured in a
// 4-cell checker, shared by the benchmarks that need a large mesh without real data.
#pragma once

#include <cmath>

#include "core/mesh.h"

namespace nook::bench {

inline Mesh MakeTerrain(int triangles) {
  const int n = static_cast<int>(std::sqrt(triangles / 2.0)) + 1;
  Mesh mesh;
  mesh.materials.push_back(Material{"terrain"});
  mesh.groups.push_back("terrain");
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double x = 200.0 * i / (n - 1) - 100, y = 200.0 * j / (n - 1) - 100;
      mesh.positions.emplace_back(x, y, 3 * std::sin(x / 7) * std::cos(y / 11));
      mesh.colors.emplace_back(0.3f + 0.3f * ((i / 4 + j / 4) % 2), 0.5f, 0.4f);
    }
  }
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      mesh.triangles.emplace_back(a, a + 1, a + n + 1);
      mesh.triangles.emplace_back(a, a + n + 1, a + n);
      mesh.triangle_material.insert(mesh.triangle_material.end(), 2, 0);
      mesh.triangle_group.insert(mesh.triangle_group.end(), 2, 0);
    }
  }
  return mesh;
}

}  // namespace nook::bench
