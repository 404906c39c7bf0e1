#include "evaluation/visibility.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.h"
#include "evaluation/observation_storage.h"
#include "evaluation/visibility_kernels.h"

namespace nook::evaluation {
namespace {

using visibility_kernels::CentroidTests;
using visibility_kernels::EmitAllSamples;
using visibility_kernels::FloatSampleTable;
using visibility_kernels::kSphereOutside;
using visibility_kernels::OutsideIncidenceDisc;
using visibility_kernels::PinholeView;
using visibility_kernels::RayEndFloat;
using visibility_kernels::SampleTable;
using visibility_kernels::SampleTableFloat;
using visibility_kernels::SqrtInPlace;
using visibility_kernels::TestCentroids;
using visibility_kernels::ToFloatBound;

// A triangle of a block whose samples passed every test but occlusion.
struct Candidate {
  uint32_t triangle;
  int ray_begin, ray_count, samples_per_side;
  float cos_incidence;
  float gsd_m = 0;  // of a one-sample triangle, when its ray is not occluded (ray_count 1)
};

// Per-thread buffers of one task (a block of clusters). The ray arrays are structure-of-arrays in
// the mesh's local float frame (RayCaster's LocalRayBatch); they only grow, `num_rays` is the fill.
struct Scratch {
  std::array<std::vector<float>, 7> ray_arrays;  // origin x y z, direction x y z, t_far
  std::vector<float> magnification;  // image px per m^2 of surface, per ray
  std::vector<uint16_t> ray_sample;  // the sample index of each ray within its triangle
  std::vector<uint8_t> occluded;
  std::vector<Candidate> candidates;
  // Per-triangle temporaries of one cluster (pinhole loop): state (0 back-facing, 1 centroid not
  // in the image or out of range, 2 in the image but too oblique, 3 a ray), n . (C - X), |C - X|^2
  // and magnification at the centroid.
  std::vector<int> triangle_state;
  std::vector<float> triangle_n_dot, triangle_distance, triangle_magnification, triangle_gsd;
  // Per-sample temporaries of one triangle (pinhole loop).
  std::vector<int> sample_state = std::vector<int>(kMaxSamplesPerSide * kMaxSamplesPerSide);
  std::vector<float> sample_magnification = std::vector<float>(kMaxSamplesPerSide * kMaxSamplesPerSide);
  int num_rays = 0;

  // Room for `more` rays after the first num_rays.
  void Reserve(int more) {
    const size_t needed = static_cast<size_t>(num_rays + more);
    if (needed <= magnification.size()) return;
    const size_t size = std::max(needed, 2 * magnification.size());
    for (std::vector<float>& array : ray_arrays) array.resize(size);
    magnification.resize(size);
    ray_sample.resize(size);
  }
  // Where rays go (after Reserve): origin x y z, direction x y z, t_far, magnification.
  struct RayOutputs {
    float *ox, *oy, *oz, *dx, *dy, *dz, *tf, *magnification;
  };
  RayOutputs Outputs() {
    return {ray_arrays[0].data(), ray_arrays[1].data(), ray_arrays[2].data(), ray_arrays[3].data(),
            ray_arrays[4].data(), ray_arrays[5].data(), ray_arrays[6].data(), magnification.data()};
  }
  LocalRayBatch Batch() const {
    const size_t n = static_cast<size_t>(num_rays);
    return {{ray_arrays[0].data(), n}, {ray_arrays[1].data(), n}, {ray_arrays[2].data(), n},
            {ray_arrays[3].data(), n}, {ray_arrays[4].data(), n}, {ray_arrays[5].data(), n},
            {ray_arrays[6].data(), n}};
  }
};

struct BlockResult {
  std::vector<Observation> observations;  // masks index into sample_masks below until merged
  std::vector<uint64_t> sample_masks;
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
  double inv_cos2_max_incidence = 0.0;  // 1 / cos^2, +inf at 90 deg
  double tan_max_incidence = 0.0;       // +inf at 90 deg
  // Intrinsics cached: Camera::FxPx() divides on every call, and this is the innermost loop.
  double fx = 0, fy = 0, cx = 0, cy = 0, fxfy = 0;
  bool distorted = false;
  // Undistorted normalised image bounds (x/z, y/z), slightly enlarged: a sample outside can not
  // project into the image, and Brown polynomials are not evaluated far outside their domain.
  double mx_lo = 0, mx_hi = 0, my_lo = 0, my_hi = 0;
  // The frustum's side planes in the camera frame (x <= mx_hi z, ...), as unit normals.
  std::array<Eigen::Vector3d, 4> planes;
  // Clusters per TBB task: options.clusters_per_task, fewer on small meshes so that a view still
  // splits into enough tasks to balance the cores (the results do not depend on it: blocks are
  // concatenated in cluster order).
  int clusters_per_task = 1;
  // A sample is at the GSD limit when its magnification (image px per m^2) is at least this.
  float min_magnification = 0.0f;
  // A group of views evaluated in one parallel loop: per view its constants, per (view, block)
  // whether the block's sphere passed and what it produced (index view * num_blocks + block).
  struct ViewConstants {
    Eigen::Matrix3d camera_from_world;
    Eigen::Vector3d center_m;
    PinholeView pinhole;
    uint32_t index = 0;
  };
  struct ViewGroup {
    std::vector<ViewConstants> views;
    std::vector<uint8_t> block_live;
    std::vector<BlockResult> blocks;
    std::vector<int> live_blocks;  // blocks whose sphere passed for at least one of the views
  };
  // Two, so that one group merges into the log while the next is evaluated.
  std::array<ViewGroup, 2> groups;
  // Per cluster: sin and cos of its normal cone's half angle (cos <= 0: no cone test).
  std::vector<std::array<double, 2>> cone_sin_cos;
  // Per block of clusters_per_task clusters: a sphere around its clusters' spheres, tested first.
  std::vector<Eigen::Vector3d> block_center_m;
  std::vector<double> block_radius_m;
  // The log's per-triangle count of views rejected only by incidence, counted by the blocks
  // directly (a triangle belongs to one block, so no two tasks write the same counter).
  uint16_t* oblique_views = nullptr;

