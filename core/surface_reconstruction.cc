// CGAL is used here only: its headers cost most of this file's compile time (see the report of
// issue #17), so no other file includes them.
#include "core/surface_reconstruction.h"

// jet fitting and the Poisson solver need Eigen, which nook already uses; CGAL::Eigen3_support
// would define this, nook_core links plain CGAL::CGAL.
#ifndef CGAL_EIGEN3_ENABLED
#define CGAL_EIGEN3_ENABLED
#endif

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Advancing_front_surface_reconstruction.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Implicit_surface_3.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Poisson_reconstruction_function.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Random.h>
#include <CGAL/Robust_circumcenter_traits_3.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_default_criteria_3.h>
#include <CGAL/Surface_mesh_default_triangulation_3.h>
#include <CGAL/Surface_mesh_complex_2_in_triangulation_3.h>
#include <CGAL/IO/facets_in_complex_2_to_triangle_mesh.h>
#include <CGAL/alpha_wrap_3.h>
#include <CGAL/compute_average_spacing.h>
#include <CGAL/jet_estimate_normals.h>
#include <CGAL/make_surface_mesh.h>
#include <CGAL/mst_orient_normals.h>
#include <CGAL/pca_estimate_normals.h>
#include <CGAL/property_map.h>

#include <algorithm>
#include <array>
#include <boost/iterator/counting_iterator.hpp>
#include <boost/iterator/transform_iterator.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <sstream>
#include <tuple>
#include <unordered_map>

#include "core/error.h"
#include "core/scene_import.h"
#include "core/union_find.h"

namespace nook {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Vector = Kernel::Vector_3;
using Triangle = Kernel::Triangle_3;

// Alpha wrap: the offset as a fraction of alpha; alpha at least this many average spacings.
constexpr double kWrapOffsetRatio = 0.1;
constexpr double kWrapSpacingRatio = 3.0;
// Poisson, relative to the spacing h: Delaunay-ball radius of the output triangles, their
// distance to the implicit surface, smallest angle; triangles farther than kPoissonTrimRatio x h
// from every thinned point are dropped.
constexpr double kPoissonTriangleRadius = 2.0;
constexpr double kPoissonChordalError = 0.375;
constexpr double kPoissonMinAngleDeg = 20.0;
constexpr double kPoissonTrimRatio = 2.0;
// Advancing front: the longest edge accepted, relative to h.
constexpr double kFrontMaxEdgeRatio = 4.0;
// Neighbours for the average spacing of the thinned points.
constexpr int kSpacingNeighbours = 6;

// A triangulation vertex or cell base with a creation stamp. CGAL orders and hashes handles of
// stamped elements by the stamp, of others by memory address, which varies from run to run (its
// element blocks are mmap'd): the advancing front and the surface mesher take their ties, and so
// their results, from that order. Alpha wrap stamps its own.
template <typename Base>
class Stamped : public Base {
 public:
  using Base::Base;
  template <typename Tds>
  struct Rebind_TDS {
    using Other = Stamped<typename Base::template Rebind_TDS<Tds>::Other>;
  };
  using Has_timestamp = CGAL::Tag_true;
  std::size_t time_stamp() const { return time_stamp_; }
  void set_time_stamp(std::size_t stamp) { time_stamp_ = stamp; }

