#include "planner/photographic_objects.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "core/mesh_io.h"
#include "core/orientation.h"
#include "core/pose.h"
#include "planner/extraction.h"
#include "planner/geometry2d.h"
#include "planner/roof_planes.h"

namespace nook::planner {
namespace {

using nlohmann::json;

// A plane whose normal is within this angle of the vertical is photographed from above (nadir).
constexpr double kNadirCos = 0.94;  // 20 degrees

json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
json Vec(const Eigen::Vector2d& v) { return json::array({v.x(), v.y()}); }

std::string Format(const Eigen::Vector3d& v) {
  std::ostringstream out;
  out << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return out.str();
}

// The camera direction of a point or line: IN, unless the user turned the camera.
Eigen::Vector3d ApplyOverrides(const PhotographicObjectSpec& object, const Eigen::Vector3d& normal) {
  if (!object.pitch_deg && !object.heading_deg) return normal;
  double heading = 0, pitch = 0;
  HeadingPitchFromDirection(-normal, &heading, &pitch);
  if (object.heading_deg) heading = *object.heading_deg;
  if (object.pitch_deg) pitch = *object.pitch_deg;
  return -ViewDirection(heading, pitch);
}

struct Snap {
  Eigen::Vector3d point_m;
  Eigen::Vector3d normal;
};

Snap SnapToSurface(const Mission& mission, const PhotographicObjectSpec& object, const std::string& key,
                   const Eigen::Vector3d& point, const Mesh& mesh, const RayCaster& caster,
                   const PlannerOptions& options, const std::string& what) {
  const NearestSurface nearest = caster.Nearest(point, options.snap_tolerance_m);
  if (!nearest.found) {
    std::ostringstream message;
    message << "= " << Format(point) << ": no proxy surface within " << options.snap_tolerance_m << " m" << what;
    FailObject(mission, object, key, message.str());
  }
  // The face's front side is outside: LoadMesh turned round the faces wound inwards
  // (core/orientation.h). A point given a few centimetres behind a wall, inside the solid, is still
  // photographed from the outside. Only a face open on both sides (a free-standing wall, a sheet)
  // leaves the side to the user: the side the point was given on, when clearly off the surface.
  Eigen::Vector3d normal = mesh.FaceNormal(nearest.triangle);
  constexpr double kSideToleranceM = 0.01;
  if ((point - nearest.point_m).dot(normal) < -kSideToleranceM &&
      OpenSpaceProbe(caster).Open(nearest.point_m, -normal)) {
    normal = -normal;
  }
  return {nearest.point_m, normal};
}

ResolvedObject ResolvePoint(const Mission& mission, const PhotographicObjectSpec& object, const Mesh& mesh,
                            const RayCaster& caster, const StripGeometry& geometry, const PlannerOptions& options) {
  Snap snap;
  if (object.ray) {
    Ray ray;
    ray.origin_m = object.ray->from_m;
    ray.direction = object.ray->direction;
    const RayHit hit = caster.Intersect(ray);
    if (!hit.hit) {
      FailObject(mission, object, "ray", "from " + Format(object.ray->from_m) + " along " +
                                             Format(object.ray->direction) + " misses the proxy");
    }
    snap = {hit.point_m, hit.normal.dot(ray.direction) > 0 ? Eigen::Vector3d(-hit.normal) : hit.normal};
  } else {
    snap = SnapToSurface(mission, object, "at_m", *object.at_m, mesh, caster, options, "");
  }
  const Eigen::Vector3d direction = ApplyOverrides(object, snap.normal);
  StructureLine line;
  line.object = object.index;
  line.kind = "point";
  line.start_m = line.end_m = snap.point_m;
  line.sketch_normal = direction;
  line.project = false;
  line.direction = direction;
  line.single_shot = true;
  line.footprint_along_m = geometry.footprint_width_m;
  line.spacing_along_m = geometry.shot_spacing_m;
  ResolvedObject resolved;
  resolved.lines.push_back(line);
  resolved.resolved = {{"point_m", Vec(snap.point_m)}, {"direction", Vec(direction)}};
  return resolved;
}

ResolvedObject ResolveLine(const Mission& mission, const PhotographicObjectSpec& object, const Mesh& mesh,
                           const RayCaster& caster, const StripGeometry& geometry, const PlannerOptions& options) {
  const std::string off = " (the line must lie on the proxy)";
  const Snap from = SnapToSurface(mission, object, "from_m", object.from_m, mesh, caster, options, off);
  const Snap to = SnapToSurface(mission, object, "to_m", object.to_m, mesh, caster, options, off);
  const double length = (to.point_m - from.point_m).norm();
  // A line between two buildings has both ends on a surface but its middle in the air.
  const Eigen::Vector3d middle = (from.point_m + to.point_m) / 2;
  const double middle_tolerance = std::max(options.snap_tolerance_m, 0.1 * length);
  if (!caster.Nearest(middle, middle_tolerance).found) {
    std::ostringstream message;
    message << "the middle of the line " << Format(middle) << " is farther than " << middle_tolerance
            << " m from the proxy (the line must lie on the proxy)";
    FailObject(mission, object, "", message.str());
  }
  Eigen::Vector3d normal = from.normal + to.normal;
  if (normal.norm() < 1e-6 && !object.pitch_deg && !object.heading_deg) {
    FailObject(mission, object, "", "the surface normals at the two ends are opposite; give pitch_deg and "
                                    "heading_deg for the photographic direction");
  }
  normal = normal.norm() < 1e-6 ? from.normal : normal.normalized();
  const Eigen::Vector3d direction = ApplyOverrides(object, normal);
  const Eigen::Vector3d along = (to.point_m - from.point_m).normalized();
  const bool steep = std::abs(along.z()) > std::sqrt(0.5);  // the image's short side runs along it
  StructureLine line;
  line.object = object.index;
  line.kind = "line";
  line.start_m = from.point_m;
  line.end_m = to.point_m;
  line.sketch_normal = direction;
  line.project = false;
  line.direction = direction;
  line.footprint_along_m = steep ? geometry.footprint_height_m : geometry.footprint_width_m;
  line.spacing_along_m = (steep ? geometry.footprint_height_m / geometry.footprint_width_m : 1.0) *
                         geometry.shot_spacing_m;
  ResolvedObject resolved;
  resolved.lines.push_back(line);
  resolved.resolved = {{"from_m", Vec(from.point_m)}, {"to_m", Vec(to.point_m)}, {"direction", Vec(direction)}};
  return resolved;
}

// Planes facing up are flown over; facing sideways (or tilted) they get horizontal lines.
void AddPlaneStrips(const Mission& mission, const PhotographicObjectSpec& object,
                    const std::vector<Eigen::Vector3d>& polygon, const Eigen::Vector3d& normal, const Mesh& mesh,
                    const StripGeometry& geometry, const PlannerOptions& options, ResolvedObject* resolved) {
  (void)mission;
  const double search = options.search_fraction * geometry.stand_off_m;
  if (normal.z() > kNadirCos) {
    Polygon2 top;
    double z_min = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& p : polygon) {
      top.push_back(p.head<2>());
      z_min = std::min(z_min, p.z());
    }
    if (SignedArea(top) < 0) std::reverse(top.begin(), top.end());
    Eigen::Vector3d bounds_min, bounds_max;
    MeshBounds(mesh, &bounds_min, &bounds_max);
    resolved->tops = MakeTopLines(object.index, top, z_min - search, bounds_max.z() + 1.0, geometry);
  } else if (normal.z() < -kNadirCos) {
    resolved->warnings.push_back("faces downwards: the gimbal cannot look up at it; no strips");
  } else {
    resolved->lines = MakeFaceLines(object.index, -1, polygon, normal, search, search, geometry);
  }
}

ResolvedObject ResolvePlane(const Mission& mission, const PhotographicObjectSpec& object, const Mesh& mesh,
                            const RayCaster& caster, const StripGeometry& geometry, const PlannerOptions& options) {
  std::vector<Eigen::Vector3d> polygon = object.polygon_m;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  if (!object.group.empty()) {
    const auto group = std::find(mesh.groups.begin(), mesh.groups.end(), object.group);
    if (group == mesh.groups.end()) {
      std::string known;
      for (size_t i = 0; i < mesh.groups.size() && i < 12; ++i) known += (i ? ", " : "") + mesh.groups[i];
      FailObject(mission, object, "group", "= \"" + object.group + "\": no such group in the proxy (groups: " +
                                               known + (mesh.groups.size() > 12 ? ", ..." : "") + ")");
    }
    const int group_index = static_cast<int>(group - mesh.groups.begin());
    double area = 0;
    std::vector<int> triangles;
    for (int t = 0; t < mesh.NumTriangles(); ++t) {
      if (mesh.triangle_group[t] != group_index) continue;
      triangles.push_back(t);
      normal += mesh.FaceNormal(t) * mesh.TriangleArea(t);
      centroid += mesh.TriangleCentroid(t) * mesh.TriangleArea(t);
      area += mesh.TriangleArea(t);
    }
    if (triangles.empty() || area <= 0 || normal.norm() < 0.5 * area) {
      FailObject(mission, object, "group", "= \"" + object.group + "\": its triangles do not form a plane");
    }
    normal.normalize();
    centroid /= area;
    // The polygon: the convex hull of the group's corners in the plane.
    const Eigen::Vector3d u = std::abs(normal.z()) < 0.9 ? Eigen::Vector3d::UnitZ().cross(normal).normalized()
                                                         : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d v = normal.cross(u);
    std::vector<Eigen::Vector2d> points;
    for (int t : triangles) {
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d p = mesh.Vertex(mesh.triangles[t][k]) - centroid;
        points.emplace_back(p.dot(u), p.dot(v));
      }
    }
    polygon.clear();
    for (const Eigen::Vector2d& p : ConvexHull(points)) polygon.push_back(centroid + u * p.x() + v * p.y());
  } else {
    for (size_t i = 0; i < polygon.size(); ++i) normal += polygon[i].cross(polygon[(i + 1) % polygon.size()]);
    normal.normalize();
    for (const Eigen::Vector3d& p : polygon) centroid += p / static_cast<double>(polygon.size());
    // The winding the user drew says nothing reliable: the proxy's own normal decides the side.
    const NearestSurface nearest = caster.Nearest(centroid, options.search_fraction * geometry.stand_off_m +
                                                                options.snap_tolerance_m);
    if (!nearest.found) {
      FailObject(mission, object, "polygon_m", "no proxy surface near the polygon (centroid " + Format(centroid) + ")");
    }
    if (mesh.FaceNormal(nearest.triangle).dot(normal) < 0) normal = -normal;
  }
  ResolvedObject resolved;
  AddPlaneStrips(mission, object, polygon, normal, mesh, geometry, options, &resolved);
  json corners = json::array();
  for (const Eigen::Vector3d& p : polygon) corners.push_back(Vec(p));
  resolved.resolved = {{"polygon_m", corners}, {"normal", Vec(normal)}};
  resolved.no_surface_message = "the plane lies near no proxy surface facing it";
  return resolved;
}

