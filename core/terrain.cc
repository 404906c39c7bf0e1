#include "core/terrain.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include "core/pose.h"
#include "core/union_find.h"

namespace nook {
namespace {


// A corner's position welded to 1 mm, as a hash key.
uint64_t WeldKey(const Eigen::Vector3f& p) {
  auto q = [](float v) { return static_cast<uint64_t>(static_cast<int64_t>(std::llround(v * 1000.0)) & 0x1FFFFF); };
  return (q(p.x()) << 42) | (q(p.y()) << 21) | q(p.z());
}

}  // namespace

Terrain DetectTerrain(const Mesh& mesh, const TerrainOptions& options) {
  Terrain terrain;
  const int n = mesh.NumTriangles();
  terrain.mask.assign(n, 0);
  if (n == 0) return terrain;
  const double min_nz = std::cos(DegToRad(options.max_slope_deg));
  std::vector<uint8_t> up(n, 0);
  for (int t = 0; t < n; ++t) up[t] = mesh.FaceNormal(t).z() >= min_nz && mesh.TriangleArea(t) > 0;

  UnionFind pieces(n);
  std::unordered_map<uint64_t, int> first_at;  // welded corner -> first up-facing triangle there
  for (int t = 0; t < n; ++t) {
    if (!up[t]) continue;
    for (int k = 0; k < 3; ++k) {
      const auto [it, inserted] = first_at.emplace(WeldKey(mesh.positions[mesh.triangles[t][k]]), t);
      if (!inserted) pieces.Unite(t, it->second);
    }
  }

  Eigen::Vector3f lo = mesh.positions[0], hi = lo;
  for (const Eigen::Vector3f& p : mesh.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double scene_extent = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  struct Piece {
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
    Eigen::Vector3f hi = -lo;
  };
  std::unordered_map<int, Piece> bounds;
  for (int t = 0; t < n; ++t) {
    if (!up[t]) continue;
    Piece& piece = bounds[pieces.Find(t)];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& p = mesh.positions[mesh.triangles[t][k]];
      piece.lo = piece.lo.cwiseMin(p);
      piece.hi = piece.hi.cwiseMax(p);
    }
  }
  const auto named = std::find(mesh.groups.begin(), mesh.groups.end(), std::string(kTerrainGroup));
  const int terrain_group = named == mesh.groups.end() ? -1 : static_cast<int>(named - mesh.groups.begin());
  std::unordered_map<int, bool> is_terrain;
  if (terrain_group >= 0) {
    for (int t = 0; t < n; ++t) {
      if (up[t] && mesh.triangle_group[t] == terrain_group) is_terrain[pieces.Find(t)] = true;
    }
  }
  for (const auto& [root, piece] : bounds) {
    if (is_terrain[root]) {
      ++terrain.pieces;
      continue;
    }
    const double extent = std::max(piece.hi.x() - piece.lo.x(), piece.hi.y() - piece.lo.y());
    const bool at_base = piece.lo.z() - lo.z() <= options.base_tolerance_m;
    is_terrain[root] = at_base && extent >= options.min_extent_fraction * scene_extent;
    terrain.pieces += is_terrain[root];
  }
  for (int t = 0; t < n; ++t) {
    if (!up[t] || !is_terrain[pieces.Find(t)]) continue;
    terrain.mask[t] = 1;
    ++terrain.triangles;
    terrain.area_m2 += mesh.TriangleArea(t);
  }
  return terrain;
}

}  // namespace nook
