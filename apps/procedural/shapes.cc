#include "apps/procedural/shapes.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace nook::procedural {

namespace {
constexpr double kPi = 3.14159265358979323846;
const Eigen::Vector3d kUp = Eigen::Vector3d::UnitZ();
}  // namespace

Polygon2 RegularPolygon(int sides, const Eigen::Vector2d& center_m, double radius_m, double rotation_deg) {
  NOOK_CHECK(sides >= 3 && radius_m > 0) << sides << " sides, radius " << radius_m;
  Polygon2 corners;
  for (int k = 0; k < sides; ++k) {
    const double bearing = (rotation_deg - 360.0 * k / sides) * kPi / 180.0;
    corners.push_back(center_m + radius_m * Eigen::Vector2d(std::sin(bearing), std::cos(bearing)));
  }
  return corners;
}

double RadiusFromApothem(int sides, double apothem_m) { return apothem_m / std::cos(kPi / sides); }

Polygon2 Rectangle(const Eigen::Vector2d& min_m, const Eigen::Vector2d& max_m) {
  return {min_m, {max_m.x(), min_m.y()}, max_m, {min_m.x(), max_m.y()}};
}

Polygon2 OffsetConvex(const Polygon2& polygon, double inset_m) {
  const size_t n = polygon.size();
  NOOK_CHECK(n >= 3) << n;
  Polygon2 result;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& prev = polygon[(i + n - 1) % n];
    const Eigen::Vector2d& p = polygon[i];
    const Eigen::Vector2d& next = polygon[(i + 1) % n];
    const Eigen::Vector2d e1 = (p - prev).normalized(), e2 = (next - p).normalized();
    const Eigen::Vector2d n1(-e1.y(), e1.x()), n2(-e2.y(), e2.x());  // inward for CCW
    result.push_back(p + inset_m * (n1 + n2) / (1.0 + n1.dot(n2)));
  }
  return result;
}

Polygon2 Subdivide(const Polygon2& polygon, int segments_per_edge) {
  NOOK_CHECK(segments_per_edge >= 1) << segments_per_edge;
  Polygon2 result;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
    for (int j = 0; j < segments_per_edge; ++j) result.push_back(a + (b - a) * j / segments_per_edge);
  }
  return result;
}

Ring AtHeight(const Polygon2& polygon, double z_m) {
  Ring ring;
  for (const Eigen::Vector2d& p : polygon) ring.emplace_back(p.x(), p.y(), z_m);
  return ring;
}

void AddLoft(MeshBuilder* builder, const Ring& from, const Ring& to) {
  NOOK_CHECK(from.size() == to.size() && from.size() >= 3) << from.size() << " vs " << to.size();
  const size_t n = from.size();
  for (size_t i = 0; i < n; ++i) {
    const size_t j = (i + 1) % n;
    builder->AddQuad(from[i], from[j], to[j], to[i]);
  }
}

void AddCap(MeshBuilder* builder, const Ring& ring, bool facing_up) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : ring) centroid += p;
  centroid /= static_cast<double>(ring.size());
  for (size_t i = 0; i < ring.size(); ++i) {
    const Eigen::Vector3d& a = ring[i];
    const Eigen::Vector3d& b = ring[(i + 1) % ring.size()];
    if (facing_up) {
      builder->AddTriangle(centroid, a, b);
    } else {
      builder->AddTriangle(centroid, b, a);
    }
  }
}

void AddPrism(MeshBuilder* builder, const Polygon2& footprint, double z0_m, double z1_m, bool top,
              bool bottom) {
  const Ring lower = AtHeight(footprint, z0_m), upper = AtHeight(footprint, z1_m);
  AddLoft(builder, lower, upper);
  const bool quad = footprint.size() == 4;
  if (top) {
    if (quad) {
      builder->AddQuad(upper[0], upper[1], upper[2], upper[3]);
    } else {
      builder->AddConvexPolygon(upper);
    }
  }
  if (bottom) {
    if (quad) {
      builder->AddQuad(lower[0], lower[3], lower[2], lower[1]);
    } else {
      builder->AddConvexPolygon(Ring(lower.rbegin(), lower.rend()));
    }
  }
}