  void CountOblique(uint32_t triangle) const {
    uint16_t& count = oblique_views[triangle];
    if (count < UINT16_MAX) ++count;
  }
  tbb::enumerable_thread_specific<Scratch> scratch;
  const void* advised_log = nullptr;  // observation storage already given the huge-page hint

  Impl(const RayCaster& c, const SurfaceModel& m, const Camera& cam, const VisibilityOptions& o)
      : caster(c), model(m), camera(cam), options(o) {
    constexpr int kMinTasksPerView = 64;
    // Rounded down (float), so that a sample exactly at the limit counts.
    min_magnification = options.gsd_limit_m > 0 && std::isfinite(options.gsd_limit_m)
                            ? static_cast<float>(1.0 / (options.gsd_limit_m * options.gsd_limit_m) * (1 - 1e-6))
                            : 0.0f;
    clusters_per_task = std::clamp(model.clusters.NumClusters() / kMinTasksPerView, 1, std::max(1, options.clusters_per_task));
    const TriangleClusters& clusters = model.clusters;
    cone_sin_cos.resize(clusters.NumClusters());
    for (int c = 0; c < clusters.NumClusters(); ++c) {
      const double h = clusters.cone_half_angle_rad[c];
      cone_sin_cos[c] = h < kPi / 2 ? std::array<double, 2>{std::sin(h), std::cos(h)} : std::array<double, 2>{1.0, 0.0};
    }
    const int num_blocks = (clusters.NumClusters() + clusters_per_task - 1) / clusters_per_task;
    block_center_m.resize(num_blocks);
    block_radius_m.resize(num_blocks);
    for (int b = 0; b < num_blocks; ++b) {
      const int first = b * clusters_per_task, last = std::min(clusters.NumClusters(), first + clusters_per_task);
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
      for (int c = first; c < last; ++c) {
        lo = lo.cwiseMin(clusters.center_m[c] - Eigen::Vector3d::Constant(clusters.radius_m[c]));
        hi = hi.cwiseMax(clusters.center_m[c] + Eigen::Vector3d::Constant(clusters.radius_m[c]));
      }
      block_center_m[b] = 0.5 * (lo + hi);
      double radius = 0;
      for (int c = first; c < last; ++c) {
        radius = std::max(radius, (clusters.center_m[c] - block_center_m[b]).norm() + clusters.radius_m[c]);
      }
      block_radius_m[b] = radius * (1 + 1e-9) + 1e-9;
    }
    cos_max_incidence = std::cos(DegToRad(options.max_incidence_deg));
    cos2_max_incidence = cos_max_incidence * cos_max_incidence;
    inv_cos2_max_incidence = cos2_max_incidence > 0 ? 1 / cos2_max_incidence : std::numeric_limits<double>::infinity();
    tan_max_incidence = std::sqrt(inv_cos2_max_incidence - 1);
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
    planes = {Eigen::Vector3d(1, 0, -mx_hi).normalized(), Eigen::Vector3d(-1, 0, mx_lo).normalized(),
              Eigen::Vector3d(0, 1, -my_hi).normalized(), Eigen::Vector3d(0, -1, my_lo).normalized()};
  }

