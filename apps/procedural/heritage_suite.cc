#include "apps/procedural/heritage_suite.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "apps/procedural/mesh_builder.h"
#include "apps/procedural/shapes.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/mesh_io.h"
#include "core/obj_writer.h"

namespace nook::procedural {
namespace {

using nlohmann::ordered_json;

// splitmix64: the same numbers on every platform (std distributions are not).
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  double Uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  int Int(int lo, int hi) { return lo + static_cast<int>(Next() % static_cast<uint64_t>(hi - lo + 1)); }

 private:
  uint64_t Next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  uint64_t state_;
};

double Mm(double v) { return std::round(v * 1000.0) / 1000.0; }
ordered_json Json2(const Eigen::Vector2d& p) { return {Mm(p.x()), Mm(p.y())}; }

ordered_json Body(const std::string& name, const Polygon2& footprint, double z_min, double z_max) {
  ordered_json corners = ordered_json::array();
  for (const Eigen::Vector2d& p : footprint) corners.push_back(Json2(p));
  return {{"type", "body"}, {"name", name}, {"footprint_m", corners}, {"z_min_m", Mm(z_min)}, {"z_max_m", Mm(z_max)},
          {"top", true}};
}

Polygon2 Square(double half_m) { return Rectangle({-half_m, -half_m}, {half_m, half_m}); }

// A hipped skirt from `outline` (the eave edge) up to the wall `inner` above, or a pyramid roof
// when `inner` is null (closing at the outline's centre at `apex_z`).
void Skirt(MeshBuilder* builder, const Polygon2& outline, const Polygon2& wall_below, double soffit_z, double top_z,
           const Polygon2* inner_wall, double apex_z) {
  RoofSpec spec;
  spec.soffit_z_m = soffit_z;
  spec.fascia_m = 0.4;
  spec.soffit_inner = &wall_below;
  spec.top_material = "stone";
  spec.under_material = "stone";
  spec.segments_per_edge = 2;
  double inradius = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& p : outline) inradius = std::min({inradius, std::abs(p.x()), std::abs(p.y())});
  if (inner_wall != nullptr) {
    double inner = 0;
    for (const Eigen::Vector2d& p : *inner_wall) inner = std::max({inner, std::abs(p.x()), std::abs(p.y())});
    spec.profile = {{inradius - inner, top_z}};
  } else {
    spec.profile = {{inradius, apex_z}};
  }
  AddRoof(builder, outline, spec);
}

void TieredTower(Rng& rng, MeshBuilder* b, ordered_json* objects) {
  const int tiers = rng.Int(2, 4);
  double half = rng.Uniform(6, 10), z = 0;
  for (int i = 0; i < tiers; ++i) {
    const double height = rng.Uniform(5, 8), overhang = rng.Uniform(1.0, 2.0);
    const Polygon2 wall = Square(half);
    b->UseGroup("tier" + std::to_string(i + 1));
    AddLoft(b, AtHeight(wall, z), AtHeight(wall, z + height));
    objects->push_back(Body("tier" + std::to_string(i + 1), wall, z, z + height));
    const Polygon2 eave = Square(half + overhang);
    const double next_half = half * rng.Uniform(0.65, 0.8);
    const Polygon2 next = Square(next_half);
    b->UseGroup(i + 1 < tiers ? "eave" + std::to_string(i + 1) : "roof");
    if (i + 1 < tiers) {
      Skirt(b, eave, wall, z + height, z + height + 1.5, &next, 0);
    } else {
      Skirt(b, eave, wall, z + height, 0, nullptr, z + height + 0.6 * (half + overhang));
    }
    z += height + 1.5;
    half = next_half;
  }
}