ResolvedObject ResolveBody(const Mission& mission, const PhotographicObjectSpec& object, const Mesh& mesh,
                           [[maybe_unused]] const RayCaster& caster, const StripGeometry& geometry, const PlannerOptions& options) {
  Polygon2 footprint = object.footprint_m;
  std::optional<double> z_min = object.z_min_m, z_max = object.z_max_m;
  bool concave = false;
  if (object.footprint_auto) {
    const AutoFootprint found = ExtractFootprint(mesh, object.region_m, geometry, options);
    if (found.footprint.size() < 3) {
      FailObject(mission, object, object.region_m.empty() ? "footprint_m" : "region_m",
                 "encloses no proxy surface to take the footprint from");
    }
    footprint = found.footprint;
    concave = found.concave;
    if (!z_min) z_min = found.z_min_m;
    if (!z_max) z_max = found.z_max_m;
    if (!(*z_max > *z_min)) FailObject(mission, object, "z_max_m", "must be greater than z_min_m");
  }
  NOOK_CHECK(footprint.size() >= 3 && z_min && z_max) << object.json_path;
  // Projection searches the whole footprint inwards: upper storeys may step far back.
  double diameter = 0;
  for (const Eigen::Vector2d& a : footprint) {
    for (const Eigen::Vector2d& b : footprint) diameter = std::max(diameter, (a - b).norm());
  }
  const double search_out = options.search_fraction * geometry.stand_off_m;
  ResolvedObject resolved;
  int roof_planes = 0;
  for (size_t i = 0; i < footprint.size(); ++i) {
    const Eigen::Vector2d& a = footprint[i];
    const Eigen::Vector2d& b = footprint[(i + 1) % footprint.size()];
    const Eigen::Vector2d edge = b - a;
    if (edge.norm() < 1e-6) continue;
    const Eigen::Vector3d normal = Eigen::Vector3d(edge.y(), -edge.x(), 0.0).normalized();  // CCW: outward
    const std::vector<Eigen::Vector3d> face = {{a.x(), a.y(), *z_min}, {b.x(), b.y(), *z_min},
                                               {b.x(), b.y(), *z_max}, {a.x(), a.y(), *z_max}};
    const std::vector<StructureLine> lines =
        MakeFaceLines(object.index, static_cast<int>(i), face, normal, diameter, search_out, geometry);
    resolved.lines.insert(resolved.lines.end(), lines.begin(), lines.end());
  }
  if (object.top) {
    Eigen::Vector3d bounds_min, bounds_max;
    MeshBounds(mesh, &bounds_min, &bounds_max);
    resolved.tops = MakeTopLines(object.index, footprint, *z_min, std::max(*z_max, bounds_max.z()) + 1.0, geometry);
    RoofStrips roofs = MakeRoofStrips(object.index, mesh, footprint, *z_min, *z_max, geometry, options);
    for (TopLine& top : resolved.tops) {
      top.levels = true;  // terraces, eave tops, lower roofs: their own strips
      top.roof_planes = roofs.triangles;
    }
    resolved.lines.insert(resolved.lines.end(), roofs.lines.begin(), roofs.lines.end());
    roof_planes = roofs.planes;
  }
  json corners = json::array();
  for (const Eigen::Vector2d& p : footprint) corners.push_back(Vec(p));
  resolved.resolved = {{"footprint_m", corners},
                       {"footprint_source", object.footprint_auto ? (concave ? "auto (outline)" : "auto (convex hull)") : "given"},
                       {"z_min_m", *z_min},
                       {"z_max_m", *z_max},
                       {"faces", footprint.size()},
                       {"roof_planes", roof_planes}};
  resolved.no_surface_message = "the body encloses no proxy surface (no face or top meets the proxy)";
  return resolved;
}

}  // namespace

