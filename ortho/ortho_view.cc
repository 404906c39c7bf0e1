#include "ortho/ortho_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/error.h"
#include "core/limits.h"
#include "core/mesh_io.h"

namespace nook {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
// Snapping tolerance in pixels: an edge within this of a grid line is on it, so round-off (CRS
// coordinates near 10^7 m over 0.2 mm pixels; float32 mesh vertices) never adds a column.
constexpr double kSnapEpsilonPx = 1e-3;

double SnapDown(double value, double step) { return std::floor(value / step + kSnapEpsilonPx) * step; }
double SnapUp(double value, double step) { return std::ceil(value / step - kSnapEpsilonPx) * step; }

// Fills the pixel window of `grid` from a plane-coordinate extent, snapped outward.
void SetWindow(const PlaneExtent& extent, double pixel_size_m, OrthoGrid* grid) {
  if (!(extent.u1 > extent.u0) || !(extent.v1 > extent.v0)) {
    throw InputError("ortho extent is empty (u " + std::to_string(extent.u0) + ".." + std::to_string(extent.u1) +
                     ", v " + std::to_string(extent.v0) + ".." + std::to_string(extent.v1) + ")");
  }
  const double u0 = SnapDown(extent.u0, pixel_size_m), u1 = SnapUp(extent.u1, pixel_size_m);
  const double v0 = SnapDown(extent.v0, pixel_size_m), v1 = SnapUp(extent.v1, pixel_size_m);
  grid->pixel_size_m = pixel_size_m;
  grid->u0_m = u0;
  grid->v1_m = v1;
  const double width = std::round((u1 - u0) / pixel_size_m), height = std::round((v1 - v0) / pixel_size_m);
  if (width > kMaxOrthoSidePx || height > kMaxOrthoSidePx || width * height > kMaxOrthoPixels) {
    char message[400];
    std::snprintf(message, sizeof message,
                  "ortho image of %.0f x %.0f px (%.3g px) is too large: at most %.0f px a side and %.3g px in "
                  "all; raise the pixel size (--gsd, ortho.gsd_m) or narrow the extent (--extent, ortho.extent_m); "
                  "docs/limits.md",
                  width, height, width * height, kMaxOrthoSidePx, kMaxOrthoPixels);
    throw InputError(message);
  }
  grid->width_px = std::max(1, static_cast<int>(width));
  grid->height_px = std::max(1, static_cast<int>(height));
}

}  // namespace

OrthoViewSpec OrthoViewSpec::Parse(const std::string& text, const std::string& what) {
  OrthoViewSpec spec;
  if (text == "dom") return spec;
  if (text == "facades") {
    spec.kind = OrthoViewKind::kFacades;
    return spec;
  }
  if (text.rfind("facade:", 0) == 0) {
    spec.kind = OrthoViewKind::kFacade;
    try {
      size_t used = 0;
      spec.azimuth_deg = std::stod(text.substr(7), &used);
      if (used != text.size() - 7 || !std::isfinite(spec.azimuth_deg)) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw InputError(what + " = \"" + text + "\": facade:AZ needs an azimuth in degrees, e.g. facade:90");
    }
    spec.azimuth_deg = std::fmod(std::fmod(spec.azimuth_deg, 360.0) + 360.0, 360.0);
    return spec;
  }
  throw InputError(what + " = \"" + text + "\": must be dom, facade:AZ (azimuth in degrees) or facades");
}

std::string OrthoViewSpec::Name() const {
  switch (kind) {
    case OrthoViewKind::kDom: return "dom";
    case OrthoViewKind::kFacades: return "facades";
    case OrthoViewKind::kFacade: {
      char buffer[32];
      std::snprintf(buffer, sizeof buffer, "facade:%g", azimuth_deg);
      return buffer;
    }
  }
  return "dom";
}

std::array<double, 6> OrthoGrid::GeoTransform() const {
  return {u0_m, pixel_size_m, 0.0, v1_m, 0.0, -pixel_size_m};
}

