#include "evaluation/visibility.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.h"

namespace nook::evaluation {
namespace {

// Barycentric sample tables for every k, built once (k <= 32: 11,440 entries in all).
const std::vector<Eigen::Vector2d>& SampleTable(int k) {
  static const std::array<std::vector<Eigen::Vector2d>, kMaxSamplesPerSide + 1> tables = [] {
    std::array<std::vector<Eigen::Vector2d>, kMaxSamplesPerSide + 1> result;
    for (int side = 1; side <= kMaxSamplesPerSide; ++side) {
      for (int i = 0; i < side * side; ++i) result[side].push_back(SampleBarycentric(side, i));
    }
    return result;
  }();
  return tables[k];
}

// Occlusion rays end at this fraction of the way to the camera centre (1e-4 x 100 m = 1 cm short).
constexpr double kRayEndFraction = 1.0 - 1e-4;

// Per-thread buffers of one task (a block of clusters).
struct Scratch {
  std::vector<Ray> rays;
  std::vector<double> magnification;  // image px per m^2 of surface, per ray
  std::vector<uint8_t> occluded;
};

// A triangle of a block whose samples passed every test but occlusion.
struct Candidate {
  uint32_t triangle;
  int ray_begin, ray_count, samples;
  float cos_incidence;
};

struct BlockResult {
  std::vector<Observation> observations;
  std::vector<uint32_t> oblique;
  int64_t rays = 0;
  int64_t samples_tested = 0;
};

}  // namespace

struct VisibilityEvaluator::Impl {
  const RayCaster& caster;
  const SurfaceModel& model;
  Camera camera;
  VisibilityOptions options;
  double cos_max_incidence = 0.0, cos2_max_incidence = 0.0, min_range2 = 0.0, max_range2 = 0.0;
  // Intrinsics cached: Camera::FxPx() divides on every call, and this is the innermost loop.
  double fx = 0, fy = 0, cx = 0, cy = 0, fxfy = 0;
  bool distorted = false;
  // Undistorted normalised image bounds (x/z, y/z), slightly enlarged: a sample outside can not
  // project into the image, and Brown polynomials are not evaluated far outside their domain.
  double mx_lo = 0, mx_hi = 0, my_lo = 0, my_hi = 0;
  std::vector<BlockResult> blocks;
  tbb::enumerable_thread_specific<Scratch> scratch;

  Impl(const RayCaster& c, const SurfaceModel& m, const Camera& cam, const VisibilityOptions& o)
      : caster(c), model(m), camera(cam), options(o) {
    cos_max_incidence = std::cos(DegToRad(options.max_incidence_deg));
    cos2_max_incidence = cos_max_incidence * cos_max_incidence;
    min_range2 = options.min_range_m * options.min_range_m;
    max_range2 = options.max_range_m * options.max_range_m;
    fx = camera.FxPx();
    fy = camera.FyPx();
    cx = camera.cx_px;
    cy = camera.cy_px;
    fxfy = fx * fy;
    distorted = !camera.distortion.IsZero();
    mx_lo = my_lo = std::numeric_limits<double>::infinity();
    mx_hi = my_hi = -mx_lo;
    constexpr int kSteps = 32;
    for (int i = 0; i <= kSteps; ++i) {
      const double s = static_cast<double>(i) / kSteps;
      for (const Eigen::Vector2d& pixel :
           {Eigen::Vector2d(s * camera.width_px, 0), Eigen::Vector2d(s * camera.width_px, camera.height_px),
            Eigen::Vector2d(0, s * camera.height_px), Eigen::Vector2d(camera.width_px, s * camera.height_px)}) {
        const Eigen::Vector3d ray = camera.PixelRay(pixel);
        mx_lo = std::min(mx_lo, ray.x() / ray.z());
        mx_hi = std::max(mx_hi, ray.x() / ray.z());
        my_lo = std::min(my_lo, ray.y() / ray.z());
        my_hi = std::max(my_hi, ray.y() / ray.z());
      }
    }
    const double mx_margin = 0.02 * (mx_hi - mx_lo), my_margin = 0.02 * (my_hi - my_lo);
    mx_lo -= mx_margin;
    mx_hi += mx_margin;
    my_lo -= my_margin;
    my_hi += my_margin;
  }

