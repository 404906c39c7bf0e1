// Structure lines and elementary strip units (paper 3.4, Eq. 1 and 2).
//
// A StructureLine is a segment l_i on an object's sketch (a body face, a plane, an extracted
// contour segment, a line object) with the side the camera stands on. BuildStripUnits projects its
// samples onto the real proxy along the sketch normal (rays both ways, the nearest surface facing
// the camera wins), takes IN_i = normalize(sum of the hit triangles' normals) and places viewpoints
// v_ij = p_ij + IN_i * d spaced by the forward overlap. A TopLine is a nadir strip over a top
// polygon, flown at d above the highest surface under it.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/mission.h"
#include "core/plan.h"
#include "core/ray_caster.h"
#include "planner/geometry2d.h"
#include "planner/planner.h"

namespace nook::planner {

// The quantities of Eq. 1 and 2 for one camera and requirement set.
struct StripGeometry {
  double gsd_m = 0.0;
  double stand_off_m = 0.0;        // d (f_px * GSD, or more when the clearance demands it)
  double footprint_width_m = 0.0;  // W = GSD * width_px, along a strip (landscape camera)
  double footprint_height_m = 0.0; // H = GSD * height_px, across strips
  double line_spacing_m = 0.0;     // (1 - side_overlap) * H
  double shot_spacing_m = 0.0;     // (1 - forward_overlap) * W
  double clearance_m = 0.0;        // min_clearance_m

  // The same camera closer to the surface: footprints and spacings scale with the distance, so the
  // overlaps hold (and the GSD gets finer).
  StripGeometry AtStandOff(double stand_off_m) const;

  static StripGeometry Make(const Camera& camera, const Requirements& requirements, double stand_off_m);
};

// Centres (from the start, metres) of the footprints that cover [0, length_m]: the count of Eq. 1,
// n = ceil((L - F) / s) + 1 (or + 3 with stereo_ends, so the ends lie in two footprints), spaced
// exactly `spacing_m` (the requested overlap) and centred on the segment, so the outer footprints
// reach (or pass) both ends. One centre at L/2 when one footprint suffices.
std::vector<double> FootprintCentres(double length_m, double footprint_m, double spacing_m, bool stereo_ends);

struct StructureLine {
  int object = 0;
  std::string kind = "facade";  // StripUnit kind: facade, line, point
  int face = -1;
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d end_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d sketch_normal = Eigen::Vector3d::UnitX();  // unit, towards the camera
  bool project = true;        // false: the line already lies on the surface (line, point objects)
  double search_in_m = 0.0;   // projection: how far behind the sketch the surface may lie
  double search_out_m = 0.0;  // and how far in front
  std::optional<Eigen::Vector3d> direction;  // IN_i given by the user (overrides the normals)
  double footprint_along_m = 0.0;  // footprint and shot spacing along the line (W, or H when
  double spacing_along_m = 0.0;    // the line is closer to vertical)
  bool single_shot = false;        // point objects: one viewpoint at start_m
  double stand_off_m = 0.0;        // > 0: overrides the geometry's d (a street canyon, see below)
  // Lines made together (one face, one contour segment) form a group; when something stands in
  // front of it closer than d + clearance, the planner re-plans the group's band
  // [across_lo_m, across_hi_m] (offsets along `across` from this line) at the distance that fits.
  int group = -1;  // -1: never re-planned (line and point objects)
  Eigen::Vector3d across = Eigen::Vector3d::UnitZ();
  double across_lo_m = 0.0, across_hi_m = 0.0;
};

// A nadir strip (body or extracted top): band [across_m - half_band, across_m + half_band] of the
// polygon, flown along `axis` at d above the highest surface found under it.
struct TopLine {
  int object = 0;
  Polygon2 polygon;                              // the top, XY, counter-clockwise
  Eigen::Vector2d axis = Eigen::Vector2d::UnitX();   // strip direction (long side of the rectangle)
  Eigen::Vector2d across = Eigen::Vector2d::UnitY(); // perpendicular
  double across_m = 0.0;                         // band centre coordinate along `across`
  double min_along_m = 0.0, max_along_m = 0.0;   // polygon extent in the band along `axis`
  double z_floor_m = 0.0;    // surfaces below this do not count (the body's z_min)
  double z_ceiling_m = 0.0;  // rays start here (above everything)
  // Every horizontal level under the band gets its own strip (a body's terraces, eave tops and
  // lower roofs); a plane's top is one level.
  bool levels = false;
  // Surface photographed by roof strips (roof_planes.h): it bounds a level's clearance but is
  // no level itself. Per mesh triangle; null: none.
  std::shared_ptr<const std::vector<uint8_t>> roof_planes;
};

// The surface under a top line's band, sampled from above: height, and position along/across.
struct TopSample {
  double z_m = 0.0, along_m = 0.0, across_m = 0.0;
  bool level = true;  // false on a roof plane (TopLine::roof_planes)
};

// One nadir strip of a top line: a contiguous run along the band of the surface of one level.
struct TopLevelRun {
  double level_z_m = 0.0;  // the highest surface of the level (the strip flies d above it)
  double min_along_m = 0.0, max_along_m = 0.0;
};

// The levels under a top line's band from its downward samples: the highest surface and all
// within top_level_depth_fraction x d below it form a level (so its GSD stays within 1 + that
// fraction of the target), then the highest of the rest, ... Lower levels count when the line
// has `levels`, stand at least top_level_min_height_m above its floor (not the ground around a
// building) and number at most max_top_levels. A lower level's camera flies d above it only where
// no surface near the flight line (within clearance + top_level_margin_m) rises closer than that
// beneath it (the storeys above); its positions split into runs at gaps over half a footprint.
std::vector<TopLevelRun> TopLevelRuns(const TopLine& line, std::vector<TopSample> under, const StripGeometry& geometry,
                                      const PlannerOptions& options);

// One strip before ids, safety and convergent copies.
struct BuiltStrip {
  int object = 0;
  std::string kind;
  int face = -1;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // IN_i
  std::vector<Viewpoint> viewpoints;
  bool surface_found = false;  // the projection met the proxy (or the line needs none)
  // Largest stand-off that keeps min_clearance_m from whatever stands in front of the targets
  // along IN (infinity when nothing does within d + clearance).
  double free_stand_off_m = std::numeric_limits<double>::infinity();
};

// Facade, line and point strips: one per structure line, in input order. Lines whose projection
// finds no surface come back with surface_found = false and no viewpoints.
std::vector<BuiltStrip> BuildStripUnits(std::span<const StructureLine> lines, const StripGeometry& geometry,
                                        const RayCaster& caster, const PlannerOptions& options);

// The nadir bands of a top polygon (lines spaced by the side overlap across the short side of its
// minimum-area rectangle; strips along the long side).
std::vector<TopLine> MakeTopLines(int object, const Polygon2& polygon, double z_floor_m, double z_ceiling_m,
                                  const StripGeometry& geometry);
// Nadir strips, per top line in input order one per level run (TopLevelRuns); a line whose band
// has no surface gives one strip without viewpoints (surface_found false).
std::vector<BuiltStrip> BuildTopStrips(std::span<const TopLine> lines, const StripGeometry& geometry,
                                       const RayCaster& caster, const PlannerOptions& options);

// Heading and pitch of a camera looking along `view` whose image x axis should lie along
// `strip_direction` when the view is vertical (nadir/zenith).
void OrientCamera(const Eigen::Vector3d& view, const Eigen::Vector3d& strip_direction, double* heading_deg,
                  double* pitch_deg);

}  // namespace nook::planner
