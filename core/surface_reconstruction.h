// A proxy surface from a point cloud (issue #17): a LAS, PLY or pnts cloud (core/point_cloud.h)
// turned into the triangle mesh the planner works on, with CGAL 5.5 (kept in the .cc).
//
// Frames: the mesh is in the cloud's proxy frame (Z up, metres); its origin_m is the bounding-box
// centre of the result rounded to whole metres (PlaceVertices, core/scene_import.h). It has one
// group "reconstructed", one grey material "reconstructed", no vertex normals, and its faces are
// wound counter-clockwise seen from the front: outside for alpha wrap (CGAL's outward wrap); for
// Poisson and advancing front each connected part is wound consistently (CGAL
// orient_polygon_soup) and faces the side that, weighted by area, the normals of the data points
// nearest its faces point to.
//
// Three methods, each steered by one length, resolution_m, the detail kept:
//   alpha_wrap       CGAL alpha_wrap_3 (Portaneri et al. 2022) of every input point with
//                    alpha = resolution_m and offset = alpha / 10: a closed, 2-manifold, outward
//                    surface without holes, lying `offset` outside the points (noise included:
//                    outside the outermost of the noisy points). Where the points are sparser
//                    than that, alpha = 3 x their average spacing (6 neighbours), so the wrapping
//                    ball cannot slip between them into a closed object and wrap its inside too.
//                    An open surface (terrain, a façade) becomes a thin closed shell around it.
//                    Normals are not used.
//   poisson          CGAL Poisson reconstruction (Kazhdan et al. 2006) of the points thinned to one
//                    a voxel of side resolution_m (the first point in each, in input order), with
//                    spacing h = resolution_m, or the thinned points' average spacing (6
//                    neighbours) where that is larger: triangles of Delaunay-ball radius at most
//                    2 h, at most 0.375 h from the implicit surface. Needs oriented normals:
//                    estimated (EstimateNormals) when the cloud has none. The implicit surface
//                    closes over every hole; triangles whose centroid lies farther than 2 h from
//                    every thinned point are dropped, so the result stays where the data is
//                    (at 3 h the curl at the open edges of the Helsinki tile kept its
//                    result-to-source p95 at 2.3 % of the diagonal, at 2 h 1.3 %). CGAL's mesher
//                    runs with Non_manifold_tag: the manifold repair of Manifold_with_boundary_tag
//                    refined without end at a pinch of that tile's implicit surface.
//   advancing_front  CGAL advancing-front reconstruction (Cohen-Steiner & Da, 2004) of the thinned
//                    points (h as for Poisson): interpolates them, open where the data is open; a
//                    triangle with an edge longer than 4 h is refused, so holes wider than about
//                    that stay open. Normals (estimated when missing) only choose the front sides.
//
// Determinism: everything runs sequentially; CGAL's (thread-local) default random generator, which
// its surface mesher draws initial points from, is reseeded with 0 before the Poisson meshing; the
// triangulations are time-stamped so CGAL orders their handles by creation, not address; and the
// result's vertices are sorted by coordinates and its triangles by vertices. The same cloud (same
// point order) and options then give the same mesh, bit for bit, for alpha wrap and Poisson in
// any process. Advancing front repeats within a process, but CGAL 5.5 orders its equal-priority
// candidates by heap address (a std::set of (priority, pointer)), so another process may pick a
// few other triangles (on 20,000 Demosthenes points: 1 run in 3).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/mesh.h"
#include "core/point_cloud.h"