OrthographicView OrthoGrid::TileView(int col, int row, int w, int h) const {
  OrthographicView view;
  view.corner_m = origin_m + (u0_m + col * pixel_size_m) * u_axis + (v1_m - row * pixel_size_m) * v_axis +
                  near_m * n_axis();
  view.right = u_axis;
  view.down = -v_axis;
  view.pixel_size_m = pixel_size_m;
  view.width_px = w;
  view.height_px = h;
  view.depth_range_m = depth_range_m;
  return view;
}

Eigen::Vector3d OrthoGrid::PlanePoint(double col, double row) const {
  return origin_m + (u0_m + col * pixel_size_m) * u_axis + (v1_m - row * pixel_size_m) * v_axis;
}

OrthoGrid MakeDomGrid(const Mesh& mesh, const Eigen::Vector3d& offset_m, double pixel_size_m,
                      const std::optional<PlaneExtent>& extent_proxy) {
  NOOK_CHECK(pixel_size_m > 0) << "pixel size " << pixel_size_m;
  Eigen::Vector3d lo, hi;
  MeshBounds(mesh, &lo, &hi);
  OrthoGrid grid;
  grid.name = "dom";
  grid.origin_m = -offset_m;  // u, v, n = CRS easting, northing, height
  grid.u_axis = Eigen::Vector3d::UnitX();
  grid.v_axis = Eigen::Vector3d::UnitY();
  PlaneExtent extent{lo.x(), lo.y(), hi.x(), hi.y()};
  if (extent_proxy) extent = *extent_proxy;
  extent.u0 += offset_m.x();
  extent.u1 += offset_m.x();
  extent.v0 += offset_m.y();
  extent.v1 += offset_m.y();
  SetWindow(extent, pixel_size_m, &grid);
  const double margin = std::max(1.0, 0.01 * (hi.z() - lo.z()));
  grid.near_m = hi.z() + offset_m.z() + margin;
  grid.depth_range_m = hi.z() - lo.z() + 2 * margin;
  return grid;
}

OrthoGrid MakeFacadeGrid(const Mesh& mesh, const Eigen::Vector3d& offset_m, double azimuth_deg,
                         double pixel_size_m, const std::optional<PlaneExtent>& extent) {
  NOOK_CHECK(pixel_size_m > 0 && mesh.NumVertices() > 0) << "pixel size " << pixel_size_m;
  const double a = azimuth_deg * kDegToRad;
  const Eigen::Vector3d forward(std::sin(a), std::cos(a), 0.0);
  OrthoGrid grid;
  grid.u_axis = Eigen::Vector3d(std::cos(a), -std::sin(a), 0.0);
  grid.v_axis = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d n = grid.n_axis();  // = -forward
  double u_min = 1e300, u_max = -1e300, n_min = 1e300, n_max = -1e300, z_min = 1e300, z_max = -1e300;
  for (int i = 0; i < mesh.NumVertices(); ++i) {
    const Eigen::Vector3d p = mesh.Vertex(i);
    const double u = grid.u_axis.dot(p), d = n.dot(p);
    u_min = std::min(u_min, u);
    u_max = std::max(u_max, u);
    n_min = std::min(n_min, d);
    n_max = std::max(n_max, d);
    z_min = std::min(z_min, p.z());
    z_max = std::max(z_max, p.z());
  }
  char name[32];
  std::snprintf(name, sizeof name, "facade_%03d", static_cast<int>(std::lround(azimuth_deg)) % 360);
  grid.name = name;
  // Plane through the front-most vertex, u = 0 at the model's left end, v = CRS height.
  grid.origin_m = u_min * grid.u_axis + n_max * n - offset_m.z() * Eigen::Vector3d::UnitZ();
  PlaneExtent window{0.0, z_min + offset_m.z(), u_max - u_min, z_max + offset_m.z()};
  if (extent) window = *extent;
  SetWindow(window, pixel_size_m, &grid);
  const double margin = std::max(0.5, 0.01 * (n_max - n_min));
  grid.near_m = margin;
  grid.depth_range_m = n_max - n_min + 2 * margin;
  return grid;
}

