// Orthographic views of the proxy (paper 4.3): the DOM from above, facade elevations from any
// azimuth, and the dominant vertical facade planes found in the mesh.
//
// Every view is an OrthoGrid: a plane with axes u (image right), v (image up) and n = u x v
// (toward the viewer), a pixel size and an integer pixel window whose edges are whole multiples of
// the pixel size in plane coordinates, so the geotransform holds the grid exactly. Plane
// coordinates: DOM u, v = CRS easting, northing (proxy x, y + proxy.offset_m); facades u along the
// facade from its left end, v = height (proxy z + offset_m.z).
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "renderer/renderer.h"

namespace nook {

enum class OrthoViewKind { kDom, kFacade, kFacades };

// "dom", "facade:AZ" (looking toward azimuth AZ degrees clockwise from north: a south-facing
// facade is seen with facade:0) or "facades" (one image per dominant facade plane).
struct OrthoViewSpec {
  OrthoViewKind kind = OrthoViewKind::kDom;
  double azimuth_deg = 0.0;  // facade:AZ only
  // Throws nook::InputError naming `what` (e.g. "--view") for anything else.
  static OrthoViewSpec Parse(const std::string& text, const std::string& what = "view");
  std::string Name() const;  // "dom", "facade:90", "facades"
};

// A raster grid on an orthographic image plane (proxy frame, metres).
struct OrthoGrid {
  std::string name;                                    // output base name ("dom", "facade_03")
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();  // plane point with u = v = 0
  Eigen::Vector3d u_axis = Eigen::Vector3d::UnitX();   // image right
  Eigen::Vector3d v_axis = Eigen::Vector3d::UnitY();   // image up
  double pixel_size_m = 0.0;
  double u0_m = 0.0;  // u of the image's left edge (a multiple of pixel_size_m)
  double v1_m = 0.0;  // v of the image's top edge (a multiple of pixel_size_m)
  int width_px = 0;
  int height_px = 0;
  double near_m = 1.0;           // the image plane lies at n = near_m (in front of the surfaces)
  double depth_range_m = 100.0;  // surfaces from n = near_m down to n = near_m - depth_range_m show

  Eigen::Vector3d n_axis() const { return u_axis.cross(v_axis); }
  // GDAL geotransform in plane coordinates: {u0, size, 0, v1, 0, -size}.
  std::array<double, 6> GeoTransform() const;
  // The renderer's view of the pixel window [col, col + w) x [row, row + h).
  OrthographicView TileView(int col, int row, int w, int h) const;
  OrthographicView View() const { return TileView(0, 0, width_px, height_px); }
  // Proxy-frame point on the plane n = 0 at pixel position (col, row) (pixel centres at +0.5).
  Eigen::Vector3d PlanePoint(double col, double row) const;
};

// Plane-coordinate window [u0, u1] x [v0, v1] snapped outward to whole pixels.
struct PlaneExtent {
  double u0 = 0, v0 = 0, u1 = 0, v1 = 0;
};

// The DOM grid: u, v = CRS easting/northing (proxy x, y + offset). `extent` (CRS-free proxy x0, y0,
// x1, y1) defaults to the mesh's XY bounds. Throws nook::InputError for an empty extent.
OrthoGrid MakeDomGrid(const Mesh& mesh, const Eigen::Vector3d& offset_m, double pixel_size_m,
                      const std::optional<PlaneExtent>& extent_proxy = std::nullopt);

// The elevation of the whole model looking toward `azimuth_deg`; the plane passes through the
// front-most vertex. `extent` is in plane coordinates (u from the model's left end, v = height).
OrthoGrid MakeFacadeGrid(const Mesh& mesh, const Eigen::Vector3d& offset_m, double azimuth_deg,
                         double pixel_size_m, const std::optional<PlaneExtent>& extent = std::nullopt);

// A dominant vertical plane of the mesh: outward unit normal (horizontal), a point on it, and
// the u/v extent of its own triangles.
struct FacadePlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();  // outward, horizontal
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();  // on the plane (proxy frame)
  double facing_deg = 0.0;                            // azimuth of the normal, clockwise from north
  double area_m2 = 0.0;                               // of the triangles assigned to it
  int triangles = 0;
  double u_min_m = 0, u_max_m = 0;                    // u_axis . p over its triangles, u_axis = Z x normal
  double z_min_m = 0, z_max_m = 0;                    // proxy frame heights
  double protrusion_m = 0;  // how far merged parallel parts (bays, reveals) stand in front of it
};

struct FacadeDetectionOptions {
  double max_tilt_deg = 15.0;      // triangles whose normal is within this of horizontal count
  double azimuth_window_deg = 12.0;  // half-width of an azimuth cluster
  double offset_window_m = 0.5;    // half-width of a plane cluster along the normal
  double merge_distance_m = 1.5;   // parallel planes this close whose u ranges overlap are one facade
  double min_area_m2 = 4.0;        // smaller planes are dropped
  double min_area_ratio = 0.05;    // ... and planes below this share of the largest one
  int max_planes = 12;
};

// Clusters near-vertical triangles by normal azimuth (area-weighted histogram, greedy peaks), then
// by offset along the cluster normal, and merges parallel planes of one facade (recessed windows,
// bays: within merge_distance_m, u ranges overlapping by half); returns the planes largest first.
std::vector<FacadePlane> DetectFacadePlanes(const Mesh& mesh, const FacadeDetectionOptions& options = {});

// The grid of one facade plane: origin at its left end (u = 0) at proxy z = -offset_m.z, the image
// plane `margin_m` in front of its front-most merged part, surfaces up to `depth_m` behind it visible.
OrthoGrid MakeFacadePlaneGrid(const FacadePlane& plane, const Eigen::Vector3d& offset_m, double pixel_size_m,
                              double margin_m, double depth_m);

}  // namespace nook
