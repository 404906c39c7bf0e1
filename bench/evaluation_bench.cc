// End-to-end throughput of the evaluation (nook::evaluation) on two scenes: the bundled tower mission
// (assets/tower, 3,708 triangles, nook's plan for its mission) and a fluted
// 1M-triangle tower seen by 500 views. For each, the evaluation's occlusion rays/s is printed next
// to a bare rtcOccluded16 loop over exactly the same rays in the same run (goal: evaluation >= 0.7
// of the bare loop), and the peak memory (getrusage).
//
// The evaluation's time includes everything per view: frustum culling of triangle clusters,
// sample placement, projection with the GSD Jacobian, forming the rays, the traversal
// (RayCaster::OccludedBatch on float rays relative to the mesh origin) and the per-triangle
// aggregation into the observation log. The bare loop gets the rays as the evaluation traced them
// (captured by VisibilityOptions::ray_observer, in float, structure of arrays) and traces them as a
// tuned caller would: full 16-wide packets across the evaluation's batch boundaries, per-packet
// constants written once, TBB tasks of 4096 rays, FTZ/DAZ, each of Embree's default and coherent
// traversal modes tried and the faster one taken as the baseline.
//
// Usage: bench_evaluation [RINGS [ASSETS_DIR]]   (RINGS of 25 views of the 1M tower, default 20;
//        bench_evaluation RINGS profile          only the 1M tower's per-view loop, for perf;
//        bench_evaluation RINGS profile-tower [auto|never|always]   only the tower mission's
//        per-view loop, with RayCaster's coherent-traversal policy for occlusion)
#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <sys/resource.h>
#include <tbb/parallel_for.h>
#include <xmmintrin.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <numbers>
#include <string>
#include <vector>

#include "bench/bare_embree_scene.h"
#include "core/camera.h"
#include "core/mesh.h"
#include "core/mesh_io.h"
#include "core/mission.h"
#include "core/plan.h"
#include "core/pose.h"
#include "core/ray_caster.h"
#include "evaluation/evaluate.h"
#include "evaluation/exposure.h"
#include "refinement/refine.h"

namespace {

constexpr int kAround = 1000, kUp = 500;  // 2 * 1000 * 500 = 1,000,000 triangles
constexpr double kRadius_m = 10.0, kHeight_m = 60.0;
constexpr int kRings = 20, kViewsPerRing = 25;  // 500 views
constexpr int kBareViews = 50;                  // views of the 1M tower whose rays the bare loop replays
constexpr size_t kChunkRays = 4096;
constexpr int kRepetitions = 5;                 // best of, for both sides of the ratio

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

struct Timing {
  double wall_s = 1e30, cpu_s = 1e30;
  template <typename F>
  void Measure(F&& body) {
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = CpuSeconds();
    body();
    wall_s = std::min(wall_s, Seconds(start));
    cpu_s = std::min(cpu_s, CpuSeconds() - cpu_start);
  }
};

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

// Occlusion rays as the evaluation traced them: local float frame, structure of arrays.
struct CapturedRays {
  std::array<std::vector<float>, 7> arrays;  // origin x y z, direction x y z, t_far
  size_t size() const { return arrays[6].size(); }
  void Append(const nook::LocalRayBatch& batch) {
    const std::span<const float> sources[7] = {batch.origin_x,    batch.origin_y,    batch.origin_z, batch.direction_x,
                                               batch.direction_y, batch.direction_z, batch.t_far};
    for (int k = 0; k < 7; ++k) arrays[k].insert(arrays[k].end(), sources[k].begin(), sources[k].end());
  }
};

// Rays of the views of `plan`, captured in one extra run (each batch kept contiguous, so the
// coherence of the evaluation's batches is kept).
CapturedRays CaptureRays(const nook::Plan& plan, const nook::RayCaster& caster,
                         const nook::evaluation::SurfaceModel& model, nook::evaluation::EvaluateOptions options) {
  CapturedRays rays;
  std::mutex mutex;
  options.visibility.ray_observer = [&](const nook::LocalRayBatch& batch) {
    const std::lock_guard<std::mutex> lock(mutex);
    rays.Append(batch);
  };
  nook::evaluation::ObserveViews(plan, caster, model, options);
  return rays;
}

// The bare loop: the mesh in its own Embree scene (same float vertices), the captured rays in
// full 16-wide packets, TBB tasks of 4096 rays, in Embree's default or coherent traversal.
class BareLoop {
 public:
  BareLoop(const nook::Mesh& mesh, const CapturedRays& rays) : scene_(mesh), rays_(rays), occluded_(rays.size()) {}