std::vector<FacadePlane> DetectFacadePlanes(const Mesh& mesh, const FacadeDetectionOptions& options) {
  struct Candidate {
    Eigen::Vector3d normal, centroid;
    double area, azimuth_deg;
    int index;
  };
  const double max_nz = std::sin(options.max_tilt_deg * kDegToRad);
  std::vector<Candidate> candidates;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    const Eigen::Vector3d normal = mesh.FaceNormal(t);
    const double area = mesh.TriangleArea(t);
    if (area <= 0 || std::abs(normal.z()) > max_nz) continue;
    double azimuth = std::atan2(normal.x(), normal.y()) / kDegToRad;
    if (azimuth < 0) azimuth += 360;
    candidates.push_back({normal, mesh.TriangleCentroid(t), area, azimuth, t});
  }
  auto angle_between = [](double a, double b) {
    const double d = std::fmod(std::abs(a - b), 360.0);
    return std::min(d, 360.0 - d);
  };
  std::vector<bool> used(candidates.size(), false);
  std::vector<FacadePlane> planes;
  // Azimuth clusters: the 1-degree histogram smoothed over the window, largest peak first.
  for (int round = 0; round < 4 * options.max_planes; ++round) {
    std::vector<double> histogram(360, 0.0);
    for (size_t i = 0; i < candidates.size(); ++i) {
      if (!used[i]) histogram[static_cast<int>(candidates[i].azimuth_deg) % 360] += candidates[i].area;
    }
    const int half = std::max(1, static_cast<int>(options.azimuth_window_deg / 2));
    int best_bin = -1;
    double best = 0;
    for (int b = 0; b < 360; ++b) {
      double sum = 0;
      for (int k = -half; k <= half; ++k) sum += histogram[(b + k + 360) % 360];
      if (sum > best) best = sum, best_bin = b;
    }
    if (best_bin < 0 || best < options.min_area_m2) break;
    // Members of this azimuth cluster; their mean normal refines the direction.
    std::vector<size_t> members;
    Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < candidates.size(); ++i) {
      if (used[i] || angle_between(candidates[i].azimuth_deg, best_bin + 0.5) > options.azimuth_window_deg) continue;
      members.push_back(i);
      normal_sum += candidates[i].area * candidates[i].normal;
    }
    for (size_t i : members) used[i] = true;
    normal_sum.z() = 0;
    if (normal_sum.norm() <= 0) continue;
    const Eigen::Vector3d normal = normal_sum.normalized();
    // Offsets along the normal, sorted: the densest window (by area) is the next plane. Two
    // pointers over prefix sums keep this O(n log n) on million-triangle meshes.
    std::vector<double> offsets(members.size());
    for (size_t j = 0; j < members.size(); ++j) offsets[j] = normal.dot(candidates[members[j]].centroid);
    std::vector<size_t> order(members.size());
    for (size_t j = 0; j < order.size(); ++j) order[j] = j;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return offsets[a] < offsets[b]; });
    std::vector<bool> taken(members.size(), false);
    const size_t first_of_cluster = planes.size();
    std::vector<double> prefix(members.size() + 1);
    while (true) {
      for (size_t k = 0; k < order.size(); ++k) {
        prefix[k + 1] = prefix[k] + (taken[order[k]] ? 0.0 : candidates[members[order[k]]].area);
      }
      double best_area = 0, best_offset = 0;
      size_t lo = 0, hi = 0;
      for (size_t k = 0; k < order.size(); ++k) {
        const double offset = offsets[order[k]];
        while (offsets[order[lo]] < offset - options.offset_window_m) ++lo;
        while (hi < order.size() && offsets[order[hi]] <= offset + options.offset_window_m) ++hi;
        const double area = prefix[hi] - prefix[lo];
        if (area > best_area) best_area = area, best_offset = offset;
      }
      if (best_area < options.min_area_m2) break;
      FacadePlane plane;
      plane.normal = normal;
      plane.facing_deg = std::fmod(std::atan2(normal.x(), normal.y()) / kDegToRad + 360.0, 360.0);
      const Eigen::Vector3d u_axis = Eigen::Vector3d::UnitZ().cross(normal);
      double offset_sum = 0;
      plane.u_min_m = plane.z_min_m = 1e300;
      plane.u_max_m = plane.z_max_m = -1e300;
      for (size_t k = 0; k < members.size(); ++k) {
        const Candidate& c = candidates[members[k]];
        if (taken[k] || std::abs(offsets[k] - best_offset) > options.offset_window_m) continue;
        taken[k] = true;
        plane.area_m2 += c.area;
        ++plane.triangles;
        offset_sum += c.area * normal.dot(c.centroid);
        Eigen::Vector3d corners[3];
        mesh.TriangleCorners(c.index, &corners[0], &corners[1], &corners[2]);
        for (const Eigen::Vector3d& p : corners) {
          plane.u_min_m = std::min(plane.u_min_m, u_axis.dot(p));
          plane.u_max_m = std::max(plane.u_max_m, u_axis.dot(p));
          plane.z_min_m = std::min(plane.z_min_m, p.z());
          plane.z_max_m = std::max(plane.z_max_m, p.z());
        }
      }
      plane.point_m = (offset_sum / plane.area_m2) * normal + plane.u_min_m * u_axis;
      plane.point_m.z() = plane.z_min_m;
      // A parallel part of a larger plane of this cluster (found earlier) joins it.
      bool merged = false;
      for (size_t q = first_of_cluster; q < planes.size() && !merged; ++q) {
        FacadePlane& big = planes[q];
        const double gap = normal.dot(plane.point_m) - normal.dot(big.point_m);
        const double overlap = std::min(big.u_max_m, plane.u_max_m) - std::max(big.u_min_m, plane.u_min_m);
        if (std::abs(gap) > options.merge_distance_m || overlap < 0.5 * (plane.u_max_m - plane.u_min_m)) continue;
        const Eigen::Vector3d on_plane = big.point_m - (u_axis.dot(big.point_m) - std::min(big.u_min_m, plane.u_min_m)) * u_axis;
        big.area_m2 += plane.area_m2;
        big.triangles += plane.triangles;
        big.u_min_m = std::min(big.u_min_m, plane.u_min_m);
        big.u_max_m = std::max(big.u_max_m, plane.u_max_m);
        big.z_min_m = std::min(big.z_min_m, plane.z_min_m);
        big.z_max_m = std::max(big.z_max_m, plane.z_max_m);
        big.protrusion_m = std::max({big.protrusion_m, gap + plane.protrusion_m});
        big.point_m = on_plane;
        big.point_m.z() = big.z_min_m;
        merged = true;
      }
      if (!merged) planes.push_back(plane);
    }
  }
  std::sort(planes.begin(), planes.end(), [](const FacadePlane& a, const FacadePlane& b) { return a.area_m2 > b.area_m2; });
  const double largest = planes.empty() ? 0 : planes.front().area_m2;
  std::erase_if(planes, [&](const FacadePlane& p) { return p.area_m2 < options.min_area_ratio * largest; });
  if (static_cast<int>(planes.size()) > options.max_planes) planes.resize(options.max_planes);
  return planes;
}

OrthoGrid MakeFacadePlaneGrid(const FacadePlane& plane, const Eigen::Vector3d& offset_m, double pixel_size_m,
                              double margin_m, double depth_m) {
  NOOK_CHECK(pixel_size_m > 0 && margin_m >= 0 && depth_m > 0) << "facade grid parameters";
  OrthoGrid grid;
  grid.u_axis = Eigen::Vector3d::UnitZ().cross(plane.normal).normalized();
  grid.v_axis = Eigen::Vector3d::UnitZ();
  // origin: on the plane, at its left end (u = 0), at CRS height 0.
  const double offset = plane.normal.dot(plane.point_m);
  grid.origin_m = offset * plane.normal + plane.u_min_m * grid.u_axis - offset_m.z() * Eigen::Vector3d::UnitZ();
  const PlaneExtent window{0.0, plane.z_min_m + offset_m.z(), plane.u_max_m - plane.u_min_m,
                           plane.z_max_m + offset_m.z()};
  SetWindow(window, pixel_size_m, &grid);
  grid.near_m = margin_m + plane.protrusion_m;
  grid.depth_range_m = grid.near_m + depth_m;
  return grid;
}

}  // namespace nook