void GabledHouse(Rng& rng, MeshBuilder* b, ordered_json* objects) {
  GableHouse house;
  house.length_m = rng.Uniform(10, 20);
  house.depth_m = rng.Uniform(6, 10);
  house.wall_height_m = rng.Uniform(4, 7);
  house.rise_m = rng.Uniform(2.0, 4.0);
  house.eave_overhang_m = rng.Uniform(0.4, 1.0);
  b->UseGroup("walls");
  AddGableWalls(b, house);
  b->UseGroup("roof");
  AddGableRoof(b, house);
  // A chimney through the roof and a dormer box on its south slope.
  b->UseGroup("chimney");
  const double ridge = house.RidgeTopZ();
  const double cx = rng.Uniform(-0.3, 0.3) * house.length_m;
  AddBox(b, Frame(), {cx - 0.5, 0.4, house.wall_height_m}, {cx + 0.5, 1.4, ridge + 1.0});
  b->UseGroup("dormer");
  const double dx = rng.Uniform(-0.25, 0.25) * house.length_m;
  AddBox(b, Frame(), {dx - 1.0, -house.depth_m / 4 - 0.8, house.wall_height_m},
         {dx + 1.0, -house.depth_m / 4 + 0.8, house.wall_height_m + 0.55 * house.rise_m + 1.2});
  objects->push_back(Body("house", Rectangle({-house.length_m / 2, -house.depth_m / 2}, {house.length_m / 2, house.depth_m / 2}),
                          0, ridge + 1.0));
}

void DomedDrum(Rng& rng, MeshBuilder* b, ordered_json* objects) {
  const int sides = rng.Int(12, 16);
  const double radius = rng.Uniform(5, 8), height = rng.Uniform(6, 10);
  const Polygon2 drum = RegularPolygon(sides, Eigen::Vector2d::Zero(), radius, 0);
  b->UseGroup("drum");
  AddLoft(b, AtHeight(drum, 0), AtHeight(drum, height));
  // The dome: rings on a quarter circle, then a small lantern.
  b->UseGroup("dome");
  const int rings = 5;
  Ring previous = AtHeight(drum, height);
  for (int k = 1; k <= rings; ++k) {
    const double angle = 0.5 * 3.14159265358979323846 * k / (rings + 1);
    const double r = radius * std::cos(angle), zk = height + radius * std::sin(angle);
    const Ring ring = AtHeight(RegularPolygon(sides, Eigen::Vector2d::Zero(), r, 0), zk);
    AddLoft(b, previous, ring);
    previous = ring;
  }
  const double lantern_r = radius * std::cos(0.5 * 3.14159265358979323846 * rings / (rings + 1));
  const double top = previous.front().z();
  b->UseGroup("lantern");
  const Polygon2 lantern = RegularPolygon(sides, Eigen::Vector2d::Zero(), lantern_r, 0);
  AddLoft(b, AtHeight(lantern, top), AtHeight(lantern, top + 2.0));
  AddCap(b, AtHeight(lantern, top + 2.0), true);
  objects->push_back(Body("drum_and_dome", drum, 0, top + 2.0));
}

void BellTower(Rng& rng, MeshBuilder* b, ordered_json* objects) {
  const double half = rng.Uniform(2.5, 4.0), shaft = rng.Uniform(15, 25), overhang = rng.Uniform(0.5, 1.0);
  const Polygon2 wall = Square(half);
  b->UseGroup("shaft");
  AddLoft(b, AtHeight(wall, 0), AtHeight(wall, shaft));
  // The belfry storey stands out over the shaft on a soffit (an overhang to photograph from below).
  const Polygon2 belfry = Square(half + overhang);
  b->UseGroup("belfry");
  AddLoft(b, AtHeight(wall, shaft), AtHeight(belfry, shaft));  // soffit, inner to outer: facing down
  AddLoft(b, AtHeight(belfry, shaft), AtHeight(belfry, shaft + 4.0));
  b->UseGroup("roof");
  Skirt(b, Square(half + overhang + 0.6), belfry, shaft + 4.0, 0, nullptr, shaft + 4.0 + 1.2 * (half + overhang));
  objects->push_back(Body("shaft", wall, 0, shaft));
  objects->push_back(Body("belfry", belfry, shaft, shaft + 4.0 + 1.2 * (half + overhang)));
}

void SteppedTerrace(Rng& rng, MeshBuilder* b, ordered_json* objects) {
  const int storeys = rng.Int(2, 4);
  const double width = rng.Uniform(20, 35), depth = rng.Uniform(18, 28);
  double y0 = -depth / 2, z = 0;
  for (int i = 0; i < storeys; ++i) {
    const double height = rng.Uniform(3, 5);
    const Polygon2 footprint = Rectangle({-width / 2, y0}, {width / 2, depth / 2});
    b->UseGroup("storey" + std::to_string(i + 1));
    AddPrism(b, footprint, z, z + height, true, false);
    objects->push_back(Body("storey" + std::to_string(i + 1), footprint, z, z + height));
    z += height;
    y0 += (depth - 6) / storeys;
  }
}