  // Traces every ray once; returns how many are occluded.
  size_t Run(bool coherent) {
    const size_t count = rays_.size();
    const size_t chunks = (count + kChunkRays - 1) / kChunkRays;
    tbb::parallel_for(size_t{0}, chunks, [&](size_t chunk) {
      const unsigned csr = _mm_getcsr();
      _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
      _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      if (coherent) context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      alignas(64) RTCRay16 packet;
      alignas(64) int valid[16];
      for (int i = 0; i < 16; ++i) {
        packet.tnear[i] = 0.0f;
        packet.time[i] = 0.0f;
        packet.mask[i] = 0xFFFFFFFFu;
        packet.id[i] = 0;
        packet.flags[i] = 0;
      }
      float* targets[7] = {packet.org_x, packet.org_y, packet.org_z, packet.dir_x,
                           packet.dir_y, packet.dir_z, packet.tfar};
      const size_t end = std::min(count, (chunk + 1) * kChunkRays);
      for (size_t begin = chunk * kChunkRays; begin < end; begin += 16) {
        const int active = static_cast<int>(std::min<size_t>(16, end - begin));
        for (int k = 0; k < 7; ++k) std::copy_n(rays_.arrays[k].data() + begin, active, targets[k]);
        for (int i = 0; i < 16; ++i) valid[i] = i < active ? -1 : 0;
        rtcOccluded16(valid, scene_.scene, &context, &packet);
        for (int i = 0; i < active; ++i) occluded_[begin + i] = packet.tfar[i] < 0;
      }
      _mm_setcsr(csr);
    });
    size_t occluded = 0;
    for (uint8_t o : occluded_) occluded += o;
    return occluded;
  }

