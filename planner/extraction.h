// Automatic extraction of photographic objects (paper 3.3).
//
// The proxy (inside `region_m`) is split into buildings by connectivity (triangles sharing a
// corner, to 1 cm), each building is sliced with horizontal contour planes at its strip heights
// (Eq. 1), every cross-section is chained and simplified with Douglas-Peucker into line objects,
// and each building's top is divided along the short side of its minimum-area enclosing rectangle
// into nadir strips. Cross-section segments whose outside is another building (party walls) or
// lies closer than the clearance to one are left out: no camera can stand there.
#pragma once

#include <vector>

#include "core/mesh.h"
#include "core/mission.h"
#include "core/ray_caster.h"
#include "planner/geometry2d.h"
#include "planner/photographic_objects.h"
#include "planner/planner.h"
#include "planner/strip_units.h"

namespace nook::planner {

// A closed cross-section of a mesh at one height: the chained contour, counter-clockwise for an
// outer wall seen from above.
struct ContourSection {
  double z_m = 0.0;
  std::vector<Eigen::Vector2d> points;
  bool closed = false;
};

// Cross-sections of `triangles` (indices into the mesh) with the plane z = z_m, chained through
// shared edges (after welding corners to 1 cm). Only triangles within max_facade_tilt_deg of the
// vertical take part. Points run with the outside on the right (outward normals).
std::vector<ContourSection> SliceTriangles(const Mesh& mesh, const std::vector<int>& triangles,
                                           const std::vector<int>& welded, double z_m,
                                           double max_facade_tilt_deg);
// Welded vertex ids: vertices within the same 1 cm cell share the smallest index among them.
std::vector<int> WeldVertices(const Mesh& mesh);

// `footprint_m: "auto"`: the outline of the proxy inside `region` (all of it when empty) seen from
// above: its XY projection rasterised at 0.25 m, closed by 1 m, traced and simplified by
// Douglas-Peucker, so L and U shapes stay concave; the convex hull when that fails. Empty
// footprint when the region holds no surface.
struct AutoFootprint {
  Polygon2 footprint;  // counter-clockwise
  double z_min_m = 0.0;
  double z_max_m = 0.0;
  bool concave = false;  // the traced outline rather than the convex hull
};
AutoFootprint ExtractFootprint(const Mesh& mesh, const Polygon2& region, const StripGeometry& geometry,
                               const PlannerOptions& options);

// The `auto` object: line objects from cross-sections and nadir tops, per building.
ResolvedObject ResolveAuto(const Mission& mission, const PhotographicObjectSpec& object, const Mesh& mesh,
                           const RayCaster& caster, const StripGeometry& geometry, const PlannerOptions& options);

}  // namespace nook::planner
