// End-to-end throughput of RayCaster's batched queries against a bare Embree loop over the same rays,
// measured in the same run: what the double-precision API and the pimpl cost (goal: nook/bare >= 0.9).
//
// Scene: a ~1M-triangle height field at UTM coordinates. Rays: coherent primary rays of a 1920x1080
// pinhole camera, occlusion rays from every primary hit to a second camera, and (as a control for the
// coherence detection) scattered rays; the occlusion rays also once in the local float SoA form of
// RayCaster::OccludedBatch(LocalRayBatch) that the evaluation uses. The bare loop traces the same
// rays (already in float, relative to the mesh origin) with the same packets and TBB chunks and
// stores only t, triangle and barycentrics; it runs once with Embree's default context and once with
// the COHERENT flag, and the ratio is taken against the faster of the two. Each time is the best of
// several repetitions.
#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <exception>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>
#include <xmmintrin.h>
#include <pmmintrin.h>

#include "bench/bare_embree_scene.h"
#include "core/mesh.h"
#include "core/ray_caster.h"

namespace {

constexpr int kGridQuads = 708;  // 2 * 708^2 = 1,002,528 triangles
constexpr double kGridSize_m = 500.0;
constexpr int kWidth_px = 1920, kHeight_px = 1080;
constexpr double kFocal_px = 1400.0;
constexpr size_t kChunkRays = 4096;  // same chunking as RayCaster
constexpr int kRepetitions = 5;

nook::Mesh MakeTerrain() {
  nook::Mesh mesh;
  mesh.origin_m = Eigen::Vector3d(678000.0, 5403815.0, 300.0);
  mesh.materials.emplace_back();
  mesh.groups.push_back("terrain");
  const int n = kGridQuads;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const double x = kGridSize_m * i / n, y = kGridSize_m * j / n;
      const double z = 6.0 * std::sin(x / 23.0) * std::cos(y / 31.0) + 1.5 * std::sin(x / 3.1 + y / 4.3) +
                       0.3 * std::cos(x * 1.7) * std::sin(y * 2.3);
      mesh.positions.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int v = j * (n + 1) + i;  // counter-clockwise seen from above
      mesh.triangles.emplace_back(v, v + 1, v + n + 2);
      mesh.triangles.emplace_back(v, v + n + 2, v + n + 1);
    }
  }
  mesh.triangle_material.assign(mesh.triangles.size(), 0);
  mesh.triangle_group.assign(mesh.triangles.size(), 0);
  return mesh;
}

// Primary rays of an oblique pinhole camera (pitch -60 deg, looking north), unit directions.
std::vector<nook::Ray> MakePrimaryRays(const Eigen::Vector3d& camera_m) {
  const double pitch = -60.0 * std::numbers::pi / 180.0;
  const Eigen::Vector3d forward(0.0, std::cos(pitch), std::sin(pitch));
  const Eigen::Vector3d right = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d down = forward.cross(right);
  std::vector<nook::Ray> rays;
  rays.reserve(static_cast<size_t>(kWidth_px) * kHeight_px);
  for (int v = 0; v < kHeight_px; ++v) {
    for (int u = 0; u < kWidth_px; ++u) {
      nook::Ray ray;
      ray.origin_m = camera_m;
      ray.direction = (kFocal_px * forward + (u + 0.5 - 0.5 * kWidth_px) * right +
                       (v + 0.5 - 0.5 * kHeight_px) * down).normalized();
      rays.push_back(ray);
    }
  }
  return rays;
}

// Segment rays from each surface point to a second camera: t in [1e-4, 1] of the segment.
std::vector<nook::Ray> MakeOcclusionRays(const std::vector<nook::RayHit>& hits, const Eigen::Vector3d& camera_m) {
  std::vector<nook::Ray> rays;
  rays.reserve(hits.size());
  for (const nook::RayHit& hit : hits) {
    if (!hit.hit) continue;
    nook::Ray ray;
    ray.origin_m = hit.point_m;
    ray.direction = camera_m - hit.point_m;
    ray.t_near = 1e-4;
    ray.t_far = 1.0;
    rays.push_back(ray);
  }
  return rays;
}

// Scattered rays: random origins above the terrain, random downward directions (fixed seed).
std::vector<nook::Ray> MakeScatteredRays(const Eigen::Vector3d& origin_m, size_t count) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<nook::Ray> rays(count);
  for (nook::Ray& ray : rays) {
    ray.origin_m = origin_m + Eigen::Vector3d(kGridSize_m * unit(rng), kGridSize_m * unit(rng), 20 + 100 * unit(rng));
    ray.direction = Eigen::Vector3d(unit(rng) - 0.5, unit(rng) - 0.5, -unit(rng)).normalized();
  }
  return rays;
}

