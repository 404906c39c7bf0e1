// End-to-end throughput of the evaluation (nook::evaluation) on a 1M-triangle tower seen by 500
// views, against a bare rtcOccluded16 loop over the same occlusion rays in the same run (goal:
// evaluation rays/s >= 0.7 of the bare loop's), and the peak memory (getrusage).
//
// The evaluation's time includes everything per view: frustum culling of triangle clusters,
// sample placement, projection with the GSD Jacobian, building the double-precision rays, the
// traversal (RayCaster::OccludedBatch) and the per-triangle aggregation. The bare loop traces the
// same rays, already in float relative to the mesh origin, with the same packets and TBB chunks.
#include <embree3/rtcore.h>
#include <sys/resource.h>
#include <tbb/parallel_for.h>
#include <xmmintrin.h>
#include <pmmintrin.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <mutex>
#include <string>
#include <numbers>
#include <vector>

#include "core/camera.h"
#include "core/mesh.h"
#include "core/plan.h"
#include "core/ray_caster.h"
#include "evaluation/evaluate.h"

namespace {

constexpr int kAround = 1000, kUp = 500;  // 2 * 1000 * 500 = 1,000,000 triangles
constexpr double kRadius_m = 10.0, kHeight_m = 60.0;
constexpr int kRings = 20, kViewsPerRing = 25;  // 500 views
constexpr int kBareViews = 50;                  // views whose rays the bare loop replays
constexpr size_t kChunkRays = 4096;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// User + system CPU time of the process: under a loaded machine a fairer clock than wall time.
double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

double PeakMemoryMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // ru_maxrss is in KiB on Linux
}

// A fluted cylindrical tower, counter-clockwise seen from outside, at UTM-like coordinates.
nook::Mesh MakeTower() {
  nook::Mesh mesh;
  mesh.origin_m = Eigen::Vector3d(500000.0, 3400000.0, 20.0);
  mesh.materials.emplace_back();
  mesh.groups.push_back("tower");
  for (int k = 0; k <= kUp; ++k) {
    for (int i = 0; i < kAround; ++i) {
      const double a = 2 * std::numbers::pi * i / kAround, z = kHeight_m * k / kUp;
      const double r = kRadius_m + 0.15 * std::cos(24 * a) + 0.05 * std::sin(z / 0.7);
      mesh.positions.emplace_back(static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)),
                                  static_cast<float>(z - 20.0));
    }
  }
  for (int k = 0; k < kUp; ++k) {
    for (int i = 0; i < kAround; ++i) {
      const int a = k * kAround + i, b = k * kAround + (i + 1) % kAround;
      mesh.triangles.emplace_back(a, b, b + kAround);
      mesh.triangles.emplace_back(a, b + kAround, a + kAround);
    }
  }
  mesh.triangle_material.assign(mesh.triangles.size(), 0);
  mesh.triangle_group.assign(mesh.triangles.size(), 0);
  return mesh;
}

// Rings of cameras facing the tower axis at the stand-off distance.
nook::Plan MakeRingPlan(const nook::Mesh& mesh, const nook::Camera& camera, double gsd_m, int rings) {
  nook::Plan plan;
  plan.camera = camera;
  plan.requirements.gsd_m = gsd_m;
  plan.stand_off_m = camera.DistanceForGsd(gsd_m);
  plan.generator = "bench";
  for (int ring = 0; ring < rings; ++ring) {
    nook::Strip strip;
    strip.id = "ring" + std::to_string(ring);
    const double z = mesh.origin_m.z() - 20.0 + kHeight_m * (ring + 0.5) / rings;
    for (int v = 0; v < kViewsPerRing; ++v) {
      const double a = 2 * std::numbers::pi * (v + 0.5 * (ring % 2)) / kViewsPerRing;
      const Eigen::Vector3d axis(mesh.origin_m.x(), mesh.origin_m.y(), z);
      const Eigen::Vector3d out(std::cos(a), std::sin(a), 0.0);
      nook::Viewpoint viewpoint;
      viewpoint.position_m = axis + (kRadius_m + plan.stand_off_m) * out;
      viewpoint.target_m = axis + kRadius_m * out;
      nook::HeadingPitchFromDirection(-out, &viewpoint.heading_deg, &viewpoint.pitch_deg);
      viewpoint.distance_m = plan.stand_off_m;
      strip.viewpoints.push_back(viewpoint);
    }
    plan.strips.push_back(strip);
  }
  return plan;
}