  // True when a sphere (centre in the camera frame, radius r) lies behind the camera, beyond the
  // range or beyond a side plane of the frustum: nothing in it can be seen.
  bool SphereOutsideView(const Eigen::Vector3d& sphere, double r) const {
    if (sphere.z() < -r || sphere.norm() - r > options.max_range_m) return true;
    for (const Eigen::Vector3d& plane : planes) {
      if (plane.dot(sphere) > r) return true;
    }
    return false;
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

  // The samples of triangle `f` that pass every test but occlusion, appended to `s` as rays (exact
  // path: double precision, Camera::Project with distortion). Returns false when the whole
  // triangle is rejected (back-facing, or outside the frustum) before any sample is projected;
  // otherwise sets the number of samples in the image and in range, and the centroid's cosine of
  // incidence.
  bool ExactTriangle(const TriangleFrame& f, const Eigen::Matrix3d& camera_from_world, const Eigen::Vector3d& center_m,
                     Scratch& s, int* in_view_out, float* cos_incidence) const {
    if (f.area_m2 <= 0 || f.normal.dot(center_m - f.a_m) <= 0) return false;  // back-facing
    const int k = f.samples_per_side, samples = k * k;
    // A triangle of several samples whose corners all lie beyond one side of the frustum (or
    // behind the camera) has no sample in the image: skip its samples. Every sample is a
    // convex combination of the corners; the 1e-9 relative slack keeps rounding out of it.
    if (samples > 1 && OutsideFrustum(f, camera_from_world, center_m, planes.data())) return false;
    const Eigen::Vector3d mesh_origin_m = caster.mesh().origin_m;
    const float ray_end = RayEndFloat();
    const Eigen::Vector3d tc1 = camera_from_world * f.tangent1, tc2 = camera_from_world * f.tangent2;
    const std::vector<Eigen::Vector2d>& table = SampleTable(k);
    s.Reserve(samples);
    const auto [ox, oy, oz, dx, dy, dz, tf, magnification] = s.Outputs();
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
      magnification[r] = static_cast<float>(Magnification(m, xc.z(), tc1, tc2));
      s.ray_sample[r] = static_cast<uint16_t>(j);
    }
    *in_view_out = in_view;
    const Eigen::Vector3d to_centroid = center_m - f.centroid_m;
    *cos_incidence = static_cast<float>(f.normal.dot(to_centroid) / to_centroid.norm());
    return true;
  }

  // cos angle(normal, C - centroid) of `r`, corner 0 at (ax, ay, az) from C, n_dot = n . (C - X).
  static float CentroidCosIncidence(const TriangleRecord& r, float ax, float ay, float az, float n_dot) {
    constexpr float kThird = 1.0f / 3.0f;
    const float gx = ax + (r.edge1[0] + r.edge2[0]) * kThird, gy = ay + (r.edge1[1] + r.edge2[1]) * kThird,
                gz = az + (r.edge1[2] + r.edge2[2]) * kThird;
    return n_dot / std::sqrt(gx * gx + gy * gy + gz * gz);
  }

