// Triangulating planar polygons with holes, for the proxy readers that get polygons rather than
// triangles (CityJSON): each hole is joined to the outer ring by a bridge to a vertex it can see,
// then ears are clipped (D. Eberly, "Triangulation by Ear Clipping", 2002; the method of mapbox's
// earcut). Quadratic in the corners: callers bound them (kMaxPolygonCorners, core/limits.h).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace nook {

struct PolygonTriangulation {
  // Indices into the rings' points numbered in order (rings[0][0] is 0, rings[1][0] is
  // rings[0].size(), ...), wound like rings[0]. Empty for a polygon of no area.
  std::vector<Eigen::Vector3i> triangles;
  // Corners clipped although they were no ear, to finish a ring that crosses itself (the
  // triangles may then overlap); 0 for a simple polygon.
  int forced_clips = 0;
  // Holes left out: fewer than 3 distinct points, or no vertex of the outer ring in sight (a
  // hole outside the outer ring).
  int holes_dropped = 0;
};

// Triangulates a polygon in the plane: rings[0] the outer boundary, the others holes, either
// winding each. Repeated and collinear corners are dropped, so no triangle has zero area.
PolygonTriangulation TriangulatePolygon(const std::vector<std::vector<Eigen::Vector2d>>& rings);

// Newell's normal of a closed ring (not normalised: its length is twice the area the ring
// encloses, its direction the one from which the ring runs counter-clockwise). Robust for rings
// that are not quite planar, as real roofs are.
Eigen::Vector3d NewellNormal(const std::vector<Eigen::Vector3d>& ring);

// A polygon in space: projected onto the plane through rings[0] normal to its Newell normal,
// triangulated there; the triangles are wound like rings[0] (their normals point along its
// Newell normal). Empty when rings[0] encloses no area.
PolygonTriangulation TriangulatePolygon(const std::vector<std::vector<Eigen::Vector3d>>& rings);

}  // namespace nook