void GateWall(Rng& rng, MeshBuilder* b, ordered_json* objects) {
  const double length = rng.Uniform(40, 70), thickness = rng.Uniform(2, 3), height = rng.Uniform(6, 9);
  const double tower_half = 3.0, tower_height = height + rng.Uniform(4, 8);
  const Polygon2 wall = Rectangle({-length / 2, -thickness / 2}, {length / 2, thickness / 2});
  b->UseGroup("wall");
  AddPrism(b, wall, 0, height, true, false);
  objects->push_back(Body("wall", wall, 0, height));
  for (int side : {-1, 1}) {
    const Polygon2 tower = Rectangle({side * length / 2 - tower_half, -tower_half}, {side * length / 2 + tower_half, tower_half});
    b->UseGroup(side < 0 ? "west_tower" : "east_tower");
    AddPrism(b, tower, 0, tower_height, true, false);
    objects->push_back(Body(side < 0 ? "west_tower" : "east_tower", tower, 0, tower_height));
  }
}

constexpr double kPi = 3.14159265358979323846;

// A convex planar polygon facing `outward` whichever way its corners run.
void AddPolygonFacing(MeshBuilder* b, std::vector<Eigen::Vector3d> corners, const Eigen::Vector3d& outward) {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (size_t i = 1; i + 1 < corners.size(); ++i)
    normal += (corners[i] - corners[0]).cross(corners[i + 1] - corners[0]);
  if (normal.dot(outward) < 0) std::reverse(corners.begin(), corners.end());
  b->AddConvexPolygon(corners);
}

// The frame of side k (0 south, 1 east, 2 north, 3 west) of a rectangle centred on the origin:
// `along` runs counter-clockwise seen from above, so Across() points into the rectangle and the
// side lies at c = -(its half-extent across).
Frame SideFrame(int k) {
  static const Eigen::Vector3d kAlong[] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                           -Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY()};
  Frame frame;
  frame.along = kAlong[k];
  return frame;
}

// An opening through a wall slab, in its side's frame: a in [a0, a1], from sill_z up to head_z,
// the springing line when arched (a semicircle of (a1 - a0) / 2 on top).
struct Opening {
  double a0 = 0, a1 = 0, sill_z = 0, head_z = 0;
  bool arched = false;
};

// (a, z) along the opening's top from a0 to a1: the lintel's two ends or the arch's points.
std::vector<Eigen::Vector2d> HeadLine(const Opening& o) {
  if (!o.arched) return {{o.a0, o.head_z}, {o.a1, o.head_z}};
  const int segments = 8;
  const double mid = 0.5 * (o.a0 + o.a1), r = 0.5 * (o.a1 - o.a0);
  std::vector<Eigen::Vector2d> line = {{o.a0, o.head_z}};
  for (int k = 1; k < segments; ++k) {
    const double angle = kPi * (1.0 - static_cast<double>(k) / segments);
    line.emplace_back(mid + r * std::cos(angle), o.head_z + r * std::sin(angle));
  }
  line.emplace_back(o.a1, o.head_z);
  return line;
}