 private:
  std::size_t time_stamp_ = std::size_t(-1);
};

// Points and triangles in the reconstruction's local frame (the cloud's box centre).
struct Soup {
  std::vector<Point> points;
  std::vector<std::array<std::size_t, 3>> triangles;
};

std::string SourceName(const std::string& source) { return source.empty() ? "point cloud" : source; }

std::string Format(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// A cloud the algorithms can take: enough points, all finite, attribute arrays matching.
void CheckCloud(const PointCloud& cloud, const std::string& source) {
  NOOK_CHECK(cloud.normals.empty() || cloud.normals.size() == cloud.positions.size()) << cloud.normals.size();
  NOOK_CHECK(cloud.colors.empty() || cloud.colors.size() == cloud.positions.size()) << cloud.colors.size();
  if (cloud.NumPoints() < kMinReconstructionPoints) {
    throw InputError(SourceName(source) + ": " + std::to_string(cloud.NumPoints()) + " points; a surface needs at least " +
                     std::to_string(kMinReconstructionPoints));
  }
  const auto text = [](const Eigen::Vector3d& v) { return "(" + Format(v.x()) + ", " + Format(v.y()) + ", " + Format(v.z()) + ")"; };
  for (int i = 0; i < cloud.NumPoints(); ++i) {
    const Eigen::Vector3d p = cloud.Point(i);
    if (!p.allFinite()) throw InputError(SourceName(source) + ": point " + std::to_string(i) + " = " + text(p) + " is not finite");
    if (!cloud.HasNormals()) continue;
    const Eigen::Vector3d n = cloud.normals[i].cast<double>();
    if (!n.allFinite() || n.squaredNorm() < 1e-12) {
      throw InputError(SourceName(source) + ": normal " + std::to_string(i) + " = " + text(n) + " is zero or not finite");
    }
  }
}

// Centre of the positions' bounding box (relative to cloud.origin_m): the local frame's origin.
Eigen::Vector3d BoxCentre(const std::vector<Eigen::Vector3f>& positions) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const Eigen::Vector3f& p : positions) {
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  return (lo + hi) / 2;
}

std::vector<Point> LocalPoints(const PointCloud& cloud, const Eigen::Vector3d& centre) {
  std::vector<Point> points;
  points.reserve(cloud.positions.size());
  for (const Eigen::Vector3f& p : cloud.positions) {
    const Eigen::Vector3d q = p.cast<double>() - centre;
    points.emplace_back(q.x(), q.y(), q.z());
  }
  return points;
}

// ---------------------------------------------------------------------------------------------
// Normals

// Point, normal, index in the cloud: the orientation passes reorder the points.
using OrientedPoint = std::tuple<Point, Vector, int>;
using PointMap = CGAL::Nth_of_tuple_property_map<0, OrientedPoint>;
using NormalMap = CGAL::Nth_of_tuple_property_map<1, OrientedPoint>;

void CheckNormalOptions(const NormalOptions& options) {
  if (options.neighbours < 6 || options.neighbours > 100) {
    throw InputError("proxy.reconstruction.normal_neighbours: " + std::to_string(options.neighbours) +
                     " must be in [6, 100]");
  }
  NOOK_CHECK(options.max_orientation_passes >= 1) << options.max_orientation_passes;
}

void FitNormals(const NormalOptions& options, std::vector<OrientedPoint>* points) {
  const auto parameters = CGAL::parameters::point_map(PointMap()).normal_map(NormalMap());
  if (options.method == NormalEstimation::kJet) {
    CGAL::jet_estimate_normals<CGAL::Sequential_tag>(*points, options.neighbours, parameters);
  } else {
    CGAL::pca_estimate_normals<CGAL::Sequential_tag>(*points, options.neighbours, parameters);
  }
}

// The orientation passes of EstimateNormals (see the header). Returns the oriented points in
// input order; *report gets the passes and the points left.
std::vector<OrientedPoint> OrientNormals(const NormalOptions& options, std::vector<OrientedPoint> rest,
                                         NormalReport* report) {
  const auto parameters = CGAL::parameters::point_map(PointMap()).normal_map(NormalMap());
  std::vector<OrientedPoint> oriented;
  oriented.reserve(rest.size());
  while (!rest.empty() && report->orientation_passes < options.max_orientation_passes) {
    // mst_orient_normals seeds the tree at the highest point, normal turned to +Z, and moves the
    // points it reached to the front (stably).
    const auto first_unoriented = CGAL::mst_orient_normals(rest, options.neighbours, parameters);
    ++report->orientation_passes;
    oriented.insert(oriented.end(), rest.begin(), first_unoriented);
    rest.erase(rest.begin(), first_unoriented);
  }
  report->dropped_unoriented = static_cast<int>(rest.size());
  std::sort(oriented.begin(), oriented.end(),
            [](const OrientedPoint& a, const OrientedPoint& b) { return std::get<2>(a) < std::get<2>(b); });
  return oriented;
}

// Normals for `points` (local frame), in their order; indices of the points kept.
std::vector<OrientedPoint> EstimateOrientedNormals(const std::vector<Point>& points, const NormalOptions& options,
                                                   NormalReport* report) {
  std::vector<OrientedPoint> with_normals;
  with_normals.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) with_normals.emplace_back(points[i], Vector(0, 0, 1), static_cast<int>(i));
  FitNormals(options, &with_normals);
  std::vector<OrientedPoint> oriented = OrientNormals(options, std::move(with_normals), report);
  report->estimated = static_cast<int>(oriented.size());
  return oriented;
}