// The bare loop: rays already in Embree's frame, 16-wide packets, TBB chunks of 4096.
double BareOccludedSeconds(const nook::Mesh& mesh, const std::vector<RTCRay>& rays, size_t* occluded_count, double* cpu_s) {
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                                3 * sizeof(float), mesh.positions.size()));
  for (size_t i = 0; i < mesh.positions.size(); ++i) std::copy_n(mesh.positions[i].data(), 3, vertices + 3 * i);
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                  3 * sizeof(unsigned), mesh.triangles.size()));
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) indices[3 * t + k] = static_cast<unsigned>(mesh.triangles[t][k]);
  }
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(scene);
  std::vector<uint8_t> occluded(rays.size());
  double best = 1e30;
  *cpu_s = 1e30;
  for (int repetition = 0; repetition < 3; ++repetition) {
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = CpuSeconds();
    const size_t chunks = (rays.size() + kChunkRays - 1) / kChunkRays;
    tbb::parallel_for(size_t{0}, chunks, [&](size_t chunk) {
      _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
      _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      const size_t end = std::min(rays.size(), (chunk + 1) * kChunkRays);
      for (size_t begin = chunk * kChunkRays; begin < end; begin += 16) {
        alignas(64) RTCRay16 packet;
        alignas(64) int valid[16];
        for (int i = 0; i < 16; ++i) {
          const bool active = begin + i < end;
          const RTCRay& r = rays[active ? begin + i : begin];
          valid[i] = active ? -1 : 0;
          packet.org_x[i] = r.org_x; packet.org_y[i] = r.org_y; packet.org_z[i] = r.org_z;
          packet.dir_x[i] = r.dir_x; packet.dir_y[i] = r.dir_y; packet.dir_z[i] = r.dir_z;
          packet.tnear[i] = r.tnear; packet.tfar[i] = r.tfar;
          packet.time[i] = 0; packet.mask[i] = 0xFFFFFFFFu; packet.id[i] = 0; packet.flags[i] = 0;
        }
        rtcOccluded16(valid, scene, &context, &packet);
        for (int i = 0; i < 16 && begin + i < end; ++i) occluded[begin + i] = packet.tfar[i] < 0;
      }
    });
    best = std::min(best, Seconds(start));
    *cpu_s = std::min(*cpu_s, CpuSeconds() - cpu_start);
  }
  *occluded_count = 0;
  for (uint8_t o : occluded) *occluded_count += o;
  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
  return best;
}

}  // namespace

