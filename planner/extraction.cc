#include "planner/extraction.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>

#include "core/error.h"
#include "core/mesh_io.h"
#include "core/pose.h"
#include "core/union_find.h"
#include "core/terrain.h"
#include "planner/roof_planes.h"

namespace nook::planner {
namespace {

using nlohmann::json;


bool InRegion(const Mesh& mesh, int t, const Polygon2& region) {
  if (region.empty()) return true;
  const Eigen::Vector3d c = mesh.TriangleCentroid(t);
  return PointInPolygon(c.head<2>(), region);
}

// A contour point is identified by the welded mesh edge it lies on, so neighbouring triangles
// produce bit-identical points and chains join exactly.
using EdgeKey = std::pair<int, int>;

struct Segment {
  EdgeKey from, to;
  Eigen::Vector2d p, q;
};

Eigen::Vector2d EdgePoint(const Mesh& mesh, int a, int b, double z) {
  // Canonical order (smaller welded id first): both triangles of an edge compute the same bits.
  if (a > b) std::swap(a, b);
  const Eigen::Vector3d pa = mesh.Vertex(a), pb = mesh.Vertex(b);
  const double t = (z - pa.z()) / (pb.z() - pa.z());
  return (pa + t * (pb - pa)).head<2>();
}

}  // namespace

std::vector<int> WeldVertices(const Mesh& mesh) {
  const int n = mesh.NumVertices();
  std::vector<std::tuple<long long, long long, long long, int>> keys(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = mesh.positions[i];
    keys[i] = {std::llround(p.x() * 100.0), std::llround(p.y() * 100.0), std::llround(p.z() * 100.0), i};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<int> welded(n);
  for (int i = 0; i < n;) {
    int j = i;
    while (j < n && std::get<0>(keys[j]) == std::get<0>(keys[i]) && std::get<1>(keys[j]) == std::get<1>(keys[i]) &&
           std::get<2>(keys[j]) == std::get<2>(keys[i])) {
      ++j;
    }
    for (int k = i; k < j; ++k) welded[std::get<3>(keys[k])] = std::get<3>(keys[i]);
    i = j;
  }
  return welded;
}

std::vector<ContourSection> SliceTriangles(const Mesh& mesh, const std::vector<int>& triangles,
                                           const std::vector<int>& welded, double z_m,
                                           double max_facade_tilt_deg) {
  const double max_normal_z = std::sin(DegToRad(max_facade_tilt_deg));
  std::vector<Segment> segments;
  for (int t : triangles) {
    const Eigen::Vector3d normal = mesh.FaceNormal(t);
    if (normal.norm() < 0.5 || std::abs(normal.z()) > max_normal_z) continue;
    int ids[3];
    bool above[3];
    for (int k = 0; k < 3; ++k) {
      ids[k] = welded[mesh.triangles[t][k]];
      above[k] = mesh.Vertex(ids[k]).z() >= z_m;
    }
    if (above[0] == above[1] && above[1] == above[2]) continue;
    std::vector<std::pair<EdgeKey, Eigen::Vector2d>> crossings;
    for (int k = 0; k < 3; ++k) {
      const int a = ids[k], b = ids[(k + 1) % 3];
      if (above[k] == above[(k + 1) % 3] || a == b) continue;
      crossings.push_back({{std::min(a, b), std::max(a, b)}, EdgePoint(mesh, a, b, z_m)});
    }
    if (crossings.size() != 2 || crossings[0].first == crossings[1].first) continue;
    Segment segment{crossings[0].first, crossings[1].first, crossings[0].second, crossings[1].second};
    // Outside on the right: the right-hand perpendicular of p -> q points along the normal.
    const Eigen::Vector2d d = segment.q - segment.p;
    if (Eigen::Vector2d(d.y(), -d.x()).dot(normal.head<2>()) < 0) {
      std::swap(segment.from, segment.to);
      std::swap(segment.p, segment.q);
    }
    segments.push_back(segment);
  }
  // Chain: follow each segment's end to an unused segment starting there (first by order).
  std::map<EdgeKey, std::vector<int>> starting, ending;
  for (int i = 0; i < static_cast<int>(segments.size()); ++i) {
    starting[segments[i].from].push_back(i);
    ending[segments[i].to].push_back(i);
  }
  std::vector<bool> used(segments.size(), false);
  auto take = [&](const std::vector<int>& candidates) {
    for (int c : candidates) {
      if (!used[c]) {
        used[c] = true;
        return c;
      }
    }
    return -1;
  };
  std::vector<ContourSection> sections;
  for (int seed = 0; seed < static_cast<int>(segments.size()); ++seed) {
    if (used[seed]) continue;
    used[seed] = true;
    std::vector<int> forward = {seed};
    while (true) {
      const auto it = starting.find(segments[forward.back()].to);
      if (it == starting.end() || segments[forward.back()].to == segments[seed].from) break;
      const int next = take(it->second);
      if (next < 0) break;
      forward.push_back(next);
    }
    const bool closed = segments[forward.back()].to == segments[seed].from;
    std::vector<int> backward;
    if (!closed) {
      EdgeKey head = segments[seed].from;
      while (true) {
        const auto it = ending.find(head);
        if (it == ending.end()) break;
        const int previous = take(it->second);
        if (previous < 0) break;
        backward.push_back(previous);
        head = segments[previous].from;
      }
    }
    ContourSection section;
    section.z_m = z_m;
    section.closed = closed;
    for (auto it = backward.rbegin(); it != backward.rend(); ++it) section.points.push_back(segments[*it].p);
    for (int s : forward) section.points.push_back(segments[s].p);
    if (!closed) section.points.push_back(segments[forward.back()].q);
    if (section.points.size() >= 2) sections.push_back(std::move(section));
  }
  return sections;
}

namespace {

// Outline of the proxy seen from above: the XY projection of `triangles` rasterised on a grid of
// `cell_m`, closed morphologically by `close_m` (gaps between walls, missing walls of scans), holes
// filled, and the outer boundary traced (Moore neighbours). Cell centres, so within cell_m of the
// true outline; empty when nothing is there.
Polygon2 ProjectedOutline(const Mesh& mesh, const std::vector<int>& triangles, double cell_m, double close_m) {
  Eigen::Vector2d lo(std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (int t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d p = mesh.Vertex(mesh.triangles[t][k]).head<2>();
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  if (!(hi.x() >= lo.x())) return {};
  // Keep the grid below ~4 M cells for district-sized regions.
  cell_m = std::max(cell_m, std::sqrt((hi - lo).prod() / 4e6));
  const int radius = static_cast<int>(std::ceil(close_m / cell_m));
  const int pad = radius + 2;
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell_m)) + 2 * pad;
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / cell_m)) + 2 * pad;
  std::vector<uint8_t> grid(static_cast<size_t>(nx) * ny, 0);
  auto cell_of = [&](const Eigen::Vector2d& p) {
    return Eigen::Vector2i(static_cast<int>(std::floor((p.x() - lo.x()) / cell_m)) + pad,
                           static_cast<int>(std::floor((p.y() - lo.y()) / cell_m)) + pad);
  };
  auto centre_of = [&](int x, int y) {
    return Eigen::Vector2d(lo.x() + (x - pad + 0.5) * cell_m, lo.y() + (y - pad + 0.5) * cell_m);
  };
  for (int t : triangles) {
    Eigen::Vector2d c[3];
    for (int k = 0; k < 3; ++k) c[k] = mesh.Vertex(mesh.triangles[t][k]).head<2>();
    // Edges (vertical walls project to segments), then the interior.
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d a = c[k], b = c[(k + 1) % 3];
      const int steps = static_cast<int>(std::ceil((b - a).norm() / (0.5 * cell_m))) + 1;
      for (int s = 0; s <= steps; ++s) {
        const Eigen::Vector2i g = cell_of(a + (b - a) * (static_cast<double>(s) / steps));
        grid[static_cast<size_t>(g.y()) * nx + g.x()] = 1;
      }
    }
    const double area2 = (c[1] - c[0]).x() * (c[2] - c[0]).y() - (c[1] - c[0]).y() * (c[2] - c[0]).x();
    if (std::abs(area2) < cell_m * cell_m) continue;
    const Eigen::Vector2i g0 = cell_of(c[0].cwiseMin(c[1]).cwiseMin(c[2]));
    const Eigen::Vector2i g1 = cell_of(c[0].cwiseMax(c[1]).cwiseMax(c[2]));
    for (int y = g0.y(); y <= g1.y(); ++y) {
      for (int x = g0.x(); x <= g1.x(); ++x) {
        const Eigen::Vector2d p = centre_of(x, y);
        double w[3];
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector2d a = c[(k + 1) % 3] - p, b = c[(k + 2) % 3] - p;
          w[k] = (a.x() * b.y() - a.y() * b.x()) / area2;
        }
        if (w[0] >= 0 && w[1] >= 0 && w[2] >= 0) grid[static_cast<size_t>(y) * nx + x] = 1;
      }
    }
  }
  // Closing: dilate then erode with a (2r+1)^2 square, separably.
  auto pass = [&](bool dilate) {
    std::vector<uint8_t> tmp(grid.size());
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) {
        uint8_t v = dilate ? 0 : 1;
        for (int k = std::max(0, x - radius); k <= std::min(nx - 1, x + radius); ++k) {
          v = dilate ? std::max(v, grid[static_cast<size_t>(y) * nx + k]) : std::min(v, grid[static_cast<size_t>(y) * nx + k]);
        }
        tmp[static_cast<size_t>(y) * nx + x] = v;
      }
    }
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) {
        uint8_t v = dilate ? 0 : 1;
        for (int k = std::max(0, y - radius); k <= std::min(ny - 1, y + radius); ++k) {
          v = dilate ? std::max(v, tmp[static_cast<size_t>(k) * nx + x]) : std::min(v, tmp[static_cast<size_t>(k) * nx + x]);
        }
        grid[static_cast<size_t>(y) * nx + x] = v;
      }
    }
  };
  pass(true);
  pass(false);
  auto inside = [&](int x, int y) { return x >= 0 && y >= 0 && x < nx && y < ny && grid[static_cast<size_t>(y) * nx + x]; };
  // Start: the first filled cell in scan order; its west neighbour is empty.
  int sx = -1, sy = -1;
  for (int y = 0; y < ny && sx < 0; ++y) {
    for (int x = 0; x < nx; ++x) {
      if (inside(x, y)) {
        sx = x;
        sy = y;
        break;
      }
    }
  }
  if (sx < 0) return {};
  static const int kDx[8] = {0, 1, 1, 1, 0, -1, -1, -1};  // N, NE, E, SE, S, SW, W, NW
  static const int kDy[8] = {1, 1, 0, -1, -1, -1, 0, 1};
  auto direction_of = [&](int dx, int dy) {
    for (int k = 0; k < 8; ++k) {
      if (kDx[k] == dx && kDy[k] == dy) return k;
    }
    return 6;
  };
  Polygon2 outline = {centre_of(sx, sy)};
  int px = sx, py = sy, back = 6;
  int first_move = -1;
  for (size_t guard = 0; guard < 4 * grid.size(); ++guard) {
    int found = -1;
    for (int k = 1; k <= 8; ++k) {
      const int dir = (back + k) % 8;
      if (inside(px + kDx[dir], py + kDy[dir])) {
        found = dir;
        break;
      }
    }
    if (found < 0) break;  // a single cell
    // Back at the start about to repeat the first move: the loop is closed.
    if (first_move < 0) {
      first_move = found;
    } else if (px == sx && py == sy && found == first_move) {
      outline.pop_back();  // the start, added again on arrival
      break;
    }
    const int prev = (found + 7) % 8;
    const int bx = px + kDx[prev], by = py + kDy[prev];
    px += kDx[found];
    py += kDy[found];
    back = direction_of(bx - px, by - py);
    outline.push_back(centre_of(px, py));
  }
  return outline;
}

}  // namespace