namespace nook {

// The bound on the points a reconstruction takes after thinning: 2 million points make CGAL's 3D
// Delaunay triangulation ~1 GB and run for minutes. Also the bound on the voxels of side
// resolution_m the cloud occupies for alpha wrap (whose output grows the same way).
constexpr int kMaxReconstructionPoints = 2'000'000;
// resolution_m at least this (0.1 mm, as kMinGsdM): voxel indices stay exact in int64.
constexpr double kMinReconstructionResolutionM = 1e-4;
// Fewer points than this (after thinning) describe no surface.
constexpr int kMinReconstructionPoints = 16;

// How EstimateNormals fits and orients normals.
enum class NormalEstimation {
  kJet,  // CGAL jet_estimate_normals: a degree-2 jet over the k neighbours (smooth, noise-robust)
  kPca,  // CGAL pca_estimate_normals: the plane of the k neighbours (faster, rougher on curves)
};

struct NormalOptions {
  NormalEstimation method = NormalEstimation::kJet;
  // Neighbours for the fit and the orientation graph, in [6, 100]
  // (proxy.reconstruction.normal_neighbours).
  int neighbours = 18;
  // Passes of the orientation below; points still unoriented after them are dropped.
  int max_orientation_passes = 16;
};

struct NormalReport {
  int estimated = 0;           // points given a normal (0 when the cloud had normals)
  int dropped_unoriented = 0;  // points removed because no pass could orient them
  int orientation_passes = 0;  // components oriented (each pass orients one, see below)
};

// Gives the cloud unit normals where it has none (a cloud with normals is left as it is):
// CGAL jet or PCA fit over options.neighbours neighbours, then orientation by CGAL
// mst_orient_normals (Hoppe et al. 1992) along a minimum spanning tree of the neighbour graph.
// Orientation rule: the highest point (largest Z) of the cloud gets the normal pointing up (+Z)
// and the tree carries it to every point connected to it. What the tree does not reach (another
// building, a separate patch) is oriented by the next pass the same way, from its own highest
// point, pointing up: right for buildings and terrain seen from above, and for a closed object
// whose top is its highest point. At most options.max_orientation_passes passes; points left
// (isolated specks) are removed from the cloud (positions, normals, colours together) and
// counted in NormalReport::dropped_unoriented. The order of the kept points is the input order.
// Throws nook::InputError for a cloud of fewer than kMinReconstructionPoints points, a
// non-finite point, or options out of range.
NormalReport EstimateNormals(PointCloud* cloud, const NormalOptions& options = {});

enum class ReconstructionMethod { kAlphaWrap, kPoisson, kAdvancingFront };
// "alpha_wrap", "poisson", "advancing_front" (proxy.reconstruction.method).
const char* ReconstructionMethodName(ReconstructionMethod method);
// The method of that name; std::nullopt for any other name.
std::optional<ReconstructionMethod> ReconstructionMethodFromName(const std::string& name);

struct ReconstructionOptions {
  ReconstructionMethod method = ReconstructionMethod::kAlphaWrap;
  // The detail kept, metres (proxy.reconstruction.resolution_m): see the methods above. Finite,
  // > 0, and coarse enough that the cloud occupies at most kMaxReconstructionPoints voxels of
  // this side.
  double resolution_m = 0.1;
  NormalOptions normals;  // when normals are estimated (Poisson, advancing front)
  // Names the cloud in error messages (its file); "point cloud" when empty.
  std::string source;
};

// One-sided distances from points to a surface.
struct DistanceSummary {
  int points = 0;  // measured
  double mean_m = 0.0, p95_m = 0.0, max_m = 0.0;
};

struct ReconstructionReport {
  ReconstructionMethod method = ReconstructionMethod::kAlphaWrap;
  double resolution_m = 0.0;
  int points_in = 0;
  int points_thinned = 0;           // after voxel thinning (alpha wrap: all input points)
  NormalReport normals;             // estimated == 0 when the cloud's own normals were used or none needed
  int triangles = 0;
  // The length the method worked at: alpha (alpha wrap) or h (Poisson, advancing front); more
  // than resolution_m where the points are sparser.
  double working_length_m = 0.0;
  int triangles_trimmed = 0;        // Poisson: dropped as farther than 2 h from the data
  // From the input points (at most kMaxDistancePoints of them, evenly strided) to the result.
  DistanceSummary distance;
  double seconds = 0.0;             // wall time of ReconstructSurface
  // "poisson at 0.05 m: 40000 points -> 12000 thinned (12000 normals estimated, 3 dropped) ->
  //  23000 triangles (120 trimmed); point-to-surface mean 0.004 m, p95 0.011 m, max 0.05 m; 2.1 s"
  std::string BriefReport() const;
};

// Builds the proxy surface of `cloud` (see the top of this file). `report` may be null.
// Throws nook::InputError starting with options.source: fewer than kMinReconstructionPoints
// points (before or after thinning), a non-finite point ("point 12 = (nan, 0, 1)"),
// proxy.reconstruction.resolution_m not finite and > 0, or so fine that the cloud occupies more
// than kMaxReconstructionPoints voxels of that side (the message gives the count), or when the
// method yields no triangle.
Mesh ReconstructSurface(const PointCloud& cloud, const ReconstructionOptions& options,
                        ReconstructionReport* report = nullptr);

// At most this many points are measured by DistanceToSurface; more are strided evenly.
constexpr int kMaxDistancePoints = 200'000;

// One-sided distance from each point (proxy frame) to the nearest point of the surface's
// triangles (CGAL AABB tree): mean, 95th percentile, maximum. Points beyond kMaxDistancePoints
// are strided (every k-th point). Empty points or a mesh without triangles: all zero.
DistanceSummary DistanceToSurface(const std::vector<Eigen::Vector3d>& points_m, const Mesh& surface);

}  // namespace nook