// ---- The bare Embree baseline ----

struct alignas(16) FloatRay {
  float org[3], dir[3], t_near, t_far;
};
struct BareHit {
  float t, u, v;
  unsigned triangle;
};

using nook::bench::BareScene;

// Packet constants in whole-packet loops (vector stores), as RayCaster does.
template <typename RayK>
void LoadPacket(const FloatRay* rays, int active, int* valid, RayK* out) {
  for (int i = 0; i < 16; ++i) {
    valid[i] = i < active ? -1 : 0;
    out->time[i] = 0.0f;
    out->mask[i] = 0xFFFFFFFFu;
    out->id[i] = 0;
    out->flags[i] = 0;
  }
  for (int i = 0; i < 16; ++i) {
    const FloatRay& ray = rays[std::min(i, active - 1)];  // tail lanes repeat the last ray, masked off
    out->org_x[i] = ray.org[0];
    out->org_y[i] = ray.org[1];
    out->org_z[i] = ray.org[2];
    out->dir_x[i] = ray.dir[0];
    out->dir_y[i] = ray.dir[1];
    out->dir_z[i] = ray.dir[2];
    out->tnear[i] = ray.t_near;
    out->tfar[i] = ray.t_far;
  }
}

void BareIntersect(RTCScene scene, RTCIntersectContextFlags flags, const std::vector<FloatRay>& rays,
                   std::vector<BareHit>* hits) {
  const size_t num_chunks = (rays.size() + kChunkRays - 1) / kChunkRays;
  tbb::parallel_for(size_t{0}, num_chunks, [&](size_t chunk) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = flags;
    const size_t chunk_end = std::min(rays.size(), (chunk + 1) * kChunkRays);
    for (size_t begin = chunk * kChunkRays; begin < chunk_end; begin += 16) {
      const int active = static_cast<int>(std::min<size_t>(16, chunk_end - begin));
      alignas(64) int valid[16];
      alignas(64) RTCRayHit16 packet;
      LoadPacket(&rays[begin], active, valid, &packet.ray);
      for (int i = 0; i < 16; ++i) {
        packet.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        packet.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene, &context, &packet);
      for (int i = 0; i < active; ++i) {
        (*hits)[begin + i] = {packet.ray.tfar[i], packet.hit.u[i], packet.hit.v[i], packet.hit.primID[i]};
      }
    }
  });
}

void BareOccluded(RTCScene scene, RTCIntersectContextFlags flags, const std::vector<FloatRay>& rays,
                  std::vector<uint8_t>* occluded) {
  const size_t num_chunks = (rays.size() + kChunkRays - 1) / kChunkRays;
  tbb::parallel_for(size_t{0}, num_chunks, [&](size_t chunk) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = flags;
    const size_t chunk_end = std::min(rays.size(), (chunk + 1) * kChunkRays);
    for (size_t begin = chunk * kChunkRays; begin < chunk_end; begin += 16) {
      const int active = static_cast<int>(std::min<size_t>(16, chunk_end - begin));
      alignas(64) int valid[16];
      alignas(64) RTCRay16 packet;
      LoadPacket(&rays[begin], active, valid, &packet);
      rtcOccluded16(valid, scene, &context, &packet);
      for (int i = 0; i < active; ++i) (*occluded)[begin + i] = packet.tfar[i] < 0.0f;
    }
  });
}

std::vector<FloatRay> ToFloatRays(const std::vector<nook::Ray>& rays, const Eigen::Vector3d& origin_m) {
  std::vector<FloatRay> out(rays.size());
  for (size_t i = 0; i < rays.size(); ++i) {
    const Eigen::Vector3f org = (rays[i].origin_m - origin_m).cast<float>();
    const Eigen::Vector3f dir = rays[i].direction.cast<float>();
    out[i] = {{org.x(), org.y(), org.z()}, {dir.x(), dir.y(), dir.z()}, static_cast<float>(rays[i].t_near),
              static_cast<float>(rays[i].t_far)};
  }
  return out;
}

