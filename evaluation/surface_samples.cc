#include "evaluation/surface_samples.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace nook::evaluation {

int SamplesPerSide(double area_m2, double samples_per_m2) {
  if (!(area_m2 > 0) || !(samples_per_m2 > 0)) return 1;
  const double k = std::ceil(std::sqrt(area_m2 * samples_per_m2) - 1e-9);
  return static_cast<int>(std::clamp(k, 1.0, static_cast<double>(kMaxSamplesPerSide)));
}

Eigen::Vector2d SampleBarycentric(int k, int index) {
  NOOK_CHECK(k >= 1 && index >= 0 && index < k * k) << "k " << k << " index " << index;
  const int upward = k * (k + 1) / 2;
  const bool up = index < upward;
  int rest = up ? index : index - upward;
  // Row j of the upward triangles holds k - j of them, of the downward ones k - 1 - j.
  int j = 0;
  for (int row = up ? k : k - 1; rest >= row; --row) {
    rest -= row;
    ++j;
  }
  const int i = rest;
  const double offset = up ? 1.0 / 3.0 : 2.0 / 3.0;
  return {(i + offset) / k, (j + offset) / k};
}

namespace {

// 3 x 10-bit Morton code of a point normalised to [0, 1]^3.
uint32_t Morton(const Eigen::Vector3d& unit) {
  auto spread = [](uint32_t x) {
    x = (x | (x << 16)) & 0x030000FF;
    x = (x | (x << 8)) & 0x0300F00F;
    x = (x | (x << 4)) & 0x030C30C3;
    x = (x | (x << 2)) & 0x09249249;
    return x;
  };
  auto cell = [](double v) { return static_cast<uint32_t>(std::clamp(v * 1023.0, 0.0, 1023.0)); };
  return (spread(cell(unit.x())) << 2) | (spread(cell(unit.y())) << 1) | spread(cell(unit.z()));
}

}  // namespace