  // The same for an undistorted camera, in float relative to the camera centre (`r` is the
  // compact record of the triangle). A planar triangle has one n . (C - X) for all its samples, so
  // facing and the incidence limit become per-triangle numbers (the incidence test a bound on the
  // squared distance), and the GSD Jacobian's determinant is the closed form
  // fx fy (n . (C - X)) / z^3 (the area of a surface element projected through a pinhole).
  bool PinholeTriangle(const TriangleRecord& r, const PinholeView& view, Scratch& s, int* in_view_out,
                       float* cos_incidence) const {
    // Corner 0 relative to the camera centre, world axes.
    const float ax = r.a[0] - view.center[0], ay = r.a[1] - view.center[1], az = r.a[2] - view.center[2];
    const float n_dot = -(r.normal[0] * ax + r.normal[1] * ay + r.normal[2] * az);  // n . (C - X)
    if (!(n_dot > 0)) return false;  // back-facing or degenerate (zero normal)
    const int k = r.samples_per_side, samples = k * k;
    const float(&R)[3][3] = view.r;
    auto rotate = [&R](float x, float y, float z, float out[3]) {
      for (int i = 0; i < 3; ++i) out[i] = R[i][0] * x + R[i][1] * y + R[i][2] * z;
    };
    // Camera-frame corner 0 and edges: a sample at barycentrics (b1, b2) is ac + b1 e1c + b2 e2c.
    float ac[3], e1c[3], e2c[3];
    rotate(ax, ay, az, ac);
    rotate(r.edge1[0], r.edge1[1], r.edge1[2], e1c);
    rotate(r.edge2[0], r.edge2[1], r.edge2[2], e2c);
    // Squared distance limits: range, and incidence (n_dot^2 >= cos^2 d^2).
    const float d2_min = ToFloatBound(min_range2), d2_max = ToFloatBound(max_range2);
    const float d2_incidence = ToFloatBound(static_cast<double>(n_dot) * n_dot * inv_cos2_max_incidence);
    const float offset = static_cast<float>(options.surface_offset_m);
    // Ray origin relative to the camera centre is the sample plus the surface offset.
    const float px = ax + offset * r.normal[0], py = ay + offset * r.normal[1], pz = az + offset * r.normal[2];
    const float magnification_scale = static_cast<float>(fxfy) * n_dot;
    const float ffx = static_cast<float>(fx), ffy = static_cast<float>(fy);
    const float fcx = static_cast<float>(cx), fcy = static_cast<float>(cy);
    const float width = static_cast<float>(camera.width_px), height = static_cast<float>(camera.height_px);
    const float ray_end = RayEndFloat();
    const FloatSampleTable& table = SampleTableFloat(k);
    s.Reserve(samples);
    const auto [ox, oy, oz, dx, dy, dz, tf, magnification] = s.Outputs();
    if (samples > 1) {
      // The corners in the camera frame; a sample is a convex combination of them.
      const float corners[3][3] = {{ac[0], ac[1], ac[2]},
                                   {ac[0] + e1c[0], ac[1] + e1c[1], ac[2] + e1c[2]},
                                   {ac[0] + e2c[0], ac[1] + e2c[1], ac[2] + e2c[2]}};
      // (|x| + |y| + |z| >= the corner's distance: no square root needed for the slack.)
      float slack[3];
      for (int v = 0; v < 3; ++v) {
        slack[v] = 1e-5f * (std::abs(corners[v][0]) + std::abs(corners[v][1]) + std::abs(corners[v][2]));
      }
      // Every corner in the image and within a ball around C of squared radius d2_limit (the image
      // a convex cone, the ball convex), and the plane no nearer than the minimum range: so is every
      // sample. With margins well above float rounding.
      constexpr float kMarginPx = 0.01f, kRelative = 1e-4f;
      const bool plane_in_range = n_dot * n_dot >= d2_min * (1 + kRelative);
      auto all_corners_inside = [&](float d2_limit) {
        if (!plane_in_range) return false;
        d2_limit *= 1 - kRelative;
        for (int v = 0; v < 3; ++v) {
          const float d2 = corners[v][0] * corners[v][0] + corners[v][1] * corners[v][1] + corners[v][2] * corners[v][2];
          const float z = corners[v][2];
          if (!(z > 10 * slack[v]) || !(d2 <= d2_limit)) return false;  // in front by more than 1e-4 of the distance
          const float inv_z = 1.0f / z;
          const float u = ffx * (corners[v][0] * inv_z) + fcx, w = ffy * (corners[v][1] * inv_z) + fcy;
          if (!(u >= kMarginPx && w >= kMarginPx && u < width - kMarginPx && w < height - kMarginPx)) return false;
        }
        return true;
      };
      if (all_corners_inside(std::min(d2_max, d2_incidence))) {
        const float p[3] = {px, py, pz};
        const int n = s.num_rays;
        EmitAllSamples(samples, table.b1.data(), table.b2.data(), p, r.edge1, r.edge2, view.center, ac[2], e1c[2],
                       e2c[2], magnification_scale, ray_end, ox + n, oy + n, oz + n, dx + n, dy + n, dz + n, tf + n,
                       magnification + n);
        for (int j = 0; j < samples; ++j) s.ray_sample[n + j] = static_cast<uint16_t>(j);
        *in_view_out = samples;
        s.num_rays += samples;
        *cos_incidence = CentroidCosIncidence(r, ax, ay, az, n_dot);
        return true;
      }
      // Every corner beyond one frustum side plane (or behind the camera): no sample in the image.
      // The 1e-5 relative slack is far above float rounding, so the test only rejects for sure.
      bool behind = true;
      for (int v = 0; v < 3; ++v) behind = behind && corners[v][2] < -slack[v];
      if (behind) return false;
      for (int p = 0; p < 4; ++p) {
        bool outside = true;
        for (int v = 0; v < 3; ++v) {
          outside = outside && view.planes[p][0] * corners[v][0] + view.planes[p][1] * corners[v][1] +
                                       view.planes[p][2] * corners[v][2] >
                                   slack[v];
        }
        if (outside) return false;
      }
      // A triangle seen at a grazing angle, whole in the image (a side wall next to the one the
      // camera faces): every sample counts as in view and none passes the incidence limit, so
      // there are no rays and nothing to project.
      if (OutsideIncidenceDisc(r, ax, ay, az, n_dot, tan_max_incidence) && all_corners_inside(d2_max)) {
        *in_view_out = samples;
        return true;
      }
    }
    // Pass 1, branch-free (vectorised): project every sample and classify it, 0 not in the image
    // or out of range, 1 in the image but too oblique, 2 a ray; and its magnification.
    int* const state = s.sample_state.data();
    float* const sample_magnification = s.sample_magnification.data();
    const float* const b1s = table.b1.data();
    const float* const b2s = table.b2.data();
    for (int j = 0; j < samples; ++j) {
      const float b1 = b1s[j], b2 = b2s[j];
      const float xc = ac[0] + b1 * e1c[0] + b2 * e2c[0];
      const float yc = ac[1] + b1 * e1c[1] + b2 * e2c[1];
      const float zc = ac[2] + b1 * e1c[2] + b2 * e2c[2];
      const float distance2 = xc * xc + yc * yc + zc * zc;
      const float inv_z = 1.0f / zc;
      const float u = ffx * (xc * inv_z) + fcx, v = ffy * (yc * inv_z) + fcy;
      const int seen = static_cast<int>(zc > 1e-9f) & static_cast<int>(distance2 >= d2_min) &
                       static_cast<int>(distance2 <= d2_max) & static_cast<int>(u >= 0) & static_cast<int>(v >= 0) &
                       static_cast<int>(u < width) & static_cast<int>(v < height);
      state[j] = seen + (seen & static_cast<int>(distance2 <= d2_incidence));
      sample_magnification[j] = magnification_scale * (inv_z * inv_z * inv_z);
    }
    // Pass 2: the rays of the samples that passed, in sample order.
    int in_view = 0, n = s.num_rays;
    for (int j = 0; j < samples; ++j) {
      in_view += state[j] != 0;
      if (state[j] != 2) continue;
      const float b1 = b1s[j], b2 = b2s[j];
      const float wx = px + b1 * r.edge1[0] + b2 * r.edge2[0];
      const float wy = py + b1 * r.edge1[1] + b2 * r.edge2[1];
      const float wz = pz + b1 * r.edge1[2] + b2 * r.edge2[2];
      ox[n] = view.center[0] + wx;
      oy[n] = view.center[1] + wy;
      oz[n] = view.center[2] + wz;
      dx[n] = -wx;
      dy[n] = -wy;
      dz[n] = -wz;
      tf[n] = ray_end;
      magnification[n] = sample_magnification[j];
      s.ray_sample[n] = static_cast<uint16_t>(j);
      ++n;
    }
    *in_view_out = in_view;
    // Only a candidate needs its centroid's incidence.
    if (n > s.num_rays) *cos_incidence = CentroidCosIncidence(r, ax, ay, az, n_dot);
    s.num_rays = n;
    return true;
  }