 private:
  const nook::bench::BareScene scene_;
  const CapturedRays& rays_;
  std::vector<uint8_t> occluded_;
};

// Evaluates `plan` once in full (views and metrics), then the ratio on the views of `ratio_plan`
// (the same views or a prefix): the evaluation of those views (best of kRepetitions) against the
// bare loop over their rays.
void RunScene(const char* name, const nook::Plan& plan, const nook::Plan& ratio_plan, const nook::Mesh& mesh,
              const std::vector<nook::PhotographicObjectSpec>& objects, nook::evaluation::EvaluateOptions options) {
  options.show_progress = false;
  const nook::evaluation::EvaluateOptions resolved = nook::evaluation::ResolveOptions(plan, options);
  auto start = std::chrono::steady_clock::now();
  nook::evaluation::SurfaceModel model = nook::evaluation::BuildSurfaceModel(mesh, resolved.spec.samples_per_m2);
  const nook::RayCaster caster(mesh);
  model.exposed = nook::evaluation::ExposedElements(model, caster);
  const double setup_s = Seconds(start);
  start = std::chrono::steady_clock::now();
  const nook::evaluation::ObservationLog log = nook::evaluation::ObserveViews(plan, caster, model, resolved);
  const double trace_s = Seconds(start);
  start = std::chrono::steady_clock::now();
  const nook::evaluation::Evaluation evaluation =
      nook::evaluation::EvaluateObservations(plan, mesh, model, log, objects, resolved);
  const double metrics_s = Seconds(start);
  std::printf("%s: %d triangles, %d views; setup (elements, clusters, BVH, exposure) %.2f s, views %.2f s, metrics %.2f s\n", name,
              mesh.NumTriangles(), plan.NumViewpoints(), setup_s, trace_s, metrics_s);
  std::printf("%s: %lld rays, %zu observations, %.2f Mrays/s end to end; coverage %.4f, GSD p50 %.3f mm\n", name,
              static_cast<long long>(log.rays), log.observations.size(), log.rays / trace_s / 1e6,
              evaluation.mission.target.Fraction(), 1000 * evaluation.mission.target.gsd_m.p50);
  std::printf("%s: %lld samples projected after cluster culling (%.2f per ray)\n", name,
              static_cast<long long>(log.samples_tested), static_cast<double>(log.samples_tested) / log.rays);
  // Before the ratio's runs, which hold the bare loop's own scene and the captured rays besides.
  std::printf("%s: peak memory of the process after the full evaluation %.1f MiB\n", name, PeakMemoryMiB());

  // The evaluation and the bare loop in each mode take turns, best of kRepetitions each, so that
  // a change of the machine's load reaches all three alike.
  const CapturedRays rays = CaptureRays(ratio_plan, caster, model, resolved);
  BareLoop bare_loop(mesh, rays);
  Timing eval, bare_modes[2];  // default, coherent traversal
  int64_t eval_rays = 0;
  size_t occluded = 0;
  for (int repetition = 0; repetition < kRepetitions; ++repetition) {
    eval.Measure([&] { eval_rays = nook::evaluation::ObserveViews(ratio_plan, caster, model, resolved).rays; });
    for (const bool coherent : {false, true}) bare_modes[coherent].Measure([&] { occluded = bare_loop.Run(coherent); });
  }
  const bool coherent_faster = bare_modes[1].cpu_s < bare_modes[0].cpu_s;
  const Timing& bare = bare_modes[coherent_faster];
  std::printf("%s, %d views: evaluation %lld rays in %.3f s wall / %.3f s CPU: %.2f Mrays/s\n", name,
              ratio_plan.NumViewpoints(), static_cast<long long>(eval_rays), eval.wall_s, eval.cpu_s,
              eval_rays / eval.wall_s / 1e6);
  std::printf("%s, %d views: bare rtcOccluded16 loop (%s traversal) over the same %zu rays (%zu occluded): "
              "%.3f s wall / %.3f s CPU: %.2f Mrays/s\n",
              name, ratio_plan.NumViewpoints(), coherent_faster ? "coherent" : "default", rays.size(), occluded,
              bare.wall_s, bare.cpu_s, rays.size() / bare.wall_s / 1e6);
  std::printf("%s: bare CPU time with Embree's default traversal %.3f s, coherent %.3f s; the evaluation's "
              "packets that suit the coherent traversal measured faster in %s mode\n",
              name, bare_modes[0].cpu_s, bare_modes[1].cpu_s, caster.OcclusionUsesCoherent() ? "coherent" : "default");
  std::printf("%s: ratio evaluation / bare: %.3f by wall time, %.3f by CPU time (goal >= 0.7)\n", name,
              bare.wall_s / eval.wall_s, bare.cpu_s / eval.cpu_s);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const int rings = argc > 1 ? std::max(2, std::atoi(argv[1])) : kRings;
    const bool profile = argc > 2 && std::string(argv[2]) == "profile";
    const bool profile_tower = argc > 2 && std::string(argv[2]) == "profile-tower";
    const std::filesystem::path assets =
        argc > 2 && !profile && !profile_tower ? std::filesystem::path(argv[2])
                             : std::filesystem::path(__FILE__).parent_path().parent_path() / "assets";

    auto start = std::chrono::steady_clock::now();
    const nook::Mesh mesh = MakeTower();
    const nook::Camera camera = nook::CameraPreset("dji_p4rtk");
    const nook::Plan plan = MakeRingPlan(mesh, camera, 0.003, rings);
    if (profile) {  // only the per-view loop, for perf
      nook::evaluation::EvaluateOptions options;
      options.show_progress = false;
      const nook::evaluation::EvaluateOptions resolved = nook::evaluation::ResolveOptions(plan, options);
      const nook::evaluation::SurfaceModel model = nook::evaluation::BuildSurfaceModel(mesh, resolved.spec.samples_per_m2);
      const nook::RayCaster caster(mesh);
      for (int repetition = 0; repetition < 5; ++repetition) nook::evaluation::ObserveViews(plan, caster, model, resolved);
      return 0;
    }

    // The bundled tower mission first, so that its peak memory is its own.
    const nook::Mission mission = nook::LoadMission(assets / "tower" / "mission.json");
    const nook::Mesh tower = nook::LoadMesh(mission.proxy.path, {mission.proxy.up, mission.proxy.unit_scale});
    // nook's own plan for it (strips and gap filling), as `nook plan` makes it.
    const nook::Plan tower_plan = nook::refinement::PlanAndRefine(mission, tower, nook::RayCaster(tower));
    nook::evaluation::EvaluateOptions tower_options;
    tower_options.spec = mission.evaluation;
    if (profile_tower) {  // only the tower mission's per-view loop, for perf
      tower_options.show_progress = false;
      const nook::evaluation::EvaluateOptions resolved = nook::evaluation::ResolveOptions(tower_plan, tower_options);
      const nook::evaluation::SurfaceModel model = nook::evaluation::BuildSurfaceModel(tower, resolved.spec.samples_per_m2);
      nook::RayCaster caster(tower);
      const std::string policy = argc > 3 ? argv[3] : "auto";
      caster.SetCoherentOcclusion(policy == "never"    ? nook::CoherentTraversal::kNever
                                  : policy == "always" ? nook::CoherentTraversal::kAlways
                                                       : nook::CoherentTraversal::kAuto);
      const double cpu_start = CpuSeconds();
      for (int repetition = 0; repetition < 100; ++repetition) {
        nook::evaluation::ObserveViews(tower_plan, caster, model, resolved);
      }
      std::printf("100 evaluations of the tower mission (policy %s): %.2f s CPU\n", policy.c_str(),
                  CpuSeconds() - cpu_start);
      return 0;
    }
    RunScene("tower mission", tower_plan, tower_plan, tower, mission.objects, tower_options);

    std::printf("1M tower: built in %.2f s (P4 RTK, GSD 3 mm, stand-off %.2f m)\n", Seconds(start), plan.stand_off_m);
    nook::Plan first = plan;  // the ratio on the first views: their rays fit in memory
    first.strips.resize(std::min<size_t>(plan.strips.size(), kBareViews / kViewsPerRing));
    RunScene("1M tower", plan, first, mesh, {}, {});
    std::printf("peak memory of the process with the ratio's runs: %.1f MiB\n", PeakMemoryMiB());
    return 0;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "bench_evaluation: %s\n", error.what());
    return 1;
  }
}