SurfaceModel BuildSurfaceModel(const Mesh& mesh, double samples_per_m2, int cluster_size) {
  NOOK_CHECK(cluster_size >= 1);
  SurfaceModel model;
  const int n = mesh.NumTriangles();
  TriangleClusters& clusters = model.clusters;
  if (n == 0) {
    clusters.begin.push_back(0);
    return model;
  }
  // Morton order of the centroids first (ties by index: deterministic), so that the frames are
  // built once, directly in the order the per-view loop reads them.
  std::vector<Eigen::Vector3d> centroids(n);
  tbb::parallel_for(0, n, [&](int t) { centroids[t] = mesh.TriangleCentroid(t); });
  Eigen::Vector3d lo = centroids[0], hi = lo;
  for (const Eigen::Vector3d& c : centroids) {
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  const double extent = std::max((hi - lo).maxCoeff(), 1e-9);
  std::vector<std::pair<uint32_t, int>> keyed(n);
  tbb::parallel_for(0, n, [&](int t) { keyed[t] = {Morton((centroids[t] - lo) / extent), t}; });
  centroids = {};
  tbb::parallel_sort(keyed.begin(), keyed.end());
  model.frames.resize(n);
  model.slot.resize(n);
  tbb::parallel_for(0, n, [&](int i) {
    const int t = keyed[i].second;
    model.slot[t] = i;
    TriangleFrame& f = model.frames[i];
    f.triangle = t;
    Eigen::Vector3d b, c;
    mesh.TriangleCorners(t, &f.a_m, &b, &c);
    f.edge1_m = b - f.a_m;
    f.edge2_m = c - f.a_m;
    const Eigen::Vector3d cross = f.edge1_m.cross(f.edge2_m);
    const double norm = cross.norm();
    f.area_m2 = 0.5 * norm;
    f.normal = norm > 0 ? Eigen::Vector3d(cross / norm) : Eigen::Vector3d::Zero();
    f.centroid_m = f.a_m + (f.edge1_m + f.edge2_m) / 3.0;
    if (norm > 0) {
      f.tangent1 = f.edge1_m.normalized();
      f.tangent2 = f.normal.cross(f.tangent1);
    } else {
      f.tangent1 = f.tangent2 = Eigen::Vector3d::Zero();
    }
    f.samples_per_side = SamplesPerSide(f.area_m2, samples_per_m2);
  });
  keyed = {};
  model.local_origin_m = mesh.origin_m;
  model.records.resize(n);
  TriangleArrays& arrays = model.arrays;
  for (int d = 0; d < 3; ++d) {
    arrays.centroid[d].resize(n);
    arrays.normal[d].resize(n);
  }
  arrays.bound_radius.resize(n);
  arrays.samples_per_side.resize(n);
  arrays.triangle.resize(n);
  tbb::parallel_for(0, n, [&](int i) {
    const TriangleFrame& f = model.frames[i];
    TriangleRecord& r = model.records[i];
    const Eigen::Vector3d a_local = f.a_m - mesh.origin_m;
    for (int d = 0; d < 3; ++d) {
      r.a[d] = static_cast<float>(a_local[d]);
      r.edge1[d] = static_cast<float>(f.edge1_m[d]);
      r.edge2[d] = static_cast<float>(f.edge2_m[d]);
      r.normal[d] = static_cast<float>(f.normal[d]);
    }
    r.samples_per_side = f.samples_per_side;
    r.triangle = static_cast<uint32_t>(f.triangle);
    const Eigen::Vector3d centroid_local = f.centroid_m - mesh.origin_m;
    for (int d = 0; d < 3; ++d) {
      arrays.centroid[d][i] = static_cast<float>(centroid_local[d]);
      arrays.normal[d][i] = r.normal[d];
    }
    // The float corners and centroid are each within ~6e-8 of their coordinates' magnitude of
    // the double ones: 1e-6 of it, and 1e-5 of the radius, cover that many times over.
    double radius = 0;
    for (const Eigen::Vector3d& corner : {f.a_m, Eigen::Vector3d(f.a_m + f.edge1_m), Eigen::Vector3d(f.a_m + f.edge2_m)}) {
      radius = std::max(radius, (corner - f.centroid_m).norm());
    }
    radius = radius * (1 + 1e-5) + 1e-6 * (centroid_local.lpNorm<1>() + radius);
    arrays.bound_radius[i] = static_cast<float>(radius) * (1 + 1e-6f);
    arrays.samples_per_side[i] = static_cast<uint8_t>(f.samples_per_side);
    arrays.triangle[i] = r.triangle;
  });
  model.element_begin.assign(n + 1, 0);
  for (int t = 0; t < n; ++t) {
    const int k = model.frames[model.slot[t]].samples_per_side;
    model.total_samples += int64_t{k} * k;
    if (model.total_samples > kMaxElements) {
      throw InputError("the evaluation's surface elements would number more than " + std::to_string(kMaxElements) +
                       " (evaluation.samples_per_m2 " + std::to_string(samples_per_m2) + " on " + std::to_string(n) +
                       " triangles): lower evaluation.samples_per_m2 or evaluate a coarser proxy");
    }
    model.element_begin[t + 1] = static_cast<uint32_t>(model.total_samples);
  }

  const int num_clusters = (n + cluster_size - 1) / cluster_size;
  clusters.begin.resize(num_clusters + 1);
  for (int c = 0; c <= num_clusters; ++c) clusters.begin[c] = std::min(n, c * cluster_size);
  clusters.center_m.resize(num_clusters);
  clusters.radius_m.resize(num_clusters);
  clusters.cone_axis.resize(num_clusters);
  clusters.cone_half_angle_rad.resize(num_clusters);
  clusters.max_samples_per_side.resize(num_clusters);
  tbb::parallel_for(0, num_clusters, [&](int c) {
    Eigen::Vector3d box_lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d box_hi = -box_lo;
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    for (int i = clusters.begin[c]; i < clusters.begin[c + 1]; ++i) {
      const TriangleFrame& f = model.frames[i];
      for (const Eigen::Vector3d& p : {f.a_m, Eigen::Vector3d(f.a_m + f.edge1_m), Eigen::Vector3d(f.a_m + f.edge2_m)}) {
        box_lo = box_lo.cwiseMin(p);
        box_hi = box_hi.cwiseMax(p);
      }
      axis += f.area_m2 * f.normal;
    }
    const Eigen::Vector3d center = 0.5 * (box_lo + box_hi);
    double radius = 0.0, half_angle = 0.0;
    axis = axis.norm() > 0 ? Eigen::Vector3d(axis.normalized()) : Eigen::Vector3d::UnitZ();
    for (int i = clusters.begin[c]; i < clusters.begin[c + 1]; ++i) {
      const TriangleFrame& f = model.frames[i];
      for (const Eigen::Vector3d& p : {f.a_m, Eigen::Vector3d(f.a_m + f.edge1_m), Eigen::Vector3d(f.a_m + f.edge2_m)}) {
        radius = std::max(radius, (p - center).norm());
      }
      if (f.area_m2 > 0) half_angle = std::max(half_angle, std::acos(std::clamp(f.normal.dot(axis), -1.0, 1.0)));
    }
    clusters.center_m[c] = center;
    clusters.radius_m[c] = radius * (1 + 1e-9) + 1e-9;
    clusters.cone_axis[c] = axis;
    clusters.cone_half_angle_rad[c] = half_angle + 1e-6;
    clusters.max_samples_per_side[c] = *std::max_element(arrays.samples_per_side.begin() + clusters.begin[c],
                                                         arrays.samples_per_side.begin() + clusters.begin[c + 1]);
  });
  return model;
}

Eigen::Vector3d SurfaceModel::ElementCentre(int triangle, int j) const {
  const TriangleFrame& f = Frame(triangle);
  const Eigen::Vector2d b = SampleBarycentric(f.samples_per_side, j);
  return f.a_m + b.x() * f.edge1_m + b.y() * f.edge2_m;
}

}  // namespace nook::evaluation
