// Sloped roofs (paper 3.4: the camera axis along the structure line's normal). A nadir strip sees
// a roof pitched at s degrees at incidence s, its pixels stretched by 1 / cos s across the slope
// (1.4 x at 45 degrees) and its far side foreshortened; a roof plane instead gets horizontal
// structure lines along its slope, spaced by the side overlap measured on the roof, each
// viewpoint d out along the roof's normal, looking straight at it (a pitch of s - 90 degrees,
// within any gimbal's range). The nadir strips then leave the roof planes out of their levels.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "core/mesh.h"
#include "planner/geometry2d.h"
#include "planner/planner.h"
#include "planner/strip_units.h"

namespace nook::planner {

struct RoofPlane {
  std::vector<Eigen::Vector3d> polygon;  // in the plane, the convex hull of its triangles
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // area-weighted, unit, facing up
  double area_m2 = 0.0;
  double slope_deg = 0.0;
  std::vector<int> triangles;
};

// The roof planes over `footprint` (grown by margin_m) between z_min_m and z_max_m + margin_m:
// up-facing triangles sloped between options.min_roof_slope_deg and the facade limit (90 -
// max_facade_tilt_deg), joined over shared edges whose normals agree within
// roof_plane_max_angle_deg; a piece is a plane when every triangle lies within that angle of its
// mean normal (a dome is none) and its area is at least min_roof_plane_fraction of a photo's
// footprint W x H (a dormer's roof is left to the nadir strips). Largest first.
std::vector<RoofPlane> FindRoofPlanes(const Mesh& mesh, const Polygon2& footprint, double z_min_m, double z_max_m,
                                      double margin_m, const StripGeometry& geometry, const PlannerOptions& options);

// The roof planes of a body or an extracted building as structure lines (kind "roof", Eq. 1 on
// the roof), and the mask of their triangles for its nadir strips (TopLine::roof_planes).
struct RoofStrips {
  std::vector<StructureLine> lines;
  std::shared_ptr<const std::vector<uint8_t>> triangles;  // per mesh triangle: 1 on a roof plane
  int planes = 0;
  double area_m2 = 0.0;
};
RoofStrips MakeRoofStrips(int object, const Mesh& mesh, const Polygon2& footprint, double z_min_m, double z_max_m,
                          const StripGeometry& geometry, const PlannerOptions& options);

}  // namespace nook::planner