AutoFootprint ExtractFootprint(const Mesh& mesh, const Polygon2& region, const StripGeometry& geometry,
                               const PlannerOptions& options) {
  AutoFootprint result;
  std::vector<int> triangles;
  std::vector<Eigen::Vector2d> points;
  double z_min = std::numeric_limits<double>::infinity(), z_max = -z_min;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    if (!InRegion(mesh, t, region) || mesh.TriangleArea(t) <= 0) continue;
    triangles.push_back(t);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = mesh.Vertex(mesh.triangles[t][k]);
      points.push_back(p.head<2>());
      z_min = std::min(z_min, p.z());
      z_max = std::max(z_max, p.z());
    }
  }
  const Polygon2 hull = ConvexHull(points);
  if (hull.size() < 3 || std::abs(SignedArea(hull)) < 1e-6 || !(z_max > z_min)) return result;
  result.z_min_m = z_min;
  result.z_max_m = z_max;
  const double tolerance = std::max(0.1, options.simplify_fraction * geometry.footprint_width_m);
  // L and U shapes: the outline seen from above keeps the notches the hull would bridge.
  const Polygon2 traced = ProjectedOutline(mesh, triangles, 0.25, 1.0);
  Polygon2 outline;
  if (traced.size() >= 3 && std::abs(SignedArea(traced)) >= 0.5 * SignedArea(hull)) {
    for (int i : DouglasPeuckerClosed(traced, tolerance)) outline.push_back(traced[i]);
    result.concave = true;
  }
  if (outline.size() < 3 || std::abs(SignedArea(outline)) < 1e-6) {
    outline.clear();
    for (int i : DouglasPeuckerClosed(hull, tolerance)) outline.push_back(hull[i]);
    result.concave = false;
  }
  if (SignedArea(outline) < 0) std::reverse(outline.begin(), outline.end());
  result.footprint = outline;
  return result;
}