// The face of a wall slab at c = c_m of `side`, over a in [-half_m, half_m] and z in [z0, z1],
// facing `outward`, with `openings` (sorted along a, inside the face) cut out: vertical strips,
// the piers split at the openings' sills and heads so that they share corners with the reveals.
void AddPiercedFace(MeshBuilder* b, const Frame& side, double c_m, double half_m, double z0, double z1,
                    const Eigen::Vector3d& outward, const std::vector<Opening>& openings) {
  auto p = [&](double a, double z) { return side.ToWorld(a, c_m, z); };
  auto pier = [&](double a0, double a1, std::vector<double> levels) {
    levels.push_back(z0);
    levels.push_back(z1);
    std::sort(levels.begin(), levels.end());
    for (size_t i = 0; i + 1 < levels.size(); ++i) {
      if (levels[i + 1] - levels[i] < 1e-9) continue;
      b->AddQuadFacing(p(a0, levels[i]), p(a1, levels[i]), p(a1, levels[i + 1]), p(a0, levels[i + 1]), outward);
    }
  };
  auto levels_of = [&](const Opening& o) {
    std::vector<double> levels = {o.head_z};
    if (o.sill_z > z0 + 1e-9) levels.push_back(o.sill_z);
    return levels;
  };
  double a = -half_m;
  std::vector<double> left_levels;
  for (const Opening& o : openings) {
    std::vector<double> levels = left_levels;
    for (double z : levels_of(o)) levels.push_back(z);
    pier(a, o.a0, levels);
    if (o.sill_z > z0 + 1e-9) b->AddQuadFacing(p(o.a0, z0), p(o.a1, z0), p(o.a1, o.sill_z), p(o.a0, o.sill_z), outward);
    const std::vector<Eigen::Vector2d> head = HeadLine(o);
    for (size_t k = 0; k + 1 < head.size(); ++k) {
      NOOK_CHECK(head[k].y() < z1 && head[k + 1].y() < z1) << "opening reaches the top of its wall";
      b->AddQuadFacing(p(head[k].x(), head[k].y()), p(head[k + 1].x(), head[k + 1].y()), p(head[k + 1].x(), z1),
                       p(head[k].x(), z1), outward);
    }
    a = o.a1;
    left_levels = levels_of(o);
  }
  pier(a, half_m, left_levels);
}

// The reveals of `openings` through the slab between c0 and c1 of `side`, facing into each
// opening: jambs, the sill (none where the opening starts at the slab's foot z0), the lintel's
// underside or the arch's intrados.
void AddReveals(MeshBuilder* b, const Frame& side, double c0, double c1, double z0,
                const std::vector<Opening>& openings) {
  auto p = [&](double a, double c, double z) { return side.ToWorld(a, c, z); };
  for (const Opening& o : openings) {
    b->AddQuadFacing(p(o.a0, c0, o.sill_z), p(o.a0, c1, o.sill_z), p(o.a0, c1, o.head_z), p(o.a0, c0, o.head_z),
                     side.along);
    b->AddQuadFacing(p(o.a1, c0, o.sill_z), p(o.a1, c1, o.sill_z), p(o.a1, c1, o.head_z), p(o.a1, c0, o.head_z),
                     -side.along);
    if (o.sill_z > z0 + 1e-9) {
      b->AddQuadFacing(p(o.a0, c0, o.sill_z), p(o.a1, c0, o.sill_z), p(o.a1, c1, o.sill_z), p(o.a0, c1, o.sill_z),
                       Eigen::Vector3d::UnitZ());
    }
    const std::vector<Eigen::Vector2d> head = HeadLine(o);
    const Eigen::Vector2d centre(0.5 * (o.a0 + o.a1), o.head_z);
    for (size_t k = 0; k + 1 < head.size(); ++k) {
      const Eigen::Vector2d towards_centre = centre - 0.5 * (head[k] + head[k + 1]);
      b->AddQuadFacing(
          p(head[k].x(), c0, head[k].y()), p(head[k + 1].x(), c0, head[k + 1].y()),
          p(head[k + 1].x(), c1, head[k + 1].y()), p(head[k].x(), c1, head[k].y()),
          o.arched ? side.Direction(towards_centre.x(), 0, towards_centre.y()) : -Eigen::Vector3d::UnitZ());
    }
  }
}

// `count` openings of equal width centred on a side of 2 half_m, piers of pier_m between them;
// the corner piers take what is left.
std::vector<Opening> Bays(int count, double width_m, double pier_m, double sill_z, double head_z, bool arched) {
  std::vector<Opening> bays;
  const double total = count * width_m + (count - 1) * pier_m;
  for (int i = 0; i < count; ++i) {
    Opening o;
    o.a0 = -total / 2 + i * (width_m + pier_m);
    o.a1 = o.a0 + width_m;
    o.sill_z = sill_z;
    o.head_z = head_z;
    o.arched = arched;
    bays.push_back(o);
  }
  return bays;
}