  // The triangles of cluster `c` for an undistorted camera. First, over all of them at once
  // (branch-free, vectorised): facing, and the tests of the centroid, which is the one sample of a
  // one-sample triangle; then one-sample triangles are finished from those numbers and the others
  // go through PinholeTriangle.
  void PinholeCluster(int c, const PinholeView& view, Scratch& s, BlockResult& result) const {
    const int begin = model.clusters.begin[c], count = model.clusters.begin[c + 1] - begin;
    const TriangleArrays& arrays = model.arrays;
    const float* __restrict gx_in = arrays.centroid[0].data() + begin;
    const float* __restrict gy_in = arrays.centroid[1].data() + begin;
    const float* __restrict gz_in = arrays.centroid[2].data() + begin;
    const float* __restrict nx = arrays.normal[0].data() + begin;
    const float* __restrict ny = arrays.normal[1].data() + begin;
    const float* __restrict nz = arrays.normal[2].data() + begin;
    if (static_cast<int>(s.triangle_state.size()) < count) {
      s.triangle_state.resize(count);
      s.triangle_n_dot.resize(count);
      s.triangle_distance.resize(count);
      s.triangle_magnification.resize(count);
      s.triangle_gsd.resize(count);
    }
    int* __restrict state = s.triangle_state.data();
    float* __restrict n_dots = s.triangle_n_dot.data();
    float* __restrict distances = s.triangle_distance.data();
    float* __restrict magnifications = s.triangle_magnification.data();
    float* __restrict gsds = s.triangle_gsd.data();
    const CentroidTests tests{ToFloatBound(min_range2),
                              ToFloatBound(max_range2),
                              static_cast<float>(cos2_max_incidence),
                              static_cast<float>(fx),
                              static_cast<float>(fy),
                              static_cast<float>(cx),
                              static_cast<float>(cy),
                              static_cast<float>(camera.width_px),
                              static_cast<float>(camera.height_px),
                              static_cast<float>(fxfy),
                              ToFloatBound(options.max_range_m) * (1 + 1e-6f)};
    // (The sphere test only matters for triangles of several samples.)
    const auto test_centroids = model.clusters.max_samples_per_side[c] > 1 ? &TestCentroids<true> : &TestCentroids<false>;
    test_centroids(view, tests, count, gx_in, gy_in, gz_in, nx, ny, nz, arrays.bound_radius.data() + begin, state, n_dots,
                   distances, magnifications, gsds);
    SqrtInPlace(distances, count);
    SqrtInPlace(gsds, count);
    const float cxw = view.center[0], cyw = view.center[1], czw = view.center[2];
    const float offset = static_cast<float>(options.surface_offset_m);
    const float ray_end = RayEndFloat();
    // Room for a ray per one-sample triangle, re-made after each larger triangle (which may grow
    // the arrays).
    float* out[8];
    auto make_room = [&] {
      s.Reserve(count);
      for (int d = 0; d < 7; ++d) out[d] = s.ray_arrays[d].data();
      out[7] = s.magnification.data();
    };
    make_room();
    int n = s.num_rays;
    int64_t samples_tested = 0;
    for (int j = 0; j < count; ++j) {
      if (state[j] == 0) continue;  // back-facing
      const int i = begin + j;
      const int k = arrays.samples_per_side[i];
      if (k > 1) {
        // Wholly outside the view: PinholeTriangle would find no sample in it (without reading
        // the record, a cache miss).
        if (state[j] & kSphereOutside) continue;
        const TriangleRecord& record = model.records[i];
        s.num_rays = n;
        int in_view = 0;
        float cos_incidence = 0;
        const bool tested = PinholeTriangle(record, view, s, &in_view, &cos_incidence);
        make_room();
        if (!tested) continue;
        samples_tested += k * k;
        const int rays = s.num_rays - n;
        // Samples in the image and in range but beyond the incidence limit: "too oblique" for
        // those of them no view sees.
        if (in_view > rays) CountOblique(record.triangle);
        if (rays == 0) continue;
        s.candidates.push_back({record.triangle, n, rays, k, cos_incidence});
        n = s.num_rays;
        continue;
      }
      // One sample, the centroid.
      ++samples_tested;
      const int centroid_state = state[j] & ~kSphereOutside;
      if (centroid_state == 2) CountOblique(arrays.triangle[i]);
      if (centroid_state != 3) continue;
      const float ox = gx_in[j] + offset * nx[j], oy = gy_in[j] + offset * ny[j], oz = gz_in[j] + offset * nz[j];
      out[0][n] = ox;
      out[1][n] = oy;
      out[2][n] = oz;
      out[3][n] = cxw - ox;
      out[4][n] = cyw - oy;
      out[5][n] = czw - oz;
      out[6][n] = ray_end;
      out[7][n] = magnifications[j];
      s.ray_sample[n] = 0;
      s.candidates.push_back({arrays.triangle[i], n, 1, 1, n_dots[j] / distances[j], gsds[j]});
      ++n;
    }
    s.num_rays = n;
    result.samples_tested += samples_tested;
  }