ResolvedObject ResolveAuto(const Mission& mission, const PhotographicObjectSpec& object, const Mesh& mesh,
                           const RayCaster& caster, const StripGeometry& geometry, const PlannerOptions& options) {
  ResolvedObject resolved;
  const std::vector<int> welded = WeldVertices(mesh);
  // Buildings: triangles connected through welded corners.
  std::vector<int> selected;
  UnionFind components(mesh.NumVertices());
  // Terrain is context, not a building: the same rule as the evaluation's target (a sloping
  // ground would otherwise be "a building" flown over with a nadir grid).
  const Terrain terrain = DetectTerrain(mesh);
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    if (mesh.TriangleArea(t) <= 0 || terrain.mask[t] || !InRegion(mesh, t, object.region_m)) continue;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int k = 0; k < 3; ++k) {
      lo = std::min(lo, mesh.Vertex(mesh.triangles[t][k]).z());
      hi = std::max(hi, mesh.Vertex(mesh.triangles[t][k]).z());
    }
    if ((object.z_min_m && hi < *object.z_min_m) || (object.z_max_m && lo > *object.z_max_m)) continue;
    selected.push_back(t);
    components.Unite(welded[mesh.triangles[t][0]], welded[mesh.triangles[t][1]]);
    components.Unite(welded[mesh.triangles[t][0]], welded[mesh.triangles[t][2]]);
  }
  std::map<int, std::vector<int>> buildings;  // by smallest welded vertex: a deterministic order
  for (int t : selected) buildings[components.Find(welded[mesh.triangles[t][0]])].push_back(t);

  const double tolerance = options.simplify_fraction * geometry.footprint_width_m;
  const double min_segment = options.min_segment_fraction * geometry.footprint_width_m;
  const double search = std::max(2 * tolerance, 1.0);
  Eigen::Vector3d bounds_min, bounds_max;
  MeshBounds(mesh, &bounds_min, &bounds_max);
  std::vector<StructureLine> candidates;
  int building_count = 0;
  // Per building, for the tops: its corners (XY) and height range.
  struct TopPart {
    std::vector<Eigen::Vector2d> corners;
    Eigen::Vector2d lo, hi;
    double z_lo = 0, z_hi = 0;
  };
  std::vector<TopPart> top_parts;
  for (const auto& [root, triangles] : buildings) {
    double z_lo = std::numeric_limits<double>::infinity(), z_hi = -z_lo;
    std::vector<Eigen::Vector2d> corners;
    double area = 0;
    for (int t : triangles) {
      area += mesh.TriangleArea(t);
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d p = mesh.Vertex(mesh.triangles[t][k]);
        z_lo = std::min(z_lo, p.z());
        z_hi = std::max(z_hi, p.z());
        corners.push_back(p.head<2>());
      }
    }
    if (object.z_min_m) z_lo = std::max(z_lo, *object.z_min_m);
    if (object.z_max_m) z_hi = std::min(z_hi, *object.z_max_m);
    if (area < 1.0 || !(z_hi > z_lo)) continue;  // fragments: nothing to plan a strip for
    ++building_count;
    // Contour planes at the strip heights of this building (Eq. 1 across its height).
    for (double centre :
         FootprintCentres(z_hi - z_lo, geometry.footprint_height_m, geometry.line_spacing_m, false)) {
      const double z = z_lo + centre;
      for (const ContourSection& section : SliceTriangles(mesh, triangles, welded, z, options.max_facade_tilt_deg)) {
        std::vector<int> kept = section.closed ? DouglasPeuckerClosed(section.points, tolerance)
                                               : DouglasPeucker(section.points, tolerance);
        const int count = static_cast<int>(kept.size());
        const int segments = section.closed ? count : count - 1;
        for (int j = 0; j < segments; ++j) {
          const Eigen::Vector2d p = section.points[kept[j]];
          const Eigen::Vector2d q = section.points[kept[(j + 1) % count]];
          const Eigen::Vector2d d = q - p;
          if (d.norm() < std::max(min_segment, 1e-3)) continue;
          StructureLine line;
          line.object = object.index;
          line.kind = "line";
          line.start_m = Eigen::Vector3d(p.x(), p.y(), z);
          line.end_m = Eigen::Vector3d(q.x(), q.y(), z);
          line.sketch_normal = Eigen::Vector3d(d.y(), -d.x(), 0.0).normalized();
          line.search_in_m = search;
          line.search_out_m = search;
          line.footprint_along_m = geometry.footprint_width_m;
          line.spacing_along_m = geometry.shot_spacing_m;
          // Re-planned closer (street canyons), the line's own band of the wall is covered anew.
          line.group = static_cast<int>(candidates.size());
          line.across_lo_m = std::max(z_lo, z - geometry.footprint_height_m / 2) - z;
          line.across_hi_m = std::min(z_hi, z + geometry.footprint_height_m / 2) - z;
          candidates.push_back(line);
        }
      }
    }
    if (object.top) {
      TopPart part;
      part.lo = part.hi = corners.front();
      for (const Eigen::Vector2d& p : corners) {
        part.lo = part.lo.cwiseMin(p);
        part.hi = part.hi.cwiseMax(p);
      }
      part.corners = std::move(corners);
      part.z_lo = z_lo;
      part.z_hi = z_hi;
      top_parts.push_back(std::move(part));
    }
  }
  // Tops per group of buildings that overlap seen from above (storeys, eaves and roofs modelled as
  // separate solids, stacked): one set of nadir bands over the group, whose levels each get their
  // own strips (terraces, eave tops, lower roofs), the floor the group's lowest point.
  UnionFind stacked(static_cast<int>(top_parts.size()));
  std::vector<StructureLine> roof_lines;  // sloped roofs (roof_planes.h)
  int roof_planes = 0;
  for (size_t a = 0; a < top_parts.size(); ++a) {
    for (size_t b = 0; b < a; ++b) {
      const TopPart& p = top_parts[a];
      const TopPart& q = top_parts[b];
      if ((p.lo.array() < q.hi.array()).all() && (q.lo.array() < p.hi.array()).all()) {
        stacked.Unite(static_cast<int>(a), static_cast<int>(b));
      }
    }
  }
  for (size_t g = 0; g < top_parts.size(); ++g) {
    if (stacked.Find(static_cast<int>(g)) != static_cast<int>(g)) continue;
    std::vector<Eigen::Vector2d> corners;
    double z_lo = std::numeric_limits<double>::infinity(), z_hi = -z_lo;
    for (size_t i = g; i < top_parts.size(); ++i) {
      if (stacked.Find(static_cast<int>(i)) != static_cast<int>(g)) continue;
      corners.insert(corners.end(), top_parts[i].corners.begin(), top_parts[i].corners.end());
      z_lo = std::min(z_lo, top_parts[i].z_lo);
      z_hi = std::max(z_hi, top_parts[i].z_hi);
    }
    const Polygon2 outline = ConvexHull(corners);
    std::vector<TopLine> tops = MakeTopLines(object.index, outline, z_lo, std::max(z_hi, bounds_max.z()) + 1.0, geometry);
    const RoofStrips roofs = MakeRoofStrips(object.index, mesh, outline, z_lo, z_hi, geometry, options);
    for (TopLine& top : tops) {
      top.levels = true;
      top.roof_planes = roofs.triangles;
    }
    roof_lines.insert(roof_lines.end(), roofs.lines.begin(), roofs.lines.end());
    roof_planes += roofs.planes;
    resolved.tops.insert(resolved.tops.end(), tops.begin(), tops.end());
  }
  // Party walls and walls facing another building within the clearance: probe outwards from the
  // middle of each segment. Inside a neighbour, the first hit faces away from the probe.
  const double probe = std::max(options.snap_tolerance_m, mission.requirements.min_clearance_m);
  std::vector<Ray> rays;
  for (const StructureLine& line : candidates) {
    const Eigen::Vector3d middle = (line.start_m + line.end_m) / 2 + line.sketch_normal * 0.05;
    rays.push_back({middle, line.sketch_normal, 0.0, probe});
  }
  std::vector<RayHit> hits(rays.size());
  caster.IntersectBatch(rays, hits);
  int enclosed = 0;
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (hits[i].hit) {
      ++enclosed;
      continue;
    }
    resolved.lines.push_back(candidates[i]);
  }
  resolved.lines.insert(resolved.lines.end(), roof_lines.begin(), roof_lines.end());
  resolved.resolved = {{"buildings", building_count},
                       {"line_objects", resolved.lines.size()},
                       {"enclosed_segments", enclosed},
                       {"top_lines", resolved.tops.size()},
                       {"roof_planes", roof_planes}};
  resolved.no_surface_message = object.region_m.empty() ? "the proxy holds no surface to extract objects from"
                                                        : "region_m encloses no proxy surface to extract objects from";
  return resolved;
}

}  // namespace nook::planner