// A dormer on a roof plane rising at `tan_pitch` along frame.Across() from its front at c = 0,
// where the roof is at roof_z: a front wall of front_m, triangular cheeks and its own roof, a
// gable (same pitch as the main roof, capped to fit) or a shed of a third of it, meeting the
// main roof. It stands on the roof plane as the buildings stand on the ground (no bottom).
void AddDormer(MeshBuilder* b, const Frame& f, double width_m, double front_m, double rise_m, bool gabled,
               double roof_z, double tan_pitch) {
  const double w2 = width_m / 2, top = roof_z + front_m;
  auto p = [&](double a, double c, double z) { return f.ToWorld(a, c, z); };
  const Eigen::Vector3d front_out = -f.Across(), up = Eigen::Vector3d::UnitZ();
  if (gabled) {
    const double eave_c = front_m / tan_pitch, ridge_c = (front_m + rise_m) / tan_pitch;
    AddPolygonFacing(b, {p(-w2, 0, roof_z), p(w2, 0, roof_z), p(w2, 0, top), p(0, 0, top + rise_m), p(-w2, 0, top)},
                     front_out);
    for (const double side : {-1.0, 1.0}) {
      b->AddTriangleFacing(p(side * w2, 0, roof_z), p(side * w2, 0, top), p(side * w2, eave_c, top), side * f.along);
      b->AddQuadFacing(p(side * w2, 0, top), p(0, 0, top + rise_m), p(0, ridge_c, top + rise_m),
                       p(side * w2, eave_c, top), f.Direction(side, 0, 1));
    }
  } else {
    const double tan_shed = tan_pitch / 3, back_c = front_m / (tan_pitch - tan_shed),
                 back_z = roof_z + back_c * tan_pitch;
    b->AddQuadFacing(p(-w2, 0, roof_z), p(w2, 0, roof_z), p(w2, 0, top), p(-w2, 0, top), front_out);
    for (const double side : {-1.0, 1.0}) {
      b->AddTriangleFacing(p(side * w2, 0, roof_z), p(side * w2, 0, top), p(side * w2, back_c, back_z), side * f.along);
    }
    b->AddQuadFacing(p(-w2, 0, top), p(w2, 0, top), p(w2, back_c, back_z), p(-w2, back_c, back_z), up);
  }
}

void HippedHouse(Rng& rng, MeshBuilder* b, ordered_json* objects) {
  double length = rng.Uniform(8, 18), depth = rng.Uniform(8, 18);
  if (depth > length) std::swap(length, depth);
  // Square (a pyramid roof) one time in four, and when nearly so: no ridge of a few millimetres.
  if (rng.Int(0, 3) == 0 || length - depth < 0.5) depth = length;
  const double eave = rng.Uniform(4, 9), tan_pitch = std::tan(rng.Uniform(25, 45) * kPi / 180);
  const double overhang = rng.Uniform(0.4, 0.9), fascia = 0.25;
  const Polygon2 wall = Rectangle({-length / 2, -depth / 2}, {length / 2, depth / 2});
  const Polygon2 outline = OffsetConvex(wall, -overhang);
  b->UseGroup("walls");
  AddLoft(b, AtHeight(wall, 0), AtHeight(wall, eave));
  // Hips: insetting the eave outline by its inradius closes it to the ridge (a point when square).
  const double inradius = depth / 2 + overhang, roof_foot = eave + fascia, ridge = roof_foot + inradius * tan_pitch;
  RoofSpec spec;
  spec.soffit_z_m = eave;
  spec.fascia_m = fascia;
  spec.soffit_inner = &wall;
  spec.top_material = spec.under_material = "stone";
  spec.segments_per_edge = 1;
  spec.profile = {{inradius, ridge}};
  b->UseGroup("roof");
  AddRoof(b, outline, spec);
  // Dormers on the long roof planes, the second on the far side; each keeps to the lower 60 % of
  // its plane and clear of the hips, so that it cannot meet the ridge, a chimney or a hip line.
  const int dormers = rng.Int(1, 2);
  b->UseGroup("dormer");
  for (int i = 0; i < dormers; ++i) {
    const double setback = rng.Uniform(0.3, 0.8), front_u = overhang + setback, reach = 0.6 * (depth / 2 - setback);
    const bool gabled = rng.Int(0, 1) == 1;
    double width = rng.Uniform(1.4, 2.2), front = rng.Uniform(1.1, 1.5);
    width = std::min(width, 2 * (length / 2 + overhang - front_u - reach - 0.3));
    double rise = gabled ? width / 2 * std::min(tan_pitch, 1.0) : 0;
    const double height_budget = gabled ? reach * tan_pitch : reach * tan_pitch * 2 / 3;
    if (front + rise > height_budget) {
      const double scale = height_budget / (front + rise);
      front *= scale;
      rise *= scale;
    }
    const double room = std::max(0.0, length / 2 + overhang - front_u - reach - 0.3 - width / 2);
    Frame frame = SideFrame(i == 0 ? 0 : 2);
    frame.origin_m = frame.ToWorld(rng.Uniform(-0.8, 0.8) * room, -depth / 2 + setback, 0);
    AddDormer(b, frame, width, front, rise, gabled, roof_foot + front_u * tan_pitch, tan_pitch);
  }
  // Chimneys near the ridge, through the roof from the wall tops, one each side of the middle.
  const int chimneys = rng.Int(1, 2);
  double top = ridge;
  b->UseGroup("chimney");
  for (int i = 0; i < chimneys; ++i) {
    const double side = chimneys == 1 ? rng.Uniform(-0.35, 0.35) : (i == 0 ? -1 : 1) * rng.Uniform(0.05, 0.35);
    const double cx = side * length, cy = rng.Uniform(-0.08, 0.08) * depth, half = rng.Uniform(0.3, 0.45);
    const double chimney_top = ridge + rng.Uniform(0.6, 1.2);
    AddBox(b, Frame(), {cx - half, cy - half, eave}, {cx + half, cy + half, chimney_top});
    top = std::max(top, chimney_top);
  }
  objects->push_back(Body("house", wall, 0, top));
}