// Optional argument: the number of rings of 25 views (default 20: 500 views).
int main(int argc, char** argv) {
  const int rings = argc > 1 ? std::max(2, std::atoi(argv[1])) : kRings;
  auto start = std::chrono::steady_clock::now();
  const nook::Mesh mesh = MakeTower();
  const nook::Camera camera = nook::CameraPreset("dji_p4rtk");
  const nook::Plan plan = MakeRingPlan(mesh, camera, 0.003, rings);
  std::printf("scene: %d triangles, %d views (P4 RTK, GSD 3 mm, stand-off %.2f m), built in %.2f s\n",
              mesh.NumTriangles(), plan.NumViewpoints(), plan.stand_off_m, Seconds(start));

  nook::evaluation::EvaluateOptions options;
  options.show_progress = false;
  const nook::evaluation::EvaluateOptions resolved = nook::evaluation::ResolveOptions(plan, options);
  start = std::chrono::steady_clock::now();
  const nook::evaluation::SurfaceModel model = nook::evaluation::BuildSurfaceModel(mesh, resolved.spec.samples_per_m2);
  const nook::RayCaster caster(mesh);
  const double setup_s = Seconds(start);
  if (argc > 2 && std::string(argv[2]) == "profile") {  // only the per-view loop, for perf
    for (int repetition = 0; repetition < 5; ++repetition) nook::evaluation::ObserveViews(plan, caster, model, resolved);
    return 0;
  }
  start = std::chrono::steady_clock::now();
  const nook::evaluation::ObservationLog log = nook::evaluation::ObserveViews(plan, caster, model, resolved);
  const double trace_s = Seconds(start);
  start = std::chrono::steady_clock::now();
  const nook::evaluation::Evaluation evaluation =
      nook::evaluation::EvaluateObservations(plan, mesh, model, log, {}, resolved);
  const double metrics_s = Seconds(start);
  const double eval_rays_per_s = log.rays / trace_s;
  std::printf("evaluation: setup (samples, clusters, BVH) %.2f s, views %.2f s, metrics %.2f s\n", setup_s, trace_s, metrics_s);
  std::printf("evaluation: %lld rays, %zu observations, %.2f Mrays/s end to end; coverage %.4f, GSD p50 %.3f mm\n",
              static_cast<long long>(log.rays), log.observations.size(), eval_rays_per_s / 1e6,
              evaluation.mission.target.Fraction(), 1000 * evaluation.mission.target.gsd_m.p50);
  std::printf("evaluation: %lld samples projected after cluster culling (%.2f per ray)\n",
              static_cast<long long>(log.samples_tested), static_cast<double>(log.samples_tested) / log.rays);
  std::printf("peak memory after the evaluation: %.1f MiB\n", PeakMemoryMiB());

  // The ratio on the first views: the evaluation of those views (best of 3, no observer) against
  // the bare loop over their rays, captured through the ray observer in a separate run.
  nook::Plan first = plan;
  first.strips.resize(kBareViews / kViewsPerRing);
  double eval_s = 1e30, eval_cpu_s = 1e30;
  int64_t first_rays = 0;
  for (int repetition = 0; repetition < 3; ++repetition) {
    start = std::chrono::steady_clock::now();
    const double cpu_start = CpuSeconds();
    first_rays = nook::evaluation::ObserveViews(first, caster, model, resolved).rays;
    eval_s = std::min(eval_s, Seconds(start));
    eval_cpu_s = std::min(eval_cpu_s, CpuSeconds() - cpu_start);
  }
  std::vector<RTCRay> rays;
  std::mutex mutex;
  nook::evaluation::EvaluateOptions capture = resolved;
  capture.visibility.ray_observer = [&](std::span<const nook::Ray> batch) {
    std::vector<RTCRay> local(batch.size());
    for (size_t i = 0; i < batch.size(); ++i) {
      const Eigen::Vector3d o = batch[i].origin_m - mesh.origin_m;
      RTCRay& r = local[i];
      r.org_x = static_cast<float>(o.x()); r.org_y = static_cast<float>(o.y()); r.org_z = static_cast<float>(o.z());
      r.dir_x = static_cast<float>(batch[i].direction.x());
      r.dir_y = static_cast<float>(batch[i].direction.y());
      r.dir_z = static_cast<float>(batch[i].direction.z());
      r.tnear = static_cast<float>(batch[i].t_near);
      r.tfar = static_cast<float>(batch[i].t_far);
    }
    const std::lock_guard<std::mutex> lock(mutex);
    rays.insert(rays.end(), local.begin(), local.end());
  };
  nook::evaluation::ObserveViews(first, caster, model, capture);
  size_t occluded = 0;
  double bare_cpu_s = 0;
  const double bare_s = BareOccludedSeconds(mesh, rays, &occluded, &bare_cpu_s);
  std::printf("first %d views: evaluation %lld rays in %.3f s wall / %.3f s CPU: %.2f Mrays/s\n", kBareViews,
              static_cast<long long>(first_rays), eval_s, eval_cpu_s, first_rays / eval_s / 1e6);
  std::printf("bare rtcOccluded16 loop over the same %zu rays (%zu occluded): %.3f s wall / %.3f s CPU: %.2f Mrays/s\n",
              rays.size(), occluded, bare_s, bare_cpu_s, rays.size() / bare_s / 1e6);
  std::printf("ratio evaluation / bare: %.3f by wall time, %.3f by CPU time (goal >= 0.7)\n", bare_s / eval_s,
              bare_cpu_s / eval_cpu_s);
  std::printf("peak memory: %.1f MiB\n", PeakMemoryMiB());
  return 0;
}
