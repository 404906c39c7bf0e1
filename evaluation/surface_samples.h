// Surface elements of the proxy for the evaluation: each triangle is split into k x k congruent
// sub-triangles of equal area, and the centroid of each is its sample. Coverage is decided per
// element (a large triangle is as covered as the share of its elements that are), deterministic
// and area-weighted. Also spatial clusters of triangles, so that each view only touches the part of
// the mesh inside its frustum.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "core/mesh.h"

namespace nook::evaluation {

// Largest subdivision per triangle side: at most kMaxSamplesPerSide^2 = 4096 elements per triangle
// (a 4,000 m^2 LoD2 roof triangle gets elements of ~1 m^2; see docs/evaluation.md for the bound).
constexpr int kMaxSamplesPerSide = 64;

// Samples on a triangle of `area_m2` at `samples_per_m2`: the triangle is split into k x k congruent
// sub-triangles (k = ceil(sqrt(area * density)), 1 <= k <= kMaxSamplesPerSide) and each sample is a
// sub-triangle centroid, so k^2 samples of equal area A/k^2 (a degenerate triangle gets k = 1).
int SamplesPerSide(double area_m2, double samples_per_m2);

// Barycentric coordinates (of corners 1 and 2) of sample `index` in [0, k^2) of a k-subdivision:
// the centroids of the "upward" sub-triangles first, row by row, then the "downward" ones.
Eigen::Vector2d SampleBarycentric(int samples_per_side, int index);

// Per-triangle data, precomputed once (proxy frame, double): what the metrics and the exact
// (distorted camera) visibility path read. The pinhole path reads the compact copies below.
struct TriangleFrame {
  Eigen::Vector3d a_m, edge1_m, edge2_m;  // corner 0 and the edges to corners 1, 2
  Eigen::Vector3d normal;                 // unit geometric normal (zero when degenerate)
  Eigen::Vector3d tangent1, tangent2;     // orthonormal basis of the triangle's plane
  Eigen::Vector3d centroid_m;
  double area_m2 = 0.0;
  int samples_per_side = 1;
  int triangle = -1;  // index into Mesh::triangles
};

// The part of a TriangleFrame the per-view visibility loop reads, compact (one 64-byte cache line
// instead of 184 bytes) and in float relative to SurfaceModel::local_origin_m (the mesh origin), so
// that the loop can do its per-sample maths in float relative to the camera centre. Rounding the
// double corners to float here moves them by ~1e-7 of the model's extent; the mesh's vertices are
// float relative to that origin already.
struct alignas(64) TriangleRecord {
  float a[3];       // corner 0, relative to the mesh origin
  float edge1[3];   // corner 1 - corner 0
  float edge2[3];   // corner 2 - corner 0
  float normal[3];  // unit geometric normal, zero when degenerate
  int32_t samples_per_side = 1;
  uint32_t triangle = 0;  // index into Mesh::triangles
};
static_assert(sizeof(TriangleRecord) == 64);

// The per-triangle numbers the visibility loop tests first, as structure of arrays (float, relative
// to SurfaceModel::local_origin_m, frames order), so that a cluster's triangles are culled and
// their centroids projected several at a time; a one-sample triangle's sample is its centroid, so
// most triangles of a fine mesh never need their TriangleRecord.
struct TriangleArrays {
  std::array<std::vector<float>, 3> centroid;  // centroid - mesh origin: x, y, z
  std::array<std::vector<float>, 3> normal;    // unit geometric normal (zero when degenerate)
  // Radius of a sphere around the centroid that holds the triangle's float corners (records), with
  // room for their rounding.
  std::vector<float> bound_radius;
  std::vector<uint8_t> samples_per_side;
  std::vector<uint32_t> triangle;              // index into Mesh::triangles
};

// Triangles grouped by Morton order of their centroids into clusters of at most `cluster_size`,
// each with a bounding sphere and a normal cone: a view rejects whole clusters outside its frustum
// or range, or facing away from it.
struct TriangleClusters {
  std::vector<int> begin;  // cluster c holds SurfaceModel::frames[begin[c] .. begin[c+1])
  std::vector<Eigen::Vector3d> center_m;
  std::vector<double> radius_m;
  std::vector<Eigen::Vector3d> cone_axis;  // unit mean normal
  std::vector<double> cone_half_angle_rad;  // every normal lies within it of the axis (>= pi: no cone)
  std::vector<uint8_t> max_samples_per_side;  // of its triangles
  int NumClusters() const { return static_cast<int>(center_m.size()); }
};

struct SurfaceModel {
  std::vector<TriangleFrame> frames;  // in cluster order (memory order of the per-view loop)
  std::vector<TriangleRecord> records;  // frames[i] in compact float form, same order
  TriangleArrays arrays;                // the same, structure of arrays, for the first tests
  Eigen::Vector3d local_origin_m = Eigen::Vector3d::Zero();  // Mesh::origin_m: records are relative to it
  std::vector<int> slot;              // per mesh triangle: its index in frames
  TriangleClusters clusters;
  int64_t total_samples = 0;
  // Per mesh triangle t: its elements are numbered element_begin[t] .. element_begin[t] + k^2 - 1
  // (mesh triangle order; size triangles + 1).
  std::vector<uint32_t> element_begin;
  // Per element: 1 when it is open to the outside (exposure.h); empty until computed (all open).
  std::vector<uint8_t> exposed;
  int NumTriangles() const { return static_cast<int>(frames.size()); }
  const TriangleFrame& Frame(int triangle) const { return frames[slot[triangle]]; }
  bool Exposed(int64_t element) const { return exposed.empty() || exposed[element] != 0; }
  // The centre (sample) of element j of mesh triangle t.
  Eigen::Vector3d ElementCentre(int triangle, int j) const;
};

// Builds frames and clusters (TBB-parallel, deterministic). Throws InputError when the elements
// would number more than kMaxElements.
constexpr int64_t kMaxElements = 100'000'000;
SurfaceModel BuildSurfaceModel(const Mesh& mesh, double samples_per_m2, int cluster_size = 64);

}  // namespace nook::evaluation