void OpenBelfry(Rng& rng, MeshBuilder* b, ordered_json* objects) {
  const double half = rng.Uniform(2.8, 4.2), shaft = rng.Uniform(14, 24), pier_depth = rng.Uniform(0.6, 0.9);
  // The belfry stands out over the shaft by less than its piers are deep, so that its floor
  // (inside the piers) lies on the shaft.
  const double outer = half + rng.Uniform(0.15, 0.5), inner = outer - pier_depth;
  const bool arched = rng.Int(0, 1) == 1;
  const int per_side = 2 * outer >= 7.0 ? rng.Int(1, 2) : 1;
  const double corner = pier_depth + rng.Uniform(0.5, 0.8), mullion = rng.Uniform(0.5, 0.8);
  const double width = (2 * outer - 2 * corner - (per_side - 1) * mullion) / per_side;
  const double sill = shaft + rng.Uniform(0.7, 1.1), head = sill + rng.Uniform(2.2, 3.2);
  const double top = head + (arched ? width / 2 : 0) + rng.Uniform(0.5, 0.9);
  const std::vector<Opening> openings = Bays(per_side, width, mullion, sill, head, arched);
  b->UseGroup("shaft");
  AddLoft(b, AtHeight(Square(half), 0), AtHeight(Square(half), shaft));
  b->UseGroup("belfry");
  AddLoft(b, AtHeight(Square(half), shaft), AtHeight(Square(outer), shaft));  // soffit, facing down
  for (int k = 0; k < 4; ++k) {
    const Frame side = SideFrame(k);
    AddPiercedFace(b, side, -outer, outer, shaft, top, -side.Across(), openings);
    AddPiercedFace(b, side, -inner, inner, shaft, top, side.Across(), openings);
    AddReveals(b, side, -outer, -inner, shaft, openings);
  }
  // The floor slab inside the piers (on the shaft) and the ceiling under the roof.
  const Ring floor = AtHeight(Square(inner), shaft), ceiling = AtHeight(Square(inner), top);
  b->AddQuad(floor[0], floor[1], floor[2], floor[3]);
  b->AddQuad(ceiling[0], ceiling[3], ceiling[2], ceiling[1]);
  const double cornice = rng.Uniform(0.5, 1.0), apex = top + 0.4 + 1.1 * (outer + cornice);
  b->UseGroup("roof");
  Skirt(b, Square(outer + cornice), Square(outer), top, 0, nullptr, apex);
  objects->push_back(Body("shaft", Square(half), 0, shaft));
  objects->push_back(Body("belfry", Square(outer), shaft, apex));
}

