#include "evaluation/visibility.h"

#include <sys/mman.h>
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

// The float ray end the BVH sees: kRayEndFraction rounded down, so a ray never reaches past it.
float RayEndFloat() {
  const float f = static_cast<float>(kRayEndFraction);
  return static_cast<double>(f) > kRayEndFraction ? std::nextafter(f, 0.0f) : f;
}

// Triangle frames prefetched ahead of the one being tested.
constexpr int kPrefetchFrames = 6;

// A triangle of a block whose samples passed every test but occlusion.
struct Candidate {
  uint32_t triangle;
  int ray_begin, ray_count, samples_per_side;
  float cos_incidence;
};

// Per-thread buffers of one task (a block of clusters). The ray arrays are structure-of-arrays in
// the mesh's local float frame (RayCaster's LocalRayBatch); they only grow, `num_rays` is the fill.
struct Scratch {
  std::array<std::vector<float>, 7> ray_arrays;  // origin x y z, direction x y z, t_far
  std::vector<double> magnification;  // image px per m^2 of surface, per ray
  std::vector<uint8_t> occluded;
  std::vector<Candidate> candidates;
  int num_rays = 0;

  // Room for `more` rays after the first num_rays.
  void Reserve(int more) {
    const size_t needed = static_cast<size_t>(num_rays + more);
    if (needed <= magnification.size()) return;
    const size_t size = std::max(needed, 2 * magnification.size());
    for (std::vector<float>& array : ray_arrays) array.resize(size);
    magnification.resize(size);
  }
  LocalRayBatch Batch() const {
    const size_t n = static_cast<size_t>(num_rays);
    return {{ray_arrays[0].data(), n}, {ray_arrays[1].data(), n}, {ray_arrays[2].data(), n},
            {ray_arrays[3].data(), n}, {ray_arrays[4].data(), n}, {ray_arrays[5].data(), n},
            {ray_arrays[6].data(), n}};
  }
};

struct BlockResult {
  std::vector<Observation> observations;
  std::vector<uint32_t> oblique;
  int64_t rays = 0;
  int64_t samples_tested = 0;
};