// ---------------------------------------------------------------------------------------------
// Thinning and the point bound

struct VoxelKey {
  std::int64_t x, y, z;
  bool operator==(const VoxelKey& other) const { return x == other.x && y == other.y && z == other.z; }
};
struct VoxelHash {
  std::size_t operator()(const VoxelKey& key) const {
    std::uint64_t h = static_cast<std::uint64_t>(key.x) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint64_t>(key.y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(key.z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

// Indices of the first point in each occupied voxel of side `resolution_m`, in input order.
// Refuses a resolution whose voxels exceed kMaxReconstructionPoints, before holding more.
std::vector<int> ThinToVoxels(const std::vector<Point>& points, double resolution_m, const std::string& source) {
  // The grid starts at the points' lowest corner.
  double lo[3] = {INFINITY, INFINITY, INFINITY};
  for (const Point& p : points) {
    for (int axis = 0; axis < 3; ++axis) lo[axis] = std::min(lo[axis], p[axis]);
  }
  std::unordered_map<VoxelKey, int, VoxelHash> first_in_voxel;
  std::vector<int> kept;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point& p = points[i];
    // Extent <= 4e8 m and resolution >= kMinReconstructionResolutionM: the indices fit int64.
    const VoxelKey key{static_cast<std::int64_t>(std::floor((p.x() - lo[0]) / resolution_m)),
                       static_cast<std::int64_t>(std::floor((p.y() - lo[1]) / resolution_m)),
                       static_cast<std::int64_t>(std::floor((p.z() - lo[2]) / resolution_m))};
    if (!first_in_voxel.emplace(key, static_cast<int>(i)).second) continue;
    kept.push_back(static_cast<int>(i));
    if (kept.size() > static_cast<std::size_t>(kMaxReconstructionPoints)) {
      throw InputError(SourceName(source) + ": proxy.reconstruction.resolution_m = " + Format(resolution_m) +
                       " m: the cloud occupies more than " + std::to_string(kMaxReconstructionPoints) +
                       " voxels of that side (the most a reconstruction takes, kMaxReconstructionPoints; " +
                       std::to_string(i + 1) + " of its " + std::to_string(points.size()) +
                       " points read); choose a coarser resolution");
    }
  }
  return kept;
}

// ---------------------------------------------------------------------------------------------
// Nearest thinned point (trimming Poisson, choosing front sides)

class NearestPoint {
 public:
  explicit NearestPoint(const std::vector<Point>& points)
      : map_(points.data()),
        tree_(boost::counting_iterator<std::size_t>(0), boost::counting_iterator<std::size_t>(points.size()),
              Search::Splitter(), Traits(map_)) {
    tree_.build();
  }
  // Index of the nearest point and the squared distance to it.
  std::pair<std::size_t, double> operator()(const Point& query) const {
    Search search(tree_, query, 1, 0, true, Search::Distance(map_));
    return {search.begin()->first, search.begin()->second};
  }

 private:
  using Map = CGAL::Pointer_property_map<Point>::const_type;
  using Traits = CGAL::Search_traits_adapter<std::size_t, Map, CGAL::Search_traits_3<Kernel>>;
  using Search = CGAL::Orthogonal_k_neighbor_search<Traits>;
  Map map_;
  Search::Tree tree_;
};

Vector TriangleCross(const Soup& soup, const std::array<std::size_t, 3>& t) {
  return CGAL::cross_product(soup.points[t[1]] - soup.points[t[0]], soup.points[t[2]] - soup.points[t[0]]);
}
Point TriangleCentroid(const Soup& soup, const std::array<std::size_t, 3>& t) {
  return CGAL::centroid(soup.points[t[0]], soup.points[t[1]], soup.points[t[2]]);
}

// Winds each connected part consistently (CGAL orient_polygon_soup, which may split vertices
// where the part is not manifold), then turns a part round when, weighted by area, its faces
// point against the normals of the nearest data points.
void FrontTowardsNormals(const std::vector<OrientedPoint>& data, Soup* soup) {
  if (soup->triangles.empty()) return;
  CGAL::Polygon_mesh_processing::orient_polygon_soup(soup->points, soup->triangles);
  std::vector<Point> data_points;
  data_points.reserve(data.size());
  for (const OrientedPoint& p : data) data_points.push_back(std::get<0>(p));
  const NearestPoint nearest(data_points);

  UnionFind parts(static_cast<int>(soup->points.size()));
  for (const auto& t : soup->triangles) {
    parts.Unite(static_cast<int>(t[0]), static_cast<int>(t[1]));
    parts.Unite(static_cast<int>(t[0]), static_cast<int>(t[2]));
  }
  std::vector<double> vote(soup->points.size(), 0.0);
  for (const auto& t : soup->triangles) {
    const Vector& normal = std::get<1>(data[nearest(TriangleCentroid(*soup, t)).first]);
    vote[parts.Find(static_cast<int>(t[0]))] += TriangleCross(*soup, t) * normal;  // 2 x area x cos
  }
  for (auto& t : soup->triangles) {
    if (vote[parts.Find(static_cast<int>(t[0]))] < 0) std::swap(t[1], t[2]);
  }
}

// Drops the points no triangle uses and triangles with a repeated corner, keeping the order.
void Compact(Soup* soup) {
  std::vector<std::size_t> new_index(soup->points.size(), SIZE_MAX);
  std::vector<std::array<std::size_t, 3>> triangles;
  triangles.reserve(soup->triangles.size());
  for (const auto& t : soup->triangles) {
    if (t[0] != t[1] && t[1] != t[2] && t[2] != t[0]) triangles.push_back(t);
  }
  for (const auto& t : triangles) {
    for (std::size_t corner : t) new_index[corner] = 0;
  }
  std::vector<Point> points;
  for (std::size_t i = 0; i < soup->points.size(); ++i) {
    if (new_index[i] == SIZE_MAX) continue;
    new_index[i] = points.size();
    points.push_back(soup->points[i]);
  }
  for (auto& t : triangles) {
    for (std::size_t& corner : t) corner = new_index[corner];
  }
  soup->points = std::move(points);
  soup->triangles = std::move(triangles);
}

// Vertices sorted by their coordinates, each triangle started at its smallest vertex (winding
// kept), triangles sorted: the CGAL meshers emit the same surface in an order that follows
// memory addresses, which differ from run to run.
void Canonicalise(Soup* soup) {
  std::vector<std::size_t> order(soup->points.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const Point& p = soup->points[a];
    const Point& q = soup->points[b];
    return std::make_tuple(p.x(), p.y(), p.z()) < std::make_tuple(q.x(), q.y(), q.z());
  });
  std::vector<std::size_t> new_index(order.size());
  std::vector<Point> points(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    new_index[order[i]] = i;
    points[i] = soup->points[order[i]];
  }
  for (auto& t : soup->triangles) {
    for (std::size_t& corner : t) corner = new_index[corner];
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  }
  std::sort(soup->triangles.begin(), soup->triangles.end());
  soup->points = std::move(points);
}

Soup SoupOf(const CGAL::Surface_mesh<Point>& mesh) {
  using Mesh3 = CGAL::Surface_mesh<Point>;
  Soup soup;
  std::vector<std::size_t> index(mesh.number_of_vertices() + mesh.number_of_removed_vertices(), 0);
  for (Mesh3::Vertex_index v : mesh.vertices()) {
    index[v] = soup.points.size();
    soup.points.push_back(mesh.point(v));
  }
  for (Mesh3::Face_index f : mesh.faces()) {
    std::array<std::size_t, 3> t{};
    int corner = 0;
    for (Mesh3::Vertex_index v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      if (corner < 3) t[corner] = index[v];
      ++corner;
    }
    NOOK_CHECK(corner == 3) << "a face of " << corner << " corners";
    soup.triangles.push_back(t);
  }
  return soup;
}

// ---------------------------------------------------------------------------------------------
// The three methods

// alpha: the resolution, or kWrapSpacingRatio x the points' average spacing where they are
// sparser, so the ball does not slip between them into a closed object (20,000 random points on
// a 2 m sphere, average spacing 0.047 m: alpha 0.1 m wraps the inside too, 0.12 m does not).
double WrapAlpha(const std::vector<Point>& points, double resolution_m) {
  const double spacing = CGAL::compute_average_spacing<CGAL::Sequential_tag>(points, kSpacingNeighbours);
  return std::max(resolution_m, kWrapSpacingRatio * spacing);
}

Soup AlphaWrap(const std::vector<Point>& points, double alpha_m) {
  CGAL::Surface_mesh<Point> wrap;
  CGAL::alpha_wrap_3(points, alpha_m, kWrapOffsetRatio * alpha_m, wrap);
  return SoupOf(wrap);
}

// The Poisson implicit function of the points, meshed by CGAL's surface mesher (as CGAL's
// poisson_surface_reconstruction_delaunay does, with a fixed seed for the mesher's initial points).
Soup Poisson(const std::vector<OrientedPoint>& points, double spacing_m, const std::string& source) {
  using Function = CGAL::Poisson_reconstruction_function<Kernel>;
  // CGAL's Surface_mesh_default_triangulation_3, stamped.
  using MesherKernel = CGAL::Robust_circumcenter_traits_3<Kernel>;
  using Triangulation = CGAL::Delaunay_triangulation_3<
      MesherKernel,
      CGAL::Triangulation_data_structure_3<
          Stamped<CGAL::Surface_mesh_vertex_base_3<MesherKernel>>,
          Stamped<CGAL::Delaunay_triangulation_cell_base_with_circumcenter_3<
              MesherKernel, CGAL::Surface_mesh_cell_base_3<MesherKernel>>>>>;
  using Complex = CGAL::Surface_mesh_complex_2_in_triangulation_3<Triangulation>;
  using Surface = CGAL::Implicit_surface_3<Kernel, Function>;

  Function function(points.begin(), points.end(), PointMap(), NormalMap());
  if (!function.compute_implicit_function()) {
    throw InputError(SourceName(source) + ": the Poisson solver did not converge (proxy.reconstruction.method poisson)");
  }
  const Point inner = function.get_inner_point();
  const Kernel::Sphere_3 bounds = function.bounding_sphere();
  const double sphere_radius = 5.0 * std::sqrt(bounds.squared_radius());
  const double dichotomy_error = kPoissonChordalError * spacing_m / 1000.0;
  const Surface surface(function, Kernel::Sphere_3(inner, sphere_radius * sphere_radius), dichotomy_error / sphere_radius);
  const CGAL::Surface_mesh_default_criteria_3<Triangulation> criteria(
      kPoissonMinAngleDeg, kPoissonTriangleRadius * spacing_m, kPoissonChordalError * spacing_m);
  Triangulation triangulation;
  Complex complex(triangulation);
  CGAL::get_default_random() = CGAL::Random(0);  // the mesher's initial points
  CGAL::make_surface_mesh(complex, surface, criteria, CGAL::Non_manifold_tag());
  CGAL::Surface_mesh<Point> mesh;
  if (triangulation.number_of_vertices() > 0) CGAL::facets_in_complex_2_to_triangle_mesh(complex, mesh);
  return SoupOf(mesh);
}

// Drops the triangles whose centroid is farther than max_distance_m from every data point.
int TrimFarFromData(const std::vector<OrientedPoint>& data, double max_distance_m, Soup* soup) {
  std::vector<Point> data_points;
  data_points.reserve(data.size());
  for (const OrientedPoint& p : data) data_points.push_back(std::get<0>(p));
  const NearestPoint nearest(data_points);
  const std::size_t before = soup->triangles.size();
  std::erase_if(soup->triangles, [&](const std::array<std::size_t, 3>& t) {
    return nearest(TriangleCentroid(*soup, t)).second > max_distance_m * max_distance_m;
  });
  return static_cast<int>(before - soup->triangles.size());
}

// The advancing front's candidate order (CGAL's default: the smallest Delaunay ball first), with
// facets having an edge longer than max_edge_m refused.
struct ShortEdgesFirst {
  double max_edge_m = 0;
  template <typename Front, typename CellHandle>
  double operator()(const Front& front, CellHandle& cell, const int& index) const {
    for (int i = 1; i <= 3; ++i) {
      const Point& a = cell->vertex((index + i) % 4)->point();
      const Point& b = cell->vertex((index + i % 3 + 1) % 4)->point();
      if (CGAL::squared_distance(a, b) > max_edge_m * max_edge_m) return front.infinity();
    }
    return front.smallest_radius_delaunay_sphere(cell, index);
  }
};

Soup AdvancingFront(const std::vector<OrientedPoint>& points, double spacing_m) {
  Soup soup;
  soup.points.reserve(points.size());
  for (const OrientedPoint& p : points) soup.points.push_back(std::get<0>(p));
  // CGAL's advancing_front_surface_reconstruction, on a stamped triangulation.
  using Triangulation = CGAL::Delaunay_triangulation_3<
      Kernel, CGAL::Triangulation_data_structure_3<
                  Stamped<CGAL::Advancing_front_surface_reconstruction_vertex_base_3<Kernel>>,
                  Stamped<CGAL::Advancing_front_surface_reconstruction_cell_base_3<Kernel>>>>;
  using Front = CGAL::Advancing_front_surface_reconstruction<Triangulation, ShortEdgesFirst>;
  // Vertex ids: the points' indices.
  Triangulation triangulation(boost::make_transform_iterator(soup.points.begin(), CGAL::AFSR::Auto_count<Point>()),
                              boost::make_transform_iterator(soup.points.end(), CGAL::AFSR::Auto_count<Point>()));
  Front front(triangulation, ShortEdgesFirst{kFrontMaxEdgeRatio * spacing_m});
  front.run();
  std::vector<std::array<std::size_t, 3>> triangles;
  CGAL::write_triple_indices(std::back_inserter(triangles), front);
  // A planar input gets a helper vertex above the plane, numbered past the points: not ours.
  for (const auto& t : triangles) {
    if (t[0] < soup.points.size() && t[1] < soup.points.size() && t[2] < soup.points.size()) soup.triangles.push_back(t);
  }
  return soup;
}

// ---------------------------------------------------------------------------------------------
// Distances

DistanceSummary Distances(const std::vector<Point>& points, const std::vector<Triangle>& triangles) {
  DistanceSummary summary;
  if (points.empty() || triangles.empty()) return summary;
  using Primitive = CGAL::AABB_triangle_primitive<Kernel, std::vector<Triangle>::const_iterator>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
  Tree tree(triangles.begin(), triangles.end());
  tree.accelerate_distance_queries();
  const std::size_t stride = (points.size() + kMaxDistancePoints - 1) / kMaxDistancePoints;
  std::vector<double> distances;
  distances.reserve(points.size() / stride + 1);
  double sum = 0;
  for (std::size_t i = 0; i < points.size(); i += stride) {
    distances.push_back(std::sqrt(tree.squared_distance(points[i])));
    sum += distances.back();
  }
  summary.points = static_cast<int>(distances.size());
  summary.mean_m = sum / distances.size();
  summary.max_m = *std::max_element(distances.begin(), distances.end());
  const std::size_t p95 = static_cast<std::size_t>(std::floor(0.95 * (distances.size() - 1)));
  std::nth_element(distances.begin(), distances.begin() + p95, distances.end());
  summary.p95_m = distances[p95];
  return summary;
}

std::vector<Triangle> Triangles(const Soup& soup) {
  std::vector<Triangle> triangles;
  triangles.reserve(soup.triangles.size());
  for (const auto& t : soup.triangles) triangles.emplace_back(soup.points[t[0]], soup.points[t[1]], soup.points[t[2]]);
  // Degenerate triangles break the AABB tree's distance queries.
  std::erase_if(triangles, [](const Triangle& t) { return t.is_degenerate(); });
  return triangles;
}

// ---------------------------------------------------------------------------------------------

// Whether every point lies on one line (or is one point), to within 1e-6 of the cloud's extent:
// no surface, and neither the normal fits nor the advancing front take it.
bool Collinear(const std::vector<Point>& points) {
  const Point& a = points.front();
  std::size_t farthest = 0;
  for (std::size_t i = 1; i < points.size(); ++i) {
    if (CGAL::squared_distance(a, points[i]) > CGAL::squared_distance(a, points[farthest])) farthest = i;
  }
  const Vector axis = points[farthest] - a;
  const double length2 = axis.squared_length();
  if (length2 == 0) return true;
  for (const Point& p : points) {
    // |axis x (p - a)| / |axis| is p's distance from the line.
    if (CGAL::cross_product(axis, p - a).squared_length() > 1e-12 * length2 * length2) return false;
  }
  return true;
}

void CheckResolution(const ReconstructionOptions& options) {
  if (!std::isfinite(options.resolution_m) || options.resolution_m < kMinReconstructionResolutionM) {
    throw InputError(SourceName(options.source) + ": proxy.reconstruction.resolution_m = " + Format(options.resolution_m) +
                     " must be a length of at least " + Format(kMinReconstructionResolutionM) + " m");
  }
}

// The thinned points with normals: the cloud's own, else estimated on them (*report).
std::vector<OrientedPoint> ThinnedWithNormals(const PointCloud& cloud, const std::vector<Point>& local,
                                              const std::vector<int>& thinned, const NormalOptions& options,
                                              NormalReport* report) {
  std::vector<Point> points;
  points.reserve(thinned.size());
  for (int i : thinned) points.push_back(local[i]);
  if (!cloud.HasNormals()) return EstimateOrientedNormals(points, options, report);
  std::vector<OrientedPoint> with_normals;
  with_normals.reserve(thinned.size());
  for (std::size_t i = 0; i < thinned.size(); ++i) {
    const Eigen::Vector3d n = cloud.normals[thinned[i]].cast<double>().normalized();
    with_normals.emplace_back(points[i], Vector(n.x(), n.y(), n.z()), static_cast<int>(i));
  }
  return with_normals;
}

// Spacing h of the methods that thin: the resolution, or the thinned points' average spacing
// where the data is sparser (finer triangles than the data would only multiply them).
double Spacing(const std::vector<OrientedPoint>& points, double resolution_m) {
  const double average = CGAL::compute_average_spacing<CGAL::Sequential_tag>(
      points, kSpacingNeighbours, CGAL::parameters::point_map(PointMap()));
  return std::max(resolution_m, average);
}

Mesh MeshOf(const Soup& soup, const Eigen::Vector3d& local_origin_m) {
  Mesh mesh;
  mesh.materials.push_back(Material{"reconstructed", Eigen::Vector3f(0.6f, 0.6f, 0.6f), "", "", false});
  mesh.groups.push_back("reconstructed");
  mesh.triangles.reserve(soup.triangles.size());
  for (const auto& t : soup.triangles) {
    mesh.triangles.emplace_back(static_cast<int>(t[0]), static_cast<int>(t[1]), static_cast<int>(t[2]));
  }
  mesh.triangle_material.assign(mesh.triangles.size(), 0);
  mesh.triangle_group.assign(mesh.triangles.size(), 0);
  std::vector<Eigen::Vector3d> positions;
  positions.reserve(soup.points.size());
  for (const Point& p : soup.points) positions.push_back(local_origin_m + Eigen::Vector3d(p.x(), p.y(), p.z()));
  PlaceVertices(positions, /*orient_outward=*/false, "reconstructed", &mesh);
  return mesh;
}

}  // namespace

NormalReport EstimateNormals(PointCloud* cloud, const NormalOptions& options) {
  NormalReport report;
  if (cloud->HasNormals()) return report;
  CheckNormalOptions(options);
  CheckCloud(*cloud, "");
  const std::vector<Point> local = LocalPoints(*cloud, BoxCentre(cloud->positions));
  const std::vector<OrientedPoint> oriented = EstimateOrientedNormals(local, options, &report);
  PointCloud kept;
  kept.origin_m = cloud->origin_m;
  kept.positions.reserve(oriented.size());
  kept.normals.reserve(oriented.size());
  for (const OrientedPoint& p : oriented) {
    const int i = std::get<2>(p);
    const Vector n = std::get<1>(p) / std::sqrt(std::get<1>(p).squared_length());
    kept.positions.push_back(cloud->positions[i]);
    kept.normals.emplace_back(n.x(), n.y(), n.z());
    if (!cloud->colors.empty()) kept.colors.push_back(cloud->colors[i]);
  }
  *cloud = std::move(kept);
  return report;
}

const char* ReconstructionMethodName(ReconstructionMethod method) {
  switch (method) {
    case ReconstructionMethod::kAlphaWrap: return "alpha_wrap";
    case ReconstructionMethod::kPoisson: return "poisson";
    case ReconstructionMethod::kAdvancingFront: return "advancing_front";
  }
  return "?";
}

std::optional<ReconstructionMethod> ReconstructionMethodFromName(const std::string& name) {
  for (ReconstructionMethod method :
       {ReconstructionMethod::kAlphaWrap, ReconstructionMethod::kPoisson, ReconstructionMethod::kAdvancingFront}) {
    if (name == ReconstructionMethodName(method)) return method;
  }
  return std::nullopt;
}

std::string ReconstructionReport::BriefReport() const {
  std::ostringstream out;
  out << ReconstructionMethodName(method) << " at " << resolution_m << " m";
  if (working_length_m > resolution_m) out << " (" << working_length_m << " m: the points are sparser)";
  out << ": " << points_in << " points";
  if (method != ReconstructionMethod::kAlphaWrap) out << " -> " << points_thinned << " thinned";
  if (normals.estimated > 0 || normals.dropped_unoriented > 0) {
    out << " (" << normals.estimated << " normals estimated, " << normals.dropped_unoriented << " dropped)";
  }
  out << " -> " << triangles << " triangles";
  if (method == ReconstructionMethod::kPoisson) out << " (" << triangles_trimmed << " trimmed)";
  out << "; point-to-surface mean " << distance.mean_m << " m, p95 " << distance.p95_m << " m, max " << distance.max_m
      << " m; " << std::round(seconds * 10) / 10 << " s";
  return out.str();
}

Mesh ReconstructSurface(const PointCloud& cloud, const ReconstructionOptions& options, ReconstructionReport* report) {
  const auto start = std::chrono::steady_clock::now();
  ReconstructionReport local_report;
  ReconstructionReport& r = report != nullptr ? *report : local_report;
  r = ReconstructionReport{};
  r.method = options.method;
  r.resolution_m = options.resolution_m;
  CheckResolution(options);
  CheckCloud(cloud, options.source);
  if (options.method != ReconstructionMethod::kAlphaWrap && !cloud.HasNormals()) CheckNormalOptions(options.normals);
  r.points_in = cloud.NumPoints();

  const Eigen::Vector3d centre = BoxCentre(cloud.positions);
  const std::vector<Point> local = LocalPoints(cloud, centre);
  if (Collinear(local)) throw InputError(SourceName(options.source) + ": the points lie on a line; they describe no surface");
  const std::vector<int> thinned = ThinToVoxels(local, options.resolution_m, options.source);
  r.points_thinned = options.method == ReconstructionMethod::kAlphaWrap ? r.points_in : static_cast<int>(thinned.size());
  if (static_cast<int>(thinned.size()) < kMinReconstructionPoints) {
    throw InputError(SourceName(options.source) + ": proxy.reconstruction.resolution_m = " + Format(options.resolution_m) +
                     " m leaves " + std::to_string(thinned.size()) + " points of " + std::to_string(r.points_in) +
                     " (one a voxel); a surface needs at least " + std::to_string(kMinReconstructionPoints));
  }

  Soup soup;
  if (options.method == ReconstructionMethod::kAlphaWrap) {
    r.working_length_m = WrapAlpha(local, options.resolution_m);
    soup = AlphaWrap(local, r.working_length_m);
  } else {
    const std::vector<OrientedPoint> points = ThinnedWithNormals(cloud, local, thinned, options.normals, &r.normals);
    if (static_cast<int>(points.size()) < kMinReconstructionPoints) {
      throw InputError(SourceName(options.source) + ": only " + std::to_string(points.size()) +
                       " points could be given oriented normals; a surface needs at least " +
                       std::to_string(kMinReconstructionPoints));
    }
    const double spacing_m = r.working_length_m = Spacing(points, options.resolution_m);
    if (options.method == ReconstructionMethod::kPoisson) {
      soup = Poisson(points, spacing_m, options.source);
      r.triangles_trimmed = TrimFarFromData(points, kPoissonTrimRatio * spacing_m, &soup);
    } else {
      soup = AdvancingFront(points, spacing_m);
    }
    FrontTowardsNormals(points, &soup);
  }
  Compact(&soup);
  Canonicalise(&soup);
  if (soup.triangles.empty()) {
    throw InputError(SourceName(options.source) + ": " + ReconstructionMethodName(options.method) + " at " +
                     Format(options.resolution_m) + " m yields no triangle (are the points on a line or a point?)");
  }
  r.triangles = static_cast<int>(soup.triangles.size());
  r.distance = Distances(local, Triangles(soup));
  Mesh mesh = MeshOf(soup, cloud.origin_m + centre);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return mesh;
}

DistanceSummary DistanceToSurface(const std::vector<Eigen::Vector3d>& points_m, const Mesh& surface) {
  const auto local = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p - surface.origin_m;
    return Point(q.x(), q.y(), q.z());
  };
  std::vector<Point> points;
  points.reserve(points_m.size());
  for (const Eigen::Vector3d& p : points_m) points.push_back(local(p));
  std::vector<Triangle> triangles;
  triangles.reserve(surface.triangles.size());
  for (const Eigen::Vector3i& t : surface.triangles) {
    const auto corner = [&](int i) {
      const Eigen::Vector3f& p = surface.positions[t[i]];
      return Point(p.x(), p.y(), p.z());
    };
    triangles.emplace_back(corner(0), corner(1), corner(2));
  }
  // Degenerate triangles break the AABB tree's distance queries.
  std::erase_if(triangles, [](const Triangle& t) { return t.is_degenerate(); });
  return Distances(points, triangles);
}

}  // namespace nook