void ArcadedCourtyard(Rng& rng, MeshBuilder* b, ordered_json* objects) {
  const double wing = rng.Uniform(7, 10), court_x = rng.Uniform(14, 24), court_y = rng.Uniform(12, 20);
  const double height = rng.Uniform(6.5, 10), pier_depth = rng.Uniform(0.6, 0.9), walkway = rng.Uniform(2.5, 3.5);
  const double bay = rng.Uniform(2.4, 3.2), pier = rng.Uniform(0.7, 1.0), head = rng.Uniform(2.6, 3.2);
  const bool arched = rng.Int(0, 1) == 1;
  const double arcade_top = head + (arched ? bay / 2 : 0) + rng.Uniform(0.4, 0.7);
  const double rise = rng.Int(0, 1) == 1 ? wing / 2 * std::tan(rng.Uniform(10, 20) * kPi / 180) : 0.0;
  const Polygon2 court = Rectangle({-court_x / 2, -court_y / 2}, {court_x / 2, court_y / 2});
  const Polygon2 outer = OffsetConvex(court, -wing), pier_backs = OffsetConvex(court, -pier_depth);
  const Polygon2 back_wall = OffsetConvex(court, -(pier_depth + walkway));
  b->UseGroup("wings");
  AddLoft(b, AtHeight(outer, 0), AtHeight(outer, height));
  b->UseGroup("roof");
  if (rise > 0) {  // low-pitched: hipped outside, valleys at the court's corners
    const Polygon2 ridge = OffsetConvex(court, -wing / 2);
    AddLoft(b, AtHeight(outer, height), AtHeight(ridge, height + rise));
    AddLoft(b, AtHeight(ridge, height + rise), AtHeight(court, height));
  } else {
    AddLoft(b, AtHeight(outer, height), AtHeight(court, height));
  }
  // The court's facades, pierced by the arcade at the foot; behind the piers the walkway, its
  // ceiling facing down and its back wall facing the court.
  b->UseGroup("arcade");
  for (int k = 0; k < 4; ++k) {
    const Frame side = SideFrame(k);
    const double half = k % 2 == 0 ? court_x / 2 : court_y / 2, across = k % 2 == 0 ? court_y / 2 : court_x / 2;
    const int count =
        std::max(1, static_cast<int>(std::floor((2 * half - 2 * (pier_depth + pier) + pier) / (bay + pier))));
    const std::vector<Opening> bays = Bays(count, bay, pier, 0, head, arched);
    AddPiercedFace(b, side, -across, half, 0, height, side.Across(), bays);
    AddPiercedFace(b, side, -(across + pier_depth), half + pier_depth, 0, arcade_top, -side.Across(), bays);
    AddReveals(b, side, -(across + pier_depth), -across, 0, bays);
  }
  AddLoft(b, AtHeight(pier_backs, arcade_top), AtHeight(back_wall, arcade_top));  // inner to outer: facing down
  AddLoft(b, AtHeight(back_wall, arcade_top), AtHeight(back_wall, 0));            // downward: facing the court
  const double x_out = court_x / 2 + wing, y_out = court_y / 2 + wing, roof_top = height + rise;
  objects->push_back(Body("south_wing", Rectangle({-x_out, -y_out}, {x_out, -court_y / 2}), 0, roof_top));
  objects->push_back(Body("east_wing", Rectangle({court_x / 2, -court_y / 2}, {x_out, court_y / 2}), 0, roof_top));
  objects->push_back(Body("north_wing", Rectangle({-x_out, court_y / 2}, {x_out, y_out}), 0, roof_top));
  objects->push_back(Body("west_wing", Rectangle({-x_out, -court_y / 2}, {-court_x / 2, court_y / 2}), 0, roof_top));
}

// The ground around what is built: flat, or rising along +X at `slope`; the building's foot is at
// z = 0 where the ground is lowest under it, so on a slope its uphill walls stand in the ground.
void Ground(MeshBuilder* b, double slope, double margin_m) {
  const Mesh& mesh = b->mesh();
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = -lo;
  for (int i = 0; i < mesh.NumVertices(); ++i) {
    lo = lo.cwiseMin(mesh.Vertex(i).head<2>());
    hi = hi.cwiseMax(mesh.Vertex(i).head<2>());
  }
  const double foot_x = lo.x();
  lo -= Eigen::Vector2d::Constant(margin_m);
  hi += Eigen::Vector2d::Constant(margin_m);
  auto z = [&](double x) { return slope * (x - foot_x); };
  b->UseGroup("ground");
  b->AddQuad({lo.x(), lo.y(), z(lo.x())}, {hi.x(), lo.y(), z(hi.x())}, {hi.x(), hi.y(), z(hi.x())},
             {lo.x(), hi.y(), z(lo.x())});
}