// Asks the kernel for 2 MiB pages over the 2 MiB-aligned part of [data, data + bytes). The
// observation log is written once, front to back, in the serial merge of each view; with 4 KiB
// pages its first-touch page faults cost up to a fifth of the per-view loop here (virtualised
// machine, 1M-triangle benchmark). Only a hint (transparent huge pages in "madvise" mode), it
// changes no result; ignored where there is no madvise.
void AdviseHugePages(const void* data, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr uintptr_t kHugePage = uintptr_t{2} << 20;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + kHugePage - 1) & ~(kHugePage - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHugePage - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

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
  // Clusters per TBB task: options.clusters_per_task, fewer on small meshes so that a view still
  // splits into enough tasks to balance the cores (the results do not depend on it: blocks are
  // concatenated in cluster order).
  int clusters_per_task = 1;
  // Per samples-per-side k: seen samples a view needs, max(1, ceil(min_visible_fraction k^2)).
  std::array<int, kMaxSamplesPerSide + 1> needed_samples{};
  std::vector<BlockResult> blocks;
  tbb::enumerable_thread_specific<Scratch> scratch;
  const void* advised_log = nullptr;  // observation storage already given the huge-page hint

  Impl(const RayCaster& c, const SurfaceModel& m, const Camera& cam, const VisibilityOptions& o)
      : caster(c), model(m), camera(cam), options(o) {
    constexpr int kMinTasksPerView = 64;
    for (int k = 1; k <= kMaxSamplesPerSide; ++k) {
      needed_samples[k] = std::max(1, static_cast<int>(std::ceil(options.min_visible_fraction * (k * k) - 1e-9)));
    }
    clusters_per_task = std::clamp(model.clusters.NumClusters() / kMinTasksPerView, 1, std::max(1, options.clusters_per_task));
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

  // True when corners a, b, c of `f` (camera frame) all lie strictly outside one of the frustum's
  // side planes, or all behind the camera.
  static bool OutsideFrustum(const TriangleFrame& f, const Eigen::Matrix3d& camera_from_world,
                             const Eigen::Vector3d& center_m, const Eigen::Vector3d planes[4]) {
    constexpr double kSlack = 1e-9;
    const Eigen::Vector3d a = camera_from_world * (f.a_m - center_m);
    const Eigen::Vector3d corners[3] = {a, a + camera_from_world * f.edge1_m, a + camera_from_world * f.edge2_m};
    const double lengths[3] = {corners[0].norm(), corners[1].norm(), corners[2].norm()};
    bool behind = true;
    for (int v = 0; v < 3; ++v) behind = behind && corners[v].z() < -kSlack * lengths[v];
    if (behind) return true;
    for (int p = 0; p < 4; ++p) {
      bool outside = true;
      for (int v = 0; v < 3; ++v) outside = outside && planes[p].dot(corners[v]) > kSlack * lengths[v];
      if (outside) return true;
    }
    return false;
  }

  void RunBlock(int block, const Eigen::Matrix3d& camera_from_world, const Eigen::Vector3d& center_m,
                uint32_t view_index) {
    BlockResult& result = blocks[block];
    result.observations.clear();
    result.oblique.clear();
    result.rays = 0;
    result.samples_tested = 0;
    Scratch& s = scratch.local();
    s.num_rays = 0;
    s.candidates.clear();
    std::vector<Candidate>& candidates = s.candidates;
    const Eigen::Vector3d mesh_origin_m = caster.mesh().origin_m;
    const float ray_end = RayEndFloat();
    const TriangleClusters& clusters = model.clusters;
    const int first = block * clusters_per_task;
    const int last = std::min(clusters.NumClusters(), first + clusters_per_task);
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
      const int frames_end = clusters.begin[c + 1];
      for (int i = clusters.begin[c]; i < frames_end; ++i) {
        const TriangleFrame& f = model.frames[i];
        // Frames (184 B) stream from memory on large meshes; fetch a few triangles ahead, also
        // across a culled gap to the next cluster that is kept.
        if (i + kPrefetchFrames < static_cast<int>(model.frames.size())) {
          const char* ahead = reinterpret_cast<const char*>(&model.frames[i + kPrefetchFrames]);
          for (size_t line = 0; line < sizeof(TriangleFrame); line += 64) __builtin_prefetch(ahead + line);
        }
        const int t = f.triangle;
        if (f.area_m2 <= 0 || f.normal.dot(center_m - f.a_m) <= 0) continue;  // back-facing
        const int k = f.samples_per_side, samples = k * k;
        // A triangle of several samples whose corners all lie beyond one side of the frustum (or
        // behind the camera) has no sample in the image: skip its samples. Every sample is a
        // convex combination of the corners; the 1e-9 relative slack keeps rounding out of it.
        if (samples > 1 && OutsideFrustum(f, camera_from_world, center_m, planes)) continue;
        const int needed = needed_samples[k];
        const Eigen::Vector3d tc1 = camera_from_world * f.tangent1, tc2 = camera_from_world * f.tangent2;
        const std::vector<Eigen::Vector2d>& table = SampleTable(k);
        const int ray_begin = s.num_rays;
        s.Reserve(samples);
        float* const ox = s.ray_arrays[0].data();
        float* const oy = s.ray_arrays[1].data();
        float* const oz = s.ray_arrays[2].data();
        float* const dx = s.ray_arrays[3].data();
        float* const dy = s.ray_arrays[4].data();
        float* const dz = s.ray_arrays[5].data();
        float* const tf = s.ray_arrays[6].data();
        double* const magnification = s.magnification.data();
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
          // Formed in double in the proxy frame, then made relative to the mesh origin and rounded.
          const Eigen::Vector3d origin_m = x + options.surface_offset_m * f.normal;
          const Eigen::Vector3d direction = center_m - origin_m;
          const Eigen::Vector3d origin_local = origin_m - mesh_origin_m;
          const int r = s.num_rays++;
          ox[r] = static_cast<float>(origin_local.x());
          oy[r] = static_cast<float>(origin_local.y());
          oz[r] = static_cast<float>(origin_local.z());
          dx[r] = static_cast<float>(direction.x());
          dy[r] = static_cast<float>(direction.y());
          dz[r] = static_cast<float>(direction.z());
          tf[r] = ray_end;
          magnification[r] = Magnification(m, xc.z(), tc1, tc2);
        }
        const int count = s.num_rays - ray_begin;
        if (count < needed) {
          // Enough samples in the image but too few at an acceptable incidence: "too oblique".
          if (in_view >= needed) result.oblique.push_back(static_cast<uint32_t>(t));
          s.num_rays = ray_begin;
          continue;
        }
        const Eigen::Vector3d to_centroid = center_m - f.centroid_m;
        candidates.push_back({static_cast<uint32_t>(t), ray_begin, count, k,
                              static_cast<float>(f.normal.dot(to_centroid) / to_centroid.norm())});
      }
    }
    if (s.num_rays == 0) return;
    s.occluded.resize(s.num_rays);
    const LocalRayBatch batch = s.Batch();
    // Isolated: while this thread waits inside a batch of more than one chunk (TBB) it must not
    // start another block that would reuse its scratch.
    tbb::this_task_arena::isolate([&] { caster.OccludedBatch(batch, s.occluded); });
    if (options.ray_observer) options.ray_observer(batch);
    result.rays = s.num_rays;
    for (const Candidate& candidate : candidates) {
      int visible = 0;
      double magnification = 0.0;
      for (int j = candidate.ray_begin; j < candidate.ray_begin + candidate.ray_count; ++j) {
        if (s.occluded[j]) continue;
        ++visible;
        magnification += s.magnification[j];
      }
      if (visible < needed_samples[candidate.samples_per_side] || !(magnification > 0)) continue;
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
  const int num_blocks = (impl.model.clusters.NumClusters() + impl.clusters_per_task - 1) / impl.clusters_per_task;
  impl.blocks.resize(num_blocks);
  const Eigen::Isometry3d world_from_camera = WorldFromCamera(pose);
  const Eigen::Matrix3d camera_from_world = world_from_camera.linear().transpose();
  const Eigen::Vector3d center_m = world_from_camera.translation();
  tbb::parallel_for(0, num_blocks, [&](int block) { impl.RunBlock(block, camera_from_world, center_m, view_index); });
  if (log->oblique_views.size() != impl.model.frames.size()) log->oblique_views.assign(impl.model.frames.size(), 0);
  // (A log that grows by reallocation gets the hint for its new storage at the next view.)
  const std::vector<Observation>& observations = log->observations;
  constexpr size_t kHintBytes = size_t{8} << 20;  // worth a hint from a few huge pages on
  if (observations.data() != impl.advised_log && observations.capacity() * sizeof(Observation) >= kHintBytes) {
    AdviseHugePages(observations.data(), observations.capacity() * sizeof(Observation));
    impl.advised_log = observations.data();
  }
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