  void RunBlock(int block, const ViewConstants& constants, BlockResult& result) {
    const Eigen::Matrix3d& camera_from_world = constants.camera_from_world;
    const Eigen::Vector3d& center_m = constants.center_m;
    const PinholeView& view = constants.pinhole;
    const uint32_t view_index = constants.index;
    result.observations.clear();
    result.sample_masks.clear();
    result.rays = 0;
    result.samples_tested = 0;
    Scratch& s = scratch.local();
    s.num_rays = 0;
    s.candidates.clear();
    std::vector<Candidate>& candidates = s.candidates;
    const TriangleClusters& clusters = model.clusters;
    const int first = block * clusters_per_task;
    const int last = std::min(clusters.NumClusters(), first + clusters_per_task);
    for (int c = first; c < last; ++c) {
      const Eigen::Vector3d sphere = camera_from_world * (clusters.center_m[c] - center_m);
      const double r = clusters.radius_m[c];
      if (SphereOutsideView(sphere, r)) continue;
      // Normal cone: every triangle faces away when the axis is more than 90 deg + the cone's
      // half angle + the sphere's angular radius away from the direction to the camera.
      // With h the half angle and b = asin(r / distance): slack = h + b < 90 deg when
      // cos(slack) > 0, and cos(90 deg + slack) = -sin(slack), by the angle-sum formulas.
      const double cluster_distance = sphere.norm();
      if (cluster_distance > r && cone_sin_cos[c][1] > 0) {
        const double sin_b = r / cluster_distance, cos_b = std::sqrt(1 - sin_b * sin_b);
        const double sin_h = cone_sin_cos[c][0], cos_h = cone_sin_cos[c][1];
        if (cos_h * cos_b - sin_h * sin_b > 0) {
          const double cos_axis = clusters.cone_axis[c].dot(center_m - clusters.center_m[c]) / cluster_distance;
          if (cos_axis < -(sin_h * cos_b + cos_h * sin_b)) continue;
        }
      }
      if (!distorted) {
        PinholeCluster(c, view, s, result);
        continue;
      }
      for (int i = clusters.begin[c]; i < clusters.begin[c + 1]; ++i) {
        const TriangleFrame& f = model.frames[i];
        const int ray_begin = s.num_rays;
        int in_view = 0;
        float cos_incidence = 0;
        if (!ExactTriangle(f, camera_from_world, center_m, s, &in_view, &cos_incidence)) continue;
        const int k = f.samples_per_side;
        result.samples_tested += k * k;
        const int count = s.num_rays - ray_begin;
        if (in_view > count) CountOblique(static_cast<uint32_t>(f.triangle));  // as in PinholeCluster
        if (count == 0) continue;
        candidates.push_back({static_cast<uint32_t>(f.triangle), ray_begin, count, k, cos_incidence});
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
      if (candidate.ray_count == 1 && candidate.gsd_m > 0) {  // the one-sample fast path
        if (!s.occluded[candidate.ray_begin]) {
          result.observations.push_back({candidate.triangle, view_index, candidate.gsd_m, candidate.cos_incidence});
        }
        continue;
      }
      const int k = candidate.samples_per_side, samples = k * k;
      int visible = 0, at_gsd = 0;
      double magnification = 0.0;
      const int ray_end = candidate.ray_begin + candidate.ray_count;
      for (int j = candidate.ray_begin; j < ray_end; ++j) {
        if (s.occluded[j]) continue;
        ++visible;
        magnification += s.magnification[j];
        at_gsd += s.magnification[j] >= min_magnification;
      }
      if (visible == 0 || !(magnification > 0)) continue;
      uint32_t masks = kWholeTriangle;
      if (k > 1 && (visible < samples || at_gsd < samples)) {
        // Which samples: bit sets, seen then at the GSD (indices local to this block until merged).
        const int words = MaskWords(k);
        masks = static_cast<uint32_t>(result.sample_masks.size());
        result.sample_masks.resize(result.sample_masks.size() + 2 * words, 0);
        uint64_t* seen = result.sample_masks.data() + masks;
        for (int j = candidate.ray_begin; j < ray_end; ++j) {
          if (s.occluded[j]) continue;
          const int sample = s.ray_sample[j];
          const uint64_t bit = uint64_t{1} << (sample & 63);
          seen[sample >> 6] |= bit;
          if (s.magnification[j] >= min_magnification) seen[words + (sample >> 6)] |= bit;
        }
      }
      // A_world / A_px = (visible * A/n) / (sum magnification * A/n).
      result.observations.push_back({candidate.triangle, view_index,
                                     static_cast<float>(std::sqrt(visible / magnification)),
                                     candidate.cos_incidence, masks});
    }
  }
};

VisibilityEvaluator::VisibilityEvaluator(const RayCaster& caster, const SurfaceModel& model, const Camera& camera,
                                         const VisibilityOptions& options)
    : impl_(std::make_unique<Impl>(caster, model, camera, options)) {
  NOOK_CHECK(model.NumTriangles() == caster.mesh().NumTriangles())
      << "surface model of " << model.NumTriangles() << " triangles for a mesh of " << caster.mesh().NumTriangles();
  NOOK_CHECK(options.clusters_per_task >= 1);
  NOOK_CHECK(options.gsd_limit_m > 0) << "GSD limit " << options.gsd_limit_m;
}

VisibilityEvaluator::~VisibilityEvaluator() = default;

void VisibilityEvaluator::EvaluateView(const CameraPose& pose, uint32_t view_index, ObservationLog* log) {
  EvaluateViews(std::span<const CameraPose>(&pose, 1), view_index, log);
}

namespace {

// Views per parallel loop: one loop for several small views costs less than one each (the join
// per view cost a third of the time on two cores), and the results held stay small.
constexpr int kViewsPerGroup = 16;

}  // namespace

void VisibilityEvaluator::EvaluateViews(std::span<const CameraPose> poses, uint32_t first_view_index,
                                        ObservationLog* log, const std::function<void(int)>& on_views_done) {
  Impl& impl = *impl_;
  if (poses.empty()) return;
  const int num_blocks = (impl.model.clusters.NumClusters() + impl.clusters_per_task - 1) / impl.clusters_per_task;
  if (log->oblique_views.size() != impl.model.frames.size()) log->oblique_views.assign(impl.model.frames.size(), 0);
  impl.oblique_views = log->oblique_views.data();

  // The views of a group and the blocks they need. Blocks whose sphere lies outside the view hold
  // no visible cluster: tested serially, so that only live blocks become work.
  auto prepare = [&](Impl::ViewGroup& group, int first, int count) {
    group.views.resize(count);
    group.blocks.resize(static_cast<size_t>(count) * num_blocks);
    group.block_live.assign(static_cast<size_t>(count) * num_blocks, 0);
    std::vector<uint8_t> any_live(num_blocks, 0);
    for (int v = 0; v < count; ++v) {
      Impl::ViewConstants& constants = group.views[v];
      const Eigen::Isometry3d world_from_camera = WorldFromCamera(poses[first + v]);
      constants.camera_from_world = world_from_camera.linear().transpose();
      constants.center_m = world_from_camera.translation();
      constants.index = first_view_index + static_cast<uint32_t>(first + v);
      PinholeView& view = constants.pinhole;
      const Eigen::Vector3d center_local = constants.center_m - impl.model.local_origin_m;
      for (int i = 0; i < 3; ++i) {
        view.center[i] = static_cast<float>(center_local[i]);
        for (int j = 0; j < 3; ++j) view.r[i][j] = static_cast<float>(constants.camera_from_world(i, j));
      }
      for (int p = 0; p < 4; ++p) {
        for (int j = 0; j < 3; ++j) view.planes[p][j] = static_cast<float>(impl.planes[p][j]);
      }
      for (int block = 0; block < num_blocks; ++block) {
        const Eigen::Vector3d sphere = constants.camera_from_world * (impl.block_center_m[block] - constants.center_m);
        if (impl.SphereOutsideView(sphere, impl.block_radius_m[block])) continue;
        group.block_live[static_cast<size_t>(v) * num_blocks + block] = 1;
        any_live[block] = 1;
      }
    }
    group.live_blocks.clear();
    for (int block = 0; block < num_blocks; ++block) {
      if (any_live[block]) group.live_blocks.push_back(block);
    }
  };
  // Calls `visit(result)` for the group's live (view, block) slots, view by view in block order.
  auto for_each_result = [&](const Impl::ViewGroup& group, auto&& visit) {
    for (size_t v = 0; v < group.views.size(); ++v) {
      for (const int block : group.live_blocks) {
        const size_t slot = v * num_blocks + block;
        if (group.block_live[slot]) visit(group.blocks[slot]);
      }
    }
  };
  // One task per block for all the group's views: a triangle belongs to one block, so no two
  // tasks count into the same oblique-view counter.
  auto run = [&](Impl::ViewGroup& group) {
    tbb::parallel_for(0, static_cast<int>(group.live_blocks.size()), [&](int live) {
      const int block = group.live_blocks[live];
      for (size_t v = 0; v < group.views.size(); ++v) {
        const size_t slot = v * num_blocks + block;
        if (group.block_live[slot]) impl.RunBlock(block, group.views[v], group.blocks[slot]);
      }
    });
  };
  // Concatenating view by view in block order keeps the log independent of the thread count and
  // of the grouping.
  const size_t log_size_before = log->observations.size();
  const int num_views = static_cast<int>(poses.size());
  int views_merged = 0;
  auto merge = [&](const Impl::ViewGroup& group) {
    size_t added = 0;
    for_each_result(group, [&](const BlockResult& result) { added += result.observations.size(); });
    const int count = static_cast<int>(group.views.size());
    std::vector<Observation>& observations = log->observations;
    ReserveForViews(observations, log_size_before, added, views_merged + count, num_views, views_merged == 0);
    AdviseHugePagesOnce(observations, &impl.advised_log);
    for_each_result(group, [&](const BlockResult& result) {
      AppendObservations(result.observations, result.sample_masks, log);
      log->rays += result.rays;
      log->samples_tested += result.samples_tested;
    });
    views_merged += count;
    log->views += count;
  };

  // Group g runs while group g - 1 merges (the merge touches the log only, the blocks their own
  // results and oblique counters).
  const Impl::ViewGroup* pending = nullptr;  // the group waiting to merge
  auto report = [&] {
    if (on_views_done) on_views_done(static_cast<int>(pending->views.size()));
  };
  for (int first = 0, g = 0; first < num_views; first += kViewsPerGroup, ++g) {
    Impl::ViewGroup& group = impl.groups[g & 1];
    prepare(group, first, std::min(kViewsPerGroup, num_views - first));
    if (pending == nullptr) {
      run(group);
    } else {
      tbb::parallel_invoke([&] { merge(*pending); }, [&] { run(group); });
      report();
    }
    pending = &group;
  }
  merge(*pending);
  report();
}

}  // namespace nook::evaluation