double Seconds(const std::function<void()>& work) {
  const auto start = std::chrono::steady_clock::now();
  work();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// CPU seconds of this process (all threads): unlike wall time, barely affected by other processes
// sharing the cores, which is the normal state of a shared build machine.
double ProcessCpuSeconds() {
  timespec now;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

struct Times {
  std::vector<double> wall_s, cpu_s;  // best per contender
};

// Best time of kRepetitions for each contender, interleaved so that load from other processes hits
// all alike.
Times BestTimes(const std::vector<std::function<void()>>& contenders) {
  Times best{std::vector<double>(contenders.size(), std::numeric_limits<double>::infinity()),
             std::vector<double>(contenders.size(), std::numeric_limits<double>::infinity())};
  for (int r = 0; r < kRepetitions; ++r) {
    for (size_t c = 0; c < contenders.size(); ++c) {
      const double cpu_start = ProcessCpuSeconds();
      best.wall_s[c] = std::min(best.wall_s[c], Seconds(contenders[c]));
      best.cpu_s[c] = std::min(best.cpu_s[c], ProcessCpuSeconds() - cpu_start);
    }
  }
  return best;
}

struct Row {
  const char* query;
  size_t rays;
  Times times;  // contenders: nook, bare default, bare coherent
  static double Ratio(const std::vector<double>& s) { return std::min(s[1], s[2]) / s[0]; }  // vs faster bare
  double Ratio() const { return Ratio(times.wall_s); }
  double CpuRatio() const { return Ratio(times.cpu_s); }
  double RatioDefault() const { return times.wall_s[1] / times.wall_s[0]; }  // vs default flags
};

void PrintRow(const Row& row) {
  auto mrays = [&](double s) { return row.rays / s * 1e-6; };
  std::printf("%-20s %9zu %10.1f %12.1f %13.1f %7.3f %9.3f\n", row.query, row.rays, mrays(row.times.wall_s[0]),
              mrays(row.times.wall_s[1]), mrays(row.times.wall_s[2]), row.Ratio(), row.CpuRatio());
}

int Run() {
  const nook::Mesh mesh = MakeTerrain();
  const Eigen::Vector3d camera_m = mesh.origin_m + Eigen::Vector3d(250.0, 150.0, 150.0);
  const Eigen::Vector3d second_camera_m = mesh.origin_m + Eigen::Vector3d(330.0, 90.0, 120.0);

  std::unique_ptr<nook::RayCaster> caster;
  const double nook_build_s = Seconds([&] { caster = std::make_unique<nook::RayCaster>(mesh); });
  std::unique_ptr<BareScene> bare;
  const double bare_build_s = Seconds([&] { bare = std::make_unique<BareScene>(mesh); });
  const RTCScene scene = bare->scene;

  const std::vector<nook::Ray> primary = MakePrimaryRays(camera_m);
  std::vector<nook::RayHit> hits(primary.size());
  caster->IntersectBatch(primary, hits);
  const std::vector<nook::Ray> shadow = MakeOcclusionRays(hits, second_camera_m);
  const std::vector<nook::Ray> scattered = MakeScatteredRays(mesh.origin_m, primary.size());
  const std::vector<FloatRay> primary_f = ToFloatRays(primary, mesh.origin_m);
  const std::vector<FloatRay> shadow_f = ToFloatRays(shadow, mesh.origin_m);
  const std::vector<FloatRay> scattered_f = ToFloatRays(scattered, mesh.origin_m);
  std::vector<BareHit> bare_hits(primary.size()), bare_hits_coherent(primary.size());
  std::vector<uint8_t> occluded(shadow.size()), bare_occluded(shadow.size()), bare_occluded_coherent(shadow.size());
  std::vector<nook::RayHit> scattered_hits(scattered.size());
  std::vector<BareHit> scattered_bare_hits(scattered.size());
  // The occlusion rays once more in RayCaster's local float frame, structure of arrays, t from 0
  // (origins moved to t_near): the entry point the evaluation traces through. The bare loops get
  // the very same floats.
  std::array<std::vector<float>, 7> local;
  std::vector<FloatRay> local_f(shadow.size());
  for (size_t i = 0; i < shadow.size(); ++i) {
    const nook::Ray& ray = shadow[i];
    const Eigen::Vector3d origin = ray.origin_m + ray.t_near * ray.direction - mesh.origin_m;
    const float values[7] = {static_cast<float>(origin.x()),        static_cast<float>(origin.y()),
                             static_cast<float>(origin.z()),        static_cast<float>(ray.direction.x()),
                             static_cast<float>(ray.direction.y()), static_cast<float>(ray.direction.z()),
                             static_cast<float>(ray.t_far - ray.t_near)};
    for (int k = 0; k < 7; ++k) local[k].push_back(values[k]);
    local_f[i] = {{values[0], values[1], values[2]}, {values[3], values[4], values[5]}, 0.0f, values[6]};
  }
  const nook::LocalRayBatch local_batch{local[0], local[1], local[2], local[3], local[4], local[5], local[6]};
  std::vector<uint8_t> local_occluded(shadow.size()), bare_local(shadow.size()), bare_local_coherent(shadow.size());
  constexpr RTCIntersectContextFlags kDefault = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  constexpr RTCIntersectContextFlags kCoherent = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;

  const Row rows[] = {
      {"intersect primary", primary.size(),
       BestTimes({[&] { caster->IntersectBatch(primary, hits); },
                  [&] { BareIntersect(scene, kDefault, primary_f, &bare_hits); },
                  [&] { BareIntersect(scene, kCoherent, primary_f, &bare_hits_coherent); }})},
      {"occluded to camera", shadow.size(),
       BestTimes({[&] { caster->OccludedBatch(shadow, occluded); },
                  [&] { BareOccluded(scene, kDefault, shadow_f, &bare_occluded); },
                  [&] { BareOccluded(scene, kCoherent, shadow_f, &bare_occluded_coherent); }})},
      {"intersect scattered", scattered.size(),
       BestTimes({[&] { caster->IntersectBatch(scattered, scattered_hits); },
                  [&] { BareIntersect(scene, kDefault, scattered_f, &scattered_bare_hits); },
                  [&] { BareIntersect(scene, kCoherent, scattered_f, &scattered_bare_hits); }})},
      {"occluded local SoA", shadow.size(),
       BestTimes({[&] { caster->OccludedBatch(local_batch, local_occluded); },
                  [&] { BareOccluded(scene, kDefault, local_f, &bare_local); },
                  [&] { BareOccluded(scene, kCoherent, local_f, &bare_local_coherent); }})},
  };

  // All must have computed the same thing (up to ties between the two triangles of a shared edge).
  size_t num_hits = 0, hit_mismatch = 0, num_occluded = 0, occluded_mismatch = 0;
  for (size_t i = 0; i < hits.size(); ++i) {
    num_hits += hits[i].hit;
    for (const BareHit& bare_hit : {bare_hits[i], bare_hits_coherent[i]}) {
      const bool hit = bare_hit.triangle != RTC_INVALID_GEOMETRY_ID && std::isfinite(bare_hit.t);
      hit_mismatch += hits[i].hit != hit || (hit && hits[i].triangle != static_cast<int>(bare_hit.triangle));
    }
  }
  for (size_t i = 0; i < occluded.size(); ++i) {
    num_occluded += occluded[i];
    occluded_mismatch += (occluded[i] != bare_occluded[i]) + (occluded[i] != bare_occluded_coherent[i]);
    occluded_mismatch += (local_occluded[i] != bare_local[i]) + (local_occluded[i] != bare_local_coherent[i]);
  }

  std::printf("mesh: %d triangles; BVH build nook %.3f s, bare %.3f s; best of %d runs\n", mesh.NumTriangles(),
              nook_build_s, bare_build_s, kRepetitions);
  std::printf("primary rays %zu (%zu hit), occlusion rays %zu (%zu occluded); mismatches vs bare %zu / %zu\n",
              primary.size(), num_hits, shadow.size(), num_occluded, hit_mismatch, occluded_mismatch);
  std::printf("%-20s %9s %10s %12s %13s %7s %9s\n", "Mrays/s", "rays", "nook", "bare default", "bare coherent",
              "ratio", "cpu ratio");
  for (const Row& row : rows) PrintRow(row);
  std::printf("ratio = nook / faster bare (wall time; cpu ratio from process CPU time); against bare with "
              "Embree's default flags: intersect %.3f, occluded %.3f\n",
              rows[0].RatioDefault(), rows[1].RatioDefault());
  std::printf("ratio_intersect: %.3f\nratio_occluded: %.3f\nratio_occluded_local: %.3f\n", rows[0].Ratio(),
              rows[1].Ratio(), rows[3].Ratio());
  // Ties at shared edges may pick either triangle; more than a handful means a real difference.
  return hit_mismatch + occluded_mismatch <= 100 ? 0 : 2;
}

}  // namespace

int main() {
  try {
    return Run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_ray_caster: %s\n", e.what());
    return 1;
  }
}