void AddBox(MeshBuilder* builder, const Frame& frame, const Eigen::Vector3d& min_local,
            const Eigen::Vector3d& max_local, unsigned faces) {
  const double a0 = min_local.x(), c0 = min_local.y(), z0 = min_local.z();
  const double a1 = max_local.x(), c1 = max_local.y(), z1 = max_local.z();
  auto p = [&](double a, double c, double z) { return frame.ToWorld(a, c, z); };
  if (faces & kBoxBottom) {
    builder->AddQuadFacing(p(a0, c0, z0), p(a1, c0, z0), p(a1, c1, z0), p(a0, c1, z0), -kUp);
  }
  if (faces & kBoxTop)
    builder->AddQuadFacing(p(a0, c0, z1), p(a1, c0, z1), p(a1, c1, z1), p(a0, c1, z1), kUp);
  if (faces & kBoxMinA) {
    builder->AddQuadFacing(p(a0, c0, z0), p(a0, c1, z0), p(a0, c1, z1), p(a0, c0, z1), -frame.along);
  }
  if (faces & kBoxMaxA) {
    builder->AddQuadFacing(p(a1, c0, z0), p(a1, c1, z0), p(a1, c1, z1), p(a1, c0, z1), frame.along);
  }
  if (faces & kBoxMinC) {
    builder->AddQuadFacing(p(a0, c0, z0), p(a1, c0, z0), p(a1, c0, z1), p(a0, c0, z1), -frame.Across());
  }
  if (faces & kBoxMaxC) {
    builder->AddQuadFacing(p(a0, c1, z0), p(a1, c1, z0), p(a1, c1, z1), p(a0, c1, z1), frame.Across());
  }
}

Polygon2 RoofTopOutline(const Polygon2& outline, const RoofSpec& spec) {
  NOOK_CHECK(!spec.profile.empty());
  return OffsetConvex(outline, spec.profile.back().x());
}

void AddRoof(MeshBuilder* builder, const Polygon2& outline, const RoofSpec& spec) {
  NOOK_CHECK(!spec.profile.empty() && spec.segments_per_edge >= 1);
  const int m = spec.segments_per_edge;
  // Upturn weight of ring point k: 1 at the outline's corners, 0 mid-edge.
  auto corner_weight = [&](size_t k) {
    const double t = static_cast<double>(k % m) / m;
    return std::pow(2.0 * t - 1.0, 4);
  };
  auto ring_at = [&](const Polygon2& polygon, double z, double lift) {
    Ring ring = AtHeight(Subdivide(polygon, m), z);
    for (size_t k = 0; k < ring.size(); ++k) ring[k].z() += lift * corner_weight(k);
    return ring;
  };
  const Ring soffit = ring_at(outline, spec.soffit_z_m, spec.corner_lift_m);
  const Ring fascia_top = ring_at(outline, spec.soffit_z_m + spec.fascia_m, spec.corner_lift_m);
  builder->UseMaterial(spec.under_material);
  if (spec.soffit_inner != nullptr) {
    NOOK_CHECK(spec.soffit_inner->size() == outline.size());
    AddLoft(builder, ring_at(*spec.soffit_inner, spec.soffit_z_m, 0.0), soffit);
  } else {
    AddCap(builder, soffit, false);
  }
  AddLoft(builder, soffit, fascia_top);
  builder->UseMaterial(spec.top_material);
  Ring previous = fascia_top;
  for (size_t i = 0; i < spec.profile.size(); ++i) {
    const double inset = spec.profile[i].x();
    const bool last = i + 1 == spec.profile.size();
    const double lift = last ? 0.0 : spec.corner_lift_m * std::exp(-inset / 1.5);
    const Ring ring = ring_at(OffsetConvex(outline, inset), spec.profile[i].y(), lift);
    AddLoft(builder, previous, ring);
    previous = ring;
  }
}

void AddGableWalls(MeshBuilder* builder, const GableHouse& house) {
  const Frame& f = house.frame;
  const double l2 = house.length_m / 2, d2 = house.depth_m / 2, h = house.wall_height_m;
  const std::vector<Eigen::Vector2d> corners = {{-l2, -d2}, {l2, -d2}, {l2, d2}, {-l2, d2}};
  Ring lower, upper;
  for (const Eigen::Vector2d& c : corners) {
    lower.push_back(f.ToWorld(c.x(), c.y(), 0));
    upper.push_back(f.ToWorld(c.x(), c.y(), h));
  }
  AddLoft(builder, lower, upper);
  for (const double end : {-1.0, 1.0}) {
    builder->AddTriangleFacing(f.ToWorld(end * l2, -d2, h), f.ToWorld(end * l2, d2, h),
                               f.ToWorld(end * l2, 0, h + house.rise_m), f.Direction(end, 0, 0));
  }
}