void FailObject(const Mission& mission, const PhotographicObjectSpec& object, const std::string& key,
                const std::string& message) {
  // "objects[0].at_m = [..]: ..." when the message starts with the value, else "path: message"
  // (the composition of core/json_reader.cc JsonReader::FailAt).
  const std::string path = object.json_path + (key.empty() ? "" : "." + key);
  throw InputError(mission.file.string() + ": " + path + (message.rfind("= ", 0) == 0 ? " " : ": ") + message);
}

std::vector<StructureLine> MakeFaceLines(int object, int face, const std::vector<Eigen::Vector3d>& polygon,
                                         const Eigen::Vector3d& normal, double search_in_m, double search_out_m,
                                         const StripGeometry& geometry) {
  std::vector<StructureLine> lines;
  // u: horizontal, along the strips; v: up the face. Lines are horizontal: one altitude each.
  const Eigen::Vector3d u = Eigen::Vector3d::UnitZ().cross(normal).normalized();
  const Eigen::Vector3d v = normal.cross(u);
  const Eigen::Vector3d origin = polygon[0];
  Polygon2 flat;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Eigen::Vector3d& p : polygon) {
    flat.emplace_back((p - origin).dot(u), (p - origin).dot(v));
    lo = std::min(lo, flat.back().y());
    hi = std::max(hi, flat.back().y());
  }
  const double half_band = geometry.footprint_height_m / 2;
  for (double centre : FootprintCentres(hi - lo, geometry.footprint_height_m, geometry.line_spacing_m, false)) {
    const double b = lo + centre;
    double a_min = 0, a_max = 0;
    if (!BandExtent(flat, Eigen::Vector2d::UnitX(), Eigen::Vector2d::UnitY(), b - half_band, b + half_band, &a_min,
                    &a_max)) {
      continue;
    }
    StructureLine line;
    line.object = object;
    line.kind = "facade";
    line.face = face;
    line.start_m = origin + u * a_min + v * b;
    line.end_m = origin + u * a_max + v * b;
    line.sketch_normal = normal;
    line.search_in_m = search_in_m;
    line.search_out_m = search_out_m;
    line.footprint_along_m = geometry.footprint_width_m;
    line.spacing_along_m = geometry.shot_spacing_m;
    line.group = std::max(face, 0);
    line.across = v;
    line.across_lo_m = lo - b;
    line.across_hi_m = hi - b;
    lines.push_back(line);
  }
  return lines;
}

ResolvedObject ResolveObject(const Mission& mission, const PhotographicObjectSpec& object, const Mesh& mesh,
                             const RayCaster& caster, const StripGeometry& geometry, const PlannerOptions& options) {
  switch (object.type) {
    case ObjectType::kPoint: return ResolvePoint(mission, object, mesh, caster, geometry, options);
    case ObjectType::kLine: return ResolveLine(mission, object, mesh, caster, geometry, options);
    case ObjectType::kPlane: return ResolvePlane(mission, object, mesh, caster, geometry, options);
    case ObjectType::kBody: return ResolveBody(mission, object, mesh, caster, geometry, options);
    case ObjectType::kAuto: return ResolveAuto(mission, object, mesh, caster, geometry, options);
  }
  NOOK_CHECK(false) << "unknown object type";
  return {};
}

}  // namespace nook::planner