  // |det| of d(pixel)/d(surface) at normalised point m, depth z, for camera-frame tangents.
  double Magnification(const Eigen::Vector2d& m, double z, const Eigen::Vector3d& tc1,
                       const Eigen::Vector3d& tc2) const {
    const double a11 = (tc1.x() - m.x() * tc1.z()) / z, a21 = (tc1.y() - m.y() * tc1.z()) / z;
    const double a12 = (tc2.x() - m.x() * tc2.z()) / z, a22 = (tc2.y() - m.y() * tc2.z()) / z;
    double det = a11 * a22 - a12 * a21;
    if (distorted) {
      constexpr double h = 1e-6;
      const BrownDistortion& d = camera.distortion;
      const Eigen::Vector2d dx = (d.Distort(m + Eigen::Vector2d(h, 0)) - d.Distort(m - Eigen::Vector2d(h, 0))) / (2 * h);
      const Eigen::Vector2d dy = (d.Distort(m + Eigen::Vector2d(0, h)) - d.Distort(m - Eigen::Vector2d(0, h))) / (2 * h);
      det *= dx.x() * dy.y() - dy.x() * dx.y();
    }
    return std::abs(det) * fxfy;
  }

  void RunBlock(int block, const Eigen::Matrix3d& camera_from_world, const Eigen::Vector3d& center_m,
                uint32_t view_index) {
    BlockResult& result = blocks[block];
    result.observations.clear();
    result.oblique.clear();
    result.rays = 0;
    result.samples_tested = 0;
    Scratch& s = scratch.local();
    s.rays.clear();
    s.magnification.clear();
    std::vector<Candidate> candidates;
    const TriangleClusters& clusters = model.clusters;
    const int first = block * options.clusters_per_task;
    const int last = std::min(clusters.NumClusters(), first + options.clusters_per_task);
    // Frustum side planes in the camera frame (x <= mx_hi z, ...), as unit normals.
    const Eigen::Vector3d planes[4] = {Eigen::Vector3d(1, 0, -mx_hi).normalized(), Eigen::Vector3d(-1, 0, mx_lo).normalized(),
                                       Eigen::Vector3d(0, 1, -my_hi).normalized(), Eigen::Vector3d(0, -1, my_lo).normalized()};
    for (int c = first; c < last; ++c) {
      const Eigen::Vector3d sphere = camera_from_world * (clusters.center_m[c] - center_m);
      const double r = clusters.radius_m[c];
      if (sphere.z() < -r || sphere.norm() - r > options.max_range_m) continue;
      bool outside = false;
      for (const Eigen::Vector3d& plane : planes) outside = outside || plane.dot(sphere) > r;
      if (outside) continue;
      // Normal cone: every triangle faces away when the axis is more than 90 deg + the cone's
      // half angle + the sphere's angular radius away from the direction to the camera.
      const double cluster_distance = sphere.norm();
      if (cluster_distance > r) {
        const double slack = clusters.cone_half_angle_rad[c] + std::asin(r / cluster_distance);
        if (slack < kPi / 2) {
          const double cos_axis = clusters.cone_axis[c].dot(center_m - clusters.center_m[c]) / cluster_distance;
          if (cos_axis < std::cos(kPi / 2 + slack)) continue;
        }
      }
      for (int i = clusters.begin[c]; i < clusters.begin[c + 1]; ++i) {
        const TriangleFrame& f = model.frames[i];
        const int t = f.triangle;
        if (f.area_m2 <= 0 || f.normal.dot(center_m - f.a_m) <= 0) continue;  // back-facing
        const int k = f.samples_per_side, samples = k * k;
        const int needed = std::max(1, static_cast<int>(std::ceil(options.min_visible_fraction * samples - 1e-9)));
        const Eigen::Vector3d tc1 = camera_from_world * f.tangent1, tc2 = camera_from_world * f.tangent2;
        const std::vector<Eigen::Vector2d>& table = SampleTable(k);
        const int ray_begin = static_cast<int>(s.rays.size());
        result.samples_tested += samples;
        int in_view = 0;
        for (int j = 0; j < samples; ++j) {
          const Eigen::Vector3d x = f.a_m + table[j].x() * f.edge1_m + table[j].y() * f.edge2_m;
          const Eigen::Vector3d to_camera = center_m - x;
          const double distance2 = to_camera.squaredNorm();
          if (distance2 < min_range2 || distance2 > max_range2) continue;
          const Eigen::Vector3d xc = camera_from_world * (-to_camera);
          if (xc.z() <= 1e-9) continue;
          const Eigen::Vector2d m(xc.x() / xc.z(), xc.y() / xc.z());
          if (m.x() < mx_lo || m.x() > mx_hi || m.y() < my_lo || m.y() > my_hi) continue;
          const Eigen::Vector2d xy = distorted ? camera.distortion.Distort(m) : m;
          const double u = fx * xy.x() + cx, v = fy * xy.y() + cy;  // Camera::Project
          if (!(u >= 0 && v >= 0 && u < camera.width_px && v < camera.height_px)) continue;  // Camera::InImage
          ++in_view;
          const double n_dot = f.normal.dot(to_camera);  // > 0: the triangle faces the camera
          if (n_dot * n_dot < cos2_max_incidence * distance2) continue;  // too oblique
          // Unnormalised direction to the camera centre: t in [0, 1), stopping just short of it.
          Ray ray;
          ray.origin_m = x + options.surface_offset_m * f.normal;
          ray.direction = center_m - ray.origin_m;
          ray.t_near = 0.0;
          ray.t_far = kRayEndFraction;
          s.rays.push_back(ray);
          s.magnification.push_back(Magnification(m, xc.z(), tc1, tc2));
        }
        const int count = static_cast<int>(s.rays.size()) - ray_begin;
        if (count < needed) {
          // Enough samples in the image but too few at an acceptable incidence: "too oblique".
          if (in_view >= needed) result.oblique.push_back(static_cast<uint32_t>(t));
          s.rays.resize(ray_begin);
          s.magnification.resize(ray_begin);
          continue;
        }
        const Eigen::Vector3d to_centroid = center_m - f.centroid_m;
        candidates.push_back({static_cast<uint32_t>(t), ray_begin, count, samples,
                              static_cast<float>(f.normal.dot(to_centroid) / to_centroid.norm())});
      }
    }
    if (s.rays.empty()) return;
    s.occluded.resize(s.rays.size());
    // Isolated: while this thread waits inside the batch it must not start another block that
    // would reuse its scratch.
    tbb::this_task_arena::isolate([&] { caster.OccludedBatch(s.rays, s.occluded); });
    if (options.ray_observer) options.ray_observer(s.rays);
    result.rays = static_cast<int64_t>(s.rays.size());
    for (const Candidate& candidate : candidates) {
      int visible = 0;
      double magnification = 0.0;
      for (int j = candidate.ray_begin; j < candidate.ray_begin + candidate.ray_count; ++j) {
        if (s.occluded[j]) continue;
        ++visible;
        magnification += s.magnification[j];
      }
      const int needed = std::max(1, static_cast<int>(std::ceil(options.min_visible_fraction * candidate.samples - 1e-9)));
      if (visible < needed || !(magnification > 0)) continue;
      // A_world / A_px = (visible * A/n) / (sum magnification * A/n).
      result.observations.push_back({candidate.triangle, view_index,
                                     static_cast<float>(std::sqrt(visible / magnification)),
                                     candidate.cos_incidence});
    }
  }
};

VisibilityEvaluator::VisibilityEvaluator(const RayCaster& caster, const SurfaceModel& model, const Camera& camera,
                                         const VisibilityOptions& options)
    : impl_(std::make_unique<Impl>(caster, model, camera, options)) {
  NOOK_CHECK(model.NumTriangles() == caster.mesh().NumTriangles())
      << "surface model of " << model.NumTriangles() << " triangles for a mesh of " << caster.mesh().NumTriangles();
  NOOK_CHECK(options.clusters_per_task >= 1);
  NOOK_CHECK(options.min_visible_fraction > 0 && options.min_visible_fraction <= 1);
}

VisibilityEvaluator::~VisibilityEvaluator() = default;

void VisibilityEvaluator::EvaluateView(const CameraPose& pose, uint32_t view_index, ObservationLog* log) {
  Impl& impl = *impl_;
  const int num_blocks = (impl.model.clusters.NumClusters() + impl.options.clusters_per_task - 1) /
                         impl.options.clusters_per_task;
  impl.blocks.resize(num_blocks);
  const Eigen::Isometry3d world_from_camera = WorldFromCamera(pose);
  const Eigen::Matrix3d camera_from_world = world_from_camera.linear().transpose();
  const Eigen::Vector3d center_m = world_from_camera.translation();
  tbb::parallel_for(0, num_blocks, [&](int block) { impl.RunBlock(block, camera_from_world, center_m, view_index); });
  if (log->oblique_views.size() != impl.model.frames.size()) log->oblique_views.assign(impl.model.frames.size(), 0);
  // Concatenating in block order keeps the log independent of the thread count.
  for (const BlockResult& block : impl.blocks) {
    log->observations.insert(log->observations.end(), block.observations.begin(), block.observations.end());
    for (uint32_t t : block.oblique) {
      if (log->oblique_views[t] < UINT16_MAX) ++log->oblique_views[t];
    }
    log->rays += block.rays;
    log->samples_tested += block.samples_tested;
  }
  ++log->views;
}

}  // namespace nook::evaluation