const char* const kFamilies[] = {"tiered_tower",    "gabled_house", "domed_drum",  "bell_tower",       "stepped_terrace",
                                 "gate_wall",       "hipped_house", "open_belfry", "arcaded_courtyard"};
constexpr int kFamilyCount = sizeof kFamilies / sizeof kFamilies[0];

}  // namespace

SuiteInstance BuildSuiteInstance(int index, uint64_t seed) {
  Rng rng(seed * 1000003ull + static_cast<uint64_t>(index));
  SuiteInstance instance;
  const int family = index % kFamilyCount;
  instance.family = kFamilies[family];
  char name[64];
  std::snprintf(name, sizeof name, "%02d_%s", index, instance.family.c_str());
  instance.name = name;
  MeshBuilder builder(6.0);
  builder.AddMaterial({"stone", {0.75f, 0.7f, 0.62f}, "", 4.0});
  instance.objects = ordered_json::array();
  switch (family) {
    case 0: TieredTower(rng, &builder, &instance.objects); break;
    case 1: GabledHouse(rng, &builder, &instance.objects); break;
    case 2: DomedDrum(rng, &builder, &instance.objects); break;
    case 3: BellTower(rng, &builder, &instance.objects); break;
    case 4: SteppedTerrace(rng, &builder, &instance.objects); break;
    case 5: GateWall(rng, &builder, &instance.objects); break;
    case 6: HippedHouse(rng, &builder, &instance.objects); break;
    case 7: OpenBelfry(rng, &builder, &instance.objects); break;
    default: ArcadedCourtyard(rng, &builder, &instance.objects); break;
  }
  instance.sloping = (index / kFamilyCount) % 2 == 1;
  const double slope = instance.sloping ? rng.Uniform(0.03, 0.08) : 0.0;
  Ground(&builder, slope, 25.0);
  instance.mesh = builder.TakeMesh();
  Eigen::Vector3d lo, hi;
  MeshBounds(instance.mesh, &lo, &hi);
  // On the ground near its low corner: 20 m west of the building's foot, where z = -20 x slope.
  instance.takeoff_m = {lo.x() + 5, lo.y() + 5, -20.0 * slope};
  return instance;
}

std::vector<std::filesystem::path> WriteSuite(const std::filesystem::path& out_dir, int count, uint64_t seed,
                                              double gsd_m) {
  if (count < 1 || count > 1000) throw InputError("suite: --count must be in [1, 1000]");
  std::vector<std::filesystem::path> dirs;
  for (int i = 0; i < count; ++i) {
    const SuiteInstance instance = BuildSuiteInstance(i, seed);
    const std::filesystem::path dir = out_dir / instance.name;
    CreateDirectories(dir);
    WriteObj(instance.mesh, dir / "model.obj");
    for (const bool automatic : {true, false}) {
      ordered_json mission;
      mission["name"] = instance.name + (automatic ? " (auto)" : " (hand-written objects)");
      mission["proxy"] = {{"path", "model.obj"}};
      mission["camera"] = {{"preset", "dji_p4rtk"}};
      mission["requirements"] = {{"gsd_m", gsd_m}, {"min_clearance_m", 3.0}};
      mission["objects"] = automatic ? ordered_json::array({{{"type", "auto"}}}) : instance.objects;
      mission["flight"] = {{"takeoff_m", {Mm(instance.takeoff_m.x()), Mm(instance.takeoff_m.y()), Mm(instance.takeoff_m.z())}},
                           {"battery_minutes", 30}};
      WriteFileAtomically(dir / (automatic ? "mission_auto.json" : "mission_objects.json"), mission.dump(1) + "\n");
    }
    dirs.push_back(dir);
  }
  return dirs;
}

}  // namespace nook::procedural
