// Building parts from which the demo proxies are assembled: prisms and boxes, lofts between rings,
// eave skirts and hip/pyramid roofs over convex outlines, gable houses, crenellated parapets, stairs
// and the ground. All in the proxy frame (Z up, metres); every surface faces outward.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products in Frame
#include <string>
#include <vector>

#include "apps/procedural/mesh_builder.h"

namespace nook::procedural {

using Polygon2 = std::vector<Eigen::Vector2d>;  // XY outline, counter-clockwise seen from above
using Ring = std::vector<Eigen::Vector3d>;      // closed 3D loop, counter-clockwise seen from above

// Regular polygon as the mission file's "regular" body defines it (core/mission.h RegularPrism):
// corner k on the circle of `radius_m` at bearing rotation_deg - k * 360 / sides (clockwise from
// north = +Y), i.e. counter-clockwise seen from above.
Polygon2 RegularPolygon(int sides, const Eigen::Vector2d& center_m, double radius_m, double rotation_deg);
// Circumradius of a regular polygon with the given apothem (centre-to-side distance).
double RadiusFromApothem(int sides, double apothem_m);
// Axis-aligned rectangle, counter-clockwise from (min.x, min.y).
Polygon2 Rectangle(const Eigen::Vector2d& min_m, const Eigen::Vector2d& max_m);
// Moves every edge of a convex polygon inward by `inset_m` (outward when negative).
Polygon2 OffsetConvex(const Polygon2& polygon, double inset_m);
// Inserts segments_per_edge - 1 evenly spaced points on every edge.
Polygon2 Subdivide(const Polygon2& polygon, int segments_per_edge);
Ring AtHeight(const Polygon2& polygon, double z_m);

// Quads between two rings of equal size, joining point i of both; the surface faces
// tangent x (to - from): outward for a wall lofted upward from a counter-clockwise ring, downward for
// a soffit lofted from an inner ring to an outer one at the same height.
void AddLoft(MeshBuilder* builder, const Ring& from, const Ring& to);
// Fan from the centroid: facing up (counter-clockwise seen from above) or down.
void AddCap(MeshBuilder* builder, const Ring& ring, bool facing_up);
// Vertical prism over a convex footprint between z0 and z1, with optional top and bottom caps.
void AddPrism(MeshBuilder* builder, const Polygon2& footprint, double z0_m, double z1_m, bool top,
              bool bottom);

// A local, right-handed horizontal frame: `along` (unit, horizontal), across = Z x along, Z up.
struct Frame {
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d along = Eigen::Vector3d::UnitX();
  Eigen::Vector3d Across() const { return Eigen::Vector3d::UnitZ().cross(along); }
  Eigen::Vector3d ToWorld(double a, double c, double z) const {
    return origin_m + a * along + c * Across() + z * Eigen::Vector3d::UnitZ();
  }
  Eigen::Vector3d Direction(double a, double c, double z) const {
    return a * along + c * Across() + z * Eigen::Vector3d::UnitZ();
  }
};

// Faces of a box, for AddBox's mask.
enum BoxFace : unsigned {
  kBoxBottom = 1,
  kBoxTop = 2,
  kBoxMinA = 4,
  kBoxMaxA = 8,
  kBoxMinC = 16,
  kBoxMaxC = 32,
  kBoxSides = kBoxMinA | kBoxMaxA | kBoxMinC | kBoxMaxC,
  kBoxNoBottom = kBoxSides | kBoxTop,
};
// Box [a0, a1] x [c0, c1] x [z0, z1] in `frame` coordinates, only the faces in `faces`.
void AddBox(MeshBuilder* builder, const Frame& frame, const Eigen::Vector3d& min_local,
            const Eigen::Vector3d& max_local, unsigned faces = kBoxNoBottom);

// A roof skirt or a whole roof over a convex outline (the eave edge, in plan).
//
// Closed towards the outside: a soffit at soffit_z_m (from `soffit_inner` when given, e.g. the wall
// below an eave, else a flat cap over the whole outline), a vertical fascia of fascia_m, then the
// roof surface through `profile` points (inset from the outline, height) going up and in. A last
// inset reaching the outline's inradius closes it as a hip or pyramid roof; otherwise the skirt is
// open at its top ring (where the next storey's wall stands). `corner_lift_m` curls the eave corners
// up (the Chinese upturned eave), fading along each edge and up the profile.
struct RoofSpec {
  double soffit_z_m = 0.0;
  double fascia_m = 0.4;
  std::vector<Eigen::Vector2d> profile;  // (inset_m, z_m) pairs, inset increasing
  int segments_per_edge = 6;
  double corner_lift_m = 0.0;
  const Polygon2* soffit_inner = nullptr;  // same number of corners as the outline
  std::string top_material;                // roof tiles
  std::string under_material;              // soffit and fascia
};
void AddRoof(MeshBuilder* builder, const Polygon2& outline, const RoofSpec& spec);
// Top ring of AddRoof's surface (for the wall standing on an open skirt), un-subdivided.
Polygon2 RoofTopOutline(const Polygon2& outline, const RoofSpec& spec);

// A gable-roofed hall in `frame` coordinates: walls over [-length/2, length/2] x [-depth/2, depth/2]
// from z = 0 to wall_height_m, gable triangles at the a ends; the roof slab (thickness_m) rises
// rise_m above the wall tops at the ridge (along a) and overhangs eave_overhang_m / gable_overhang_m.
struct GableHouse {
  Frame frame;
  double length_m = 10.0;
  double depth_m = 6.0;
  double wall_height_m = 4.0;
  double rise_m = 2.5;
  double eave_overhang_m = 0.8;
  double gable_overhang_m = 0.3;
  double thickness_m = 0.3;
  double RidgeTopZ() const { return frame.origin_m.z() + wall_height_m + rise_m + thickness_m; }
};
void AddGableWalls(MeshBuilder* builder, const GableHouse& house);
void AddGableRoof(MeshBuilder* builder, const GableHouse& house);

// A parapet with merlons along a wall-top edge: in `frame`, a in [0, length_m], the outer face at
// c = 0 and the parapet thickness towards +c; merlons of merlon_width_m separated by crenels of
// crenel_width_m, centred along the length.
struct Parapet {
  double length_m = 10.0;
  double thickness_m = 0.6;
  double height_m = 1.2;
  double merlon_height_m = 0.9;
  double merlon_width_m = 1.5;
  double crenel_width_m = 0.7;
};
void AddCrenellatedParapet(MeshBuilder* builder, const Frame& frame, const Parapet& parapet);

// Straight stairs climbing along frame.along from a = 0: `steps` steps of rise_m x run_m, width_m
// across (centred on c = 0), solid down to the frame's z = 0.
void AddStairs(MeshBuilder* builder, const Frame& frame, int steps, double rise_m, double run_m,
               double width_m);

}  // namespace nook::procedural