void AddGableRoof(MeshBuilder* builder, const GableHouse& house) {
  const Frame& f = house.frame;
  const double d2 = house.depth_m / 2, h = house.wall_height_m, t = house.thickness_m;
  const double slope = house.rise_m / d2;
  const double edge_c = d2 + house.eave_overhang_m;
  const double edge_z = h - slope * house.eave_overhang_m;  // underside at the eave edge
  const double ridge_z = h + house.rise_m;                  // underside at the ridge
  const double a = house.length_m / 2 + house.gable_overhang_m;
  for (const double side : {-1.0, 1.0}) {
    const double c = side * edge_c;
    // Tiled top, underside, fascia along the eave.
    builder->AddQuadFacing(f.ToWorld(-a, c, edge_z + t), f.ToWorld(a, c, edge_z + t),
                           f.ToWorld(a, 0, ridge_z + t), f.ToWorld(-a, 0, ridge_z + t),
                           f.Direction(0, side, 1));
    builder->AddQuadFacing(f.ToWorld(-a, c, edge_z), f.ToWorld(a, c, edge_z), f.ToWorld(a, 0, ridge_z),
                           f.ToWorld(-a, 0, ridge_z), f.Direction(0, 0, -1));
    builder->AddQuadFacing(f.ToWorld(-a, c, edge_z), f.ToWorld(a, c, edge_z), f.ToWorld(a, c, edge_z + t),
                           f.ToWorld(-a, c, edge_z + t), f.Direction(0, side, 0));
    // Verge: the slab's end faces at both gables.
    for (const double end : {-1.0, 1.0}) {
      builder->AddQuadFacing(f.ToWorld(end * a, c, edge_z), f.ToWorld(end * a, 0, ridge_z),
                             f.ToWorld(end * a, 0, ridge_z + t), f.ToWorld(end * a, c, edge_z + t),
                             f.Direction(end, 0, 0));
    }
  }
  // Ridge beam along the top.
  const double top = ridge_z + t;
  AddBox(builder, f, Eigen::Vector3d(-a, -0.2, top - 0.15), Eigen::Vector3d(a, 0.2, top + 0.3), kBoxNoBottom);
}

void AddCrenellatedParapet(MeshBuilder* builder, const Frame& frame, const Parapet& parapet) {
  AddBox(builder, frame, Eigen::Vector3d(0, 0, 0),
         Eigen::Vector3d(parapet.length_m, parapet.thickness_m, parapet.height_m), kBoxNoBottom);
  const double pitch = parapet.merlon_width_m + parapet.crenel_width_m;
  const int count = static_cast<int>(std::floor((parapet.length_m + parapet.crenel_width_m) / pitch));
  const double start = 0.5 * (parapet.length_m - (count * pitch - parapet.crenel_width_m));
  for (int k = 0; k < count; ++k) {
    const double a0 = start + k * pitch;
    AddBox(builder, frame, Eigen::Vector3d(a0, 0, parapet.height_m),
           Eigen::Vector3d(a0 + parapet.merlon_width_m, parapet.thickness_m,
                           parapet.height_m + parapet.merlon_height_m),
           kBoxNoBottom);
  }
}

void AddStairs(MeshBuilder* builder, const Frame& frame, int steps, double rise_m, double run_m,
               double width_m) {
  const double w2 = width_m / 2;
  auto p = [&](double a, double c, double z) { return frame.ToWorld(a, c, z); };
  for (int k = 0; k < steps; ++k) {
    const double a0 = k * run_m, a1 = (k + 1) * run_m, z0 = k * rise_m, z1 = (k + 1) * rise_m;
    builder->AddQuadFacing(p(a0, -w2, z0), p(a0, w2, z0), p(a0, w2, z1), p(a0, -w2, z1), -frame.along);
    builder->AddQuadFacing(p(a0, -w2, z1), p(a1, -w2, z1), p(a1, w2, z1), p(a0, w2, z1), kUp);
    for (const double side : {-1.0, 1.0}) {
      builder->AddQuadFacing(p(a0, side * w2, 0), p(a1, side * w2, 0), p(a1, side * w2, z1),
                             p(a0, side * w2, z1), side * frame.Across());
    }
  }
}

}  // namespace nook::procedural
