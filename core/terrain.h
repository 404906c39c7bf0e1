// Terrain: the large connected surface at the base of the scene (a ground slab, a terrain TIN,
// the street surface of a city model). It is context for the evaluation, not a target, unless an
// object or evaluation.target asks for it (docs/evaluation.md "Target surface").
//
// Terrain that a reader knows to be terrain (a DEM, core/dem_terrain.h) is in the group named
// kTerrainGroup: its up-facing triangles are terrain whatever the rule below says (a building
// whose floor lies below the DEM would otherwise be the base of the scene).
//
// Rule: triangles that face up (normal within terrain_max_slope_deg of +Z) are joined into
// connected pieces over shared corners (corners welded at 1 mm, so unwelded exports join too).
// A piece is terrain when it reaches down to the lowest point of the scene (within base_tolerance_m)
// and spans at least min_extent_fraction of the scene's horizontal extent. A roof never reaches
// the base of the scene; a terrace, a courtyard floor or a plinth does not span it.
#pragma once

#include <cstdint>
#include <vector>

#include "core/mesh.h"

namespace nook {

inline constexpr const char* kTerrainGroup = "terrain";

struct TerrainOptions {
  double max_slope_deg = 60.0;
  double base_tolerance_m = 1.0;
  double min_extent_fraction = 0.5;  // of the larger side of the scene's XY bounding box
};

struct Terrain {
  std::vector<uint8_t> mask;  // per mesh triangle: 1 when terrain
  int triangles = 0;
  double area_m2 = 0.0;
  int pieces = 0;  // connected pieces found to be terrain
};

Terrain DetectTerrain(const Mesh& mesh, const TerrainOptions& options = {});

}  // namespace nook
