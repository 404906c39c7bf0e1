#include "core/ray_caster.h"

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <string>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <pmmintrin.h>
#include <xmmintrin.h>
#endif

#include "core/error.h"

namespace nook {
namespace {

// Rays per TBB task: large enough to amortise scheduling, small enough to balance two or more cores.
constexpr size_t kChunkRays = 4096;
constexpr int kPacketSize = 16;
constexpr unsigned kAllMask = 0xFFFFFFFFu;  // Debian's Embree has ray masks: mask 0 misses everything
// Embree's coherent (frustum) packet traversal is ~2.5x faster than its default one on packets of
// nearly parallel rays from nearby origins (neighbouring pixels of a camera, or their surface points
// traced back to a camera) and ~2x slower on scattered rays, so it is chosen per packet: all
// directions within this angle (radians, as a sine) of the first ray's, all origins within this
// fraction of the model's diagonal per axis. 16 pixels of a 1080p camera span ~0.01 rad.
constexpr float kCoherentDirectionSpread = 0.05f;
constexpr float kCoherentOriginExtentRatio = 0.02f;

// Which traversal occlusion packets that suit Embree's coherent mode (IsCoherent) take. The coherent
// mode is faster on one CPU and slower on another for the same rays (the bundled tower mission's
// evaluation: 15 % faster on one x86 machine, 10 % slower on an AMD EPYC), so it is measured, not
// assumed: every kPeriodPackets packets, calls time their first suitable packets in both modes
// alternately until each mode has kTimedPerMode timings, and the faster is kept until the next
// round. The coherent side's timing includes the IsCoherent test, which the default mode then
// skips. Only the speed depends on this: an occlusion test gives the same answer in both modes
// (tested). Relaxed atomics: a race can only blur a decision, never change a result.
class CoherenceTuner {
 public:
  static constexpr uint64_t kPeriodPackets = uint64_t{1} << 17;  // ~2M rays between rounds
  static constexpr uint64_t kTimedPerMode = 1024;
  static constexpr int kTimedPerCall = 64;
  static constexpr int64_t kOutlierNs = 50000;  // a packet takes ~1 us: longer was preempted

  // One batch's use of the tuner, on one thread.
  class Call {
   public:
    explicit Call(CoherenceTuner& tuner)
        : tuner_(tuner),
          policy_(tuner.policy_.load(std::memory_order_relaxed)),
          coherent_(tuner.coherent_.load(std::memory_order_relaxed) != 0),
          timing_(policy_ == CoherentTraversal::kAuto &&
                  tuner.packets_.load(std::memory_order_relaxed) >= tuner.round_start_.load(std::memory_order_relaxed)),
          parity_(timing_ ? static_cast<int>(tuner.calls_.fetch_add(1, std::memory_order_relaxed) & 1) : 0) {}
    Call(const Call&) = delete;
    Call& operator=(const Call&) = delete;
    ~Call() { tuner_.Finish(*this); }

    // The mode of the next packet: true for coherent. `suits()` is IsCoherent for the packet.
    template <typename Suits>
    bool Coherent(Suits&& suits) {
      ++packets_;
      if (policy_ == CoherentTraversal::kNever) return false;
      if (policy_ == CoherentTraversal::kAlways) return suits();
      if (!timing_ || timed_ >= kTimedPerCall) return coherent_ && suits();
      const auto before = std::chrono::steady_clock::now();
      if (!suits()) return false;
      mode_ = (timed_ + parity_) & 1;
      start_ = mode_ == 1 ? before : std::chrono::steady_clock::now();
      return mode_ == 1;
    }
    // After the packet's traversal.
    void Traced() {
      if (mode_ < 0) return;
      const int64_t ns =
          std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start_).count();
      if (ns < kOutlierNs) ns_[mode_] += ns, ++count_[mode_];
      ++timed_;
      mode_ = -1;
    }

   private:
    friend class CoherenceTuner;
    CoherenceTuner& tuner_;
    const CoherentTraversal policy_;
    const bool coherent_;
    const bool timing_;
    const int parity_;  // which mode a call times first, alternating between calls
    uint64_t packets_ = 0;
    int timed_ = 0;
    int mode_ = -1;  // of the packet being timed: 0 default, 1 coherent
    std::chrono::steady_clock::time_point start_;
    uint64_t ns_[2] = {0, 0}, count_[2] = {0, 0};
  };

  void SetPolicy(CoherentTraversal policy) { policy_.store(policy, std::memory_order_relaxed); }
  bool UsesCoherent() const { return coherent_.load(std::memory_order_relaxed) != 0; }

 private:
  void Finish(const Call& call) {
    const uint64_t packets = packets_.fetch_add(call.packets_, std::memory_order_relaxed) + call.packets_;
    if (call.timed_ == 0) return;
    for (int m = 0; m < 2; ++m) {
      ns_[m].fetch_add(call.ns_[m], std::memory_order_relaxed);
      count_[m].fetch_add(call.count_[m], std::memory_order_relaxed);
    }
    if (count_[0].load(std::memory_order_relaxed) < kTimedPerMode ||
        count_[1].load(std::memory_order_relaxed) < kTimedPerMode) {
      return;
    }
    const uint64_t n0 = count_[0].exchange(0, std::memory_order_relaxed);
    const uint64_t n1 = count_[1].exchange(0, std::memory_order_relaxed);
    const uint64_t t0 = ns_[0].exchange(0, std::memory_order_relaxed);
    const uint64_t t1 = ns_[1].exchange(0, std::memory_order_relaxed);
    // Mean time per packet, coherent against default, without a division.
    if (n0 > 0 && n1 > 0) coherent_.store(t1 * n0 < t0 * n1 ? 1 : 0, std::memory_order_relaxed);
    round_start_.store(packets + kPeriodPackets, std::memory_order_relaxed);
  }

  std::atomic<CoherentTraversal> policy_{CoherentTraversal::kAuto};
  std::atomic<int> coherent_{1};          // the mode in use between rounds (coherent until measured)
  std::atomic<uint64_t> packets_{0};      // occlusion packets traced so far
  std::atomic<uint64_t> round_start_{0};  // the packet count from which calls time packets
  std::atomic<uint64_t> calls_{0};        // timing calls so far, for their parity
  std::atomic<uint64_t> ns_[2] = {0, 0}, count_[2] = {0, 0};  // this round's timings per mode
};

// FTZ/DAZ for the scope of a trace (Embree runs markedly slower on denormals), restoring the
// caller's mode afterwards so that its double arithmetic is not flushed behind its back.
class ScopedFlushDenormals {
 public:
#if defined(__x86_64__) || defined(__i386__)
  ScopedFlushDenormals() : csr_(_mm_getcsr()) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
  ~ScopedFlushDenormals() { _mm_setcsr(csr_); }

 private:
  unsigned csr_;
#endif
};

const char* EmbreeErrorName(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "unrecognised error code";
}

// Float bounds that never widen [t_near, t_far]: reported t then lies inside the double interval.
float RoundUpToFloat(double x) {
  const float f = static_cast<float>(x);
  return static_cast<double>(f) < x ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}
float RoundDownToFloat(double x) {
  const float f = static_cast<float>(x);
  return static_cast<double>(f) > x ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}

// Software prefetch of the cache lines of [begin, end): hides the latency of the streamed batch arrays.
template <int kForWrite, typename T>
void Prefetch(const T* begin, const T* end) {
  constexpr uintptr_t kLine = 64;
  const uintptr_t last = reinterpret_cast<uintptr_t>(end);
  for (uintptr_t line = reinterpret_cast<uintptr_t>(begin) & ~(kLine - 1); line < last; line += kLine) {
    __builtin_prefetch(reinterpret_cast<const void*>(line), kForWrite);
  }
}

// Closest point to p on segment [a, b].
Eigen::Vector3d ClosestPointOnSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                      const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double length2 = ab.squaredNorm();
  if (length2 <= 0) return a;
  return a + std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) * ab;
}

// Closest point to p on triangle abc: Voronoi-region tests of Ericson, "Real-Time Collision
// Detection" (2005), section 5.1.5, with a fallback to the edges for degenerate triangles.
Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;  // vertex region a
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;  // vertex region b
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;  // edge ab
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;  // vertex region c
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;  // edge ac
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {  // edge bc
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double sum = va + vb + vc;  // = |ab x ac|^2 > 0 unless the triangle is degenerate
  if (!(sum > 0)) {  // degenerate: the closest of the three edges
    const Eigen::Vector3d ab_point = ClosestPointOnSegment(p, a, b), bc_point = ClosestPointOnSegment(p, b, c);
    const Eigen::Vector3d closer = (ab_point - p).squaredNorm() <= (bc_point - p).squaredNorm() ? ab_point : bc_point;
    const Eigen::Vector3d ca_point = ClosestPointOnSegment(p, c, a);
    return (closer - p).squaredNorm() <= (ca_point - p).squaredNorm() ? closer : ca_point;
  }
  return a + ab * (vb / sum) + ac * (vc / sum);  // face interior
}

// Directions for the parity test of IsInside: irrational-looking, none along an axis or a cube
// diagonal, so that one ray grazing an edge of an axis-aligned model is outvoted by the others.
const std::array<Eigen::Vector3d, 5>& InsideTestDirections() {
  static const std::array<Eigen::Vector3d, 5> kDirections = {
      Eigen::Vector3d(0.4254, 0.2681, 0.8644).normalized(),
      Eigen::Vector3d(-0.7320, 0.5377, 0.4183).normalized(),
      Eigen::Vector3d(0.1867, -0.8862, 0.4238).normalized(),
      Eigen::Vector3d(-0.3115, -0.3737, -0.8735).normalized(),
      Eigen::Vector3d(0.8531, 0.4112, -0.3213).normalized()};
  return kDirections;
}

}  // namespace

struct RayCaster::Impl {
  Mesh mesh;
  // Embree reads the last element of a shared buffer with a 16-byte load: one padding element each.
  std::vector<float> vertices;
  std::vector<uint32_t> indices;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::mutex error_mutex;
  std::string last_error;  // message of Embree's error callback, for the exception
  // Packets whose origins lie within this extent (and whose directions are nearly parallel) take
  // Embree's coherent (frustum) traversal; see IsCoherent.
  float coherent_origin_extent = 0.0f;
  // For occlusion, whether such packets take it after all (intersection: always; its closest hit
  // may move by rounding between the modes, and renders must not depend on timing).
  mutable CoherenceTuner occlusion_tuner;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    if (scene != nullptr) rtcReleaseScene(scene);
    if (device != nullptr) rtcReleaseDevice(device);
  }

  static void OnError(void* user_ptr, RTCError code, const char* message) {
    auto* impl = static_cast<Impl*>(user_ptr);
    const std::lock_guard<std::mutex> lock(impl->error_mutex);
    impl->last_error = std::string(EmbreeErrorName(code)) + (message != nullptr ? ": " : "") +
                       (message != nullptr ? message : "");
  }

  void ThrowOnError(const char* step) {
    const RTCError code = rtcGetDeviceError(device);
    if (code == RTC_ERROR_NONE) return;
    const std::lock_guard<std::mutex> lock(error_mutex);
    throw Error(std::string("Embree failed to ") + step + ": " +
                (last_error.empty() ? EmbreeErrorName(code) : last_error));
  }

  void Build() {
    device = rtcNewDevice(nullptr);
    if (device == nullptr) {
      throw Error(std::string("Embree failed to create a device: ") + EmbreeErrorName(rtcGetDeviceError(nullptr)));
    }
    rtcSetDeviceErrorFunction(device, &Impl::OnError, this);
    scene = rtcNewScene(device);
    ThrowOnError("create a scene");
    const size_t num_vertices = mesh.positions.size();
    const size_t num_triangles = mesh.triangles.size();
    if (num_triangles > 0) {
      vertices.resize(3 * num_vertices + 1, 0.0f);
      for (size_t i = 0; i < num_vertices; ++i) {
        std::copy_n(mesh.positions[i].data(), 3, &vertices[3 * i]);
      }
      indices.resize(3 * num_triangles + 1, 0u);
      for (size_t t = 0; t < num_triangles; ++t) {
        for (int k = 0; k < 3; ++k) {
          const int index = mesh.triangles[t][k];
          NOOK_CHECK(index >= 0 && static_cast<size_t>(index) < num_vertices)
              << "triangle " << t << " refers to vertex " << index << " of " << num_vertices;
          indices[3 * t + k] = static_cast<uint32_t>(index);
        }
      }
      RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, vertices.data(), 0,
                                 3 * sizeof(float), num_vertices);
      rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, indices.data(), 0,
                                 3 * sizeof(uint32_t), num_triangles);
      rtcCommitGeometry(geometry);
      rtcAttachGeometry(scene, geometry);  // geomID 0: the only geometry
      rtcReleaseGeometry(geometry);
      ThrowOnError("create the triangle geometry");
    }
    if (num_vertices > 0) {
      Eigen::AlignedBox3f bounds;
      for (const Eigen::Vector3f& p : mesh.positions) bounds.extend(p);
      coherent_origin_extent = kCoherentOriginExtentRatio * bounds.diagonal().norm();
    }
    rtcCommitScene(scene);  // an empty scene is valid: every ray misses
    ThrowOnError("build the BVH");
  }

  // Writes the ray in Embree's frame (relative to the mesh origin, float) into one RTCRay.
  void ToEmbree(const Ray& ray, RTCRay* out) const {
    const Eigen::Vector3d origin = ray.origin_m - mesh.origin_m;
    out->org_x = static_cast<float>(origin.x());
    out->org_y = static_cast<float>(origin.y());
    out->org_z = static_cast<float>(origin.z());
    out->dir_x = static_cast<float>(ray.direction.x());
    out->dir_y = static_cast<float>(ray.direction.y());
    out->dir_z = static_cast<float>(ray.direction.z());
    out->tnear = std::max(0.0f, RoundUpToFloat(ray.t_near));
    out->tfar = RoundDownToFloat(ray.t_far);
    out->time = 0.0f;
    out->mask = kAllMask;
    out->id = 0;
    out->flags = 0;
  }

  // Fills a packet with rays[0, active) and inactive lanes after them, and `valid` to match.
  // Per-packet constants are written in whole-packet loops, which compile to vector stores.
  template <typename RayK>
  void LoadPacket(const Ray* rays, int active, int* valid, RayK* out) const {
    for (int i = 0; i < kPacketSize; ++i) {
      valid[i] = i < active ? -1 : 0;
      out->time[i] = 0.0f;
      out->mask[i] = kAllMask;
      out->id[i] = 0;
      out->flags[i] = 0;
    }
    const Eigen::Vector3d mesh_origin = mesh.origin_m;
    for (int i = 0; i < active; ++i) {
      const Ray& ray = rays[i];
      const Eigen::Vector3d origin = ray.origin_m - mesh_origin;
      out->org_x[i] = static_cast<float>(origin.x());
      out->org_y[i] = static_cast<float>(origin.y());
      out->org_z[i] = static_cast<float>(origin.z());
      out->dir_x[i] = static_cast<float>(ray.direction.x());
      out->dir_y[i] = static_cast<float>(ray.direction.y());
      out->dir_z[i] = static_cast<float>(ray.direction.z());
      out->tnear[i] = std::max(0.0f, RoundUpToFloat(ray.t_near));
      out->tfar[i] = RoundDownToFloat(ray.t_far);
    }
    for (int i = active; i < kPacketSize; ++i) {  // well-defined values that can never hit
      out->org_x[i] = out->org_y[i] = out->org_z[i] = 0.0f;
      out->dir_x[i] = out->dir_y[i] = 0.0f;
      out->dir_z[i] = 1.0f;
      out->tnear[i] = 0.0f;
      out->tfar[i] = -std::numeric_limits<float>::infinity();
    }
  }

  static void ToHit(const Ray& ray, float t, unsigned triangle, float u, float v, float ng_x, float ng_y,
                    float ng_z, RayHit* hit) {
    hit->hit = true;
    hit->t = t;
    hit->triangle = static_cast<int>(triangle);
    hit->u = u;
    hit->v = v;
    hit->point_m = ray.origin_m + hit->t * ray.direction;
    // Embree's unnormalised Ng follows the right-hand rule on the winding, like Mesh::FaceNormal, and
    // costs no vertex fetch; it is never zero, as Embree reports no hits on degenerate triangles.
    const Eigen::Vector3d ng(ng_x, ng_y, ng_z);
    hit->normal = ng / ng.norm();
  }

  static void InitContexts(RTCIntersectContext contexts[2]) {
    rtcInitIntersectContext(&contexts[0]);
    rtcInitIntersectContext(&contexts[1]);
    contexts[1].flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  }

  // Whether the first `active` lanes of a packet suit Embree's coherent traversal: every direction
  // within kCoherentDirectionSpread (sine of the angle) of lane 0's and every origin within
  // coherent_origin_extent of lane 0's, per axis. No square roots, so that it costs little next to
  // the traversal. A zero or non-finite lane 0 takes the default path, which handles such rays per ray.
  template <typename RayK>
  bool IsCoherent(const RayK& packet, int active) const {
    const float x0 = packet.dir_x[0], y0 = packet.dir_y[0], z0 = packet.dir_z[0];
    const float ox = packet.org_x[0], oy = packet.org_y[0], oz = packet.org_z[0];
    const float length0 = x0 * x0 + y0 * y0 + z0 * z0;
    const float spread2 = kCoherentDirectionSpread * kCoherentDirectionSpread * length0;
    const float extent = coherent_origin_extent;
    // Comparisons with NaN are false, so a non-finite lane makes the packet incoherent.
    int coherent = (length0 > 0.0f) & (length0 < std::numeric_limits<float>::infinity());
    for (int i = 0; i < active; ++i) {
      const float x = packet.dir_x[i], y = packet.dir_y[i], z = packet.dir_z[i];
      const float cx = y * z0 - z * y0, cy = z * x0 - x * z0, cz = x * y0 - y * x0;  // |d x d0|^2
      const float length2 = x * x + y * y + z * z;
      const float dot = x * x0 + y * y0 + z * z0;
      coherent &= (cx * cx + cy * cy + cz * cz <= spread2 * length2) & (dot > 0.0f) &
                  (std::abs(packet.org_x[i] - ox) <= extent) & (std::abs(packet.org_y[i] - oy) <= extent) &
                  (std::abs(packet.org_z[i] - oz) <= extent);
    }
    return coherent != 0;
  }

  void IntersectChunk(const Ray* rays, size_t count, RayHit* hits) const {
    [[maybe_unused]] const ScopedFlushDenormals flush;
    RTCIntersectContext contexts[2];  // [0] default (incoherent), [1] coherent
    InitContexts(contexts);
    for (size_t begin = 0; begin < count; begin += kPacketSize) {
      const int active = static_cast<int>(std::min<size_t>(kPacketSize, count - begin));
      alignas(64) int valid[kPacketSize];
      alignas(64) RTCRayHit16 packet;
      LoadPacket(rays + begin, active, valid, &packet.ray);
      for (int i = 0; i < kPacketSize; ++i) {
        packet.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        packet.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
      }
      // Input and output stream through memory: fetch them while Embree traverses.
      Prefetch<0>(rays + std::min(count, begin + kPacketSize), rays + std::min(count, begin + 2 * kPacketSize));
      Prefetch<1>(hits + begin, hits + begin + active);
      rtcIntersect16(valid, scene, &contexts[IsCoherent(packet.ray, active)], &packet);
      for (int i = 0; i < active; ++i) {
        RayHit& hit = hits[begin + i];
        if (packet.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
          hit = RayHit();
        } else {
          ToHit(rays[begin + i], packet.ray.tfar[i], packet.hit.primID[i], packet.hit.u[i], packet.hit.v[i],
                packet.hit.Ng_x[i], packet.hit.Ng_y[i], packet.hit.Ng_z[i], &hit);
        }
      }
    }
  }

  void OccludedChunk(const Ray* rays, size_t count, uint8_t* occluded) const {
    [[maybe_unused]] const ScopedFlushDenormals flush;
    RTCIntersectContext contexts[2];
    InitContexts(contexts);
    CoherenceTuner::Call tuning(occlusion_tuner);
    for (size_t begin = 0; begin < count; begin += kPacketSize) {
      const int active = static_cast<int>(std::min<size_t>(kPacketSize, count - begin));
      alignas(64) int valid[kPacketSize];
      alignas(64) RTCRay16 packet;
      LoadPacket(rays + begin, active, valid, &packet);
      Prefetch<0>(rays + std::min(count, begin + kPacketSize), rays + std::min(count, begin + 2 * kPacketSize));
      rtcOccluded16(valid, scene, &contexts[tuning.Coherent([&] { return IsCoherent(packet, active); })], &packet);
      tuning.Traced();
      // Embree marks an occluded ray by setting tfar to -inf.
      for (int i = 0; i < active; ++i) occluded[begin + i] = packet.tfar[i] == -std::numeric_limits<float>::infinity();
    }
  }

  // OccludedChunk for rays in the local float frame: the per-packet constants are written once, the
  // coordinates are copied 16 at a time (no conversion), so the loop costs little next to Embree.
  void OccludedLocalChunk(const LocalRayBatch& rays, size_t first, size_t count, uint8_t* occluded) const {
    [[maybe_unused]] const ScopedFlushDenormals flush;
    RTCIntersectContext contexts[2];
    InitContexts(contexts);
    CoherenceTuner::Call tuning(occlusion_tuner);
    alignas(64) int valid[kPacketSize];
    alignas(64) RTCRay16 packet;
    for (int i = 0; i < kPacketSize; ++i) {  // Embree writes only tfar of an occlusion packet
      packet.tnear[i] = 0.0f;
      packet.time[i] = 0.0f;
      packet.mask[i] = kAllMask;
      packet.id[i] = 0;
      packet.flags[i] = 0;
    }
    const float* sources[7] = {rays.origin_x.data(),    rays.origin_y.data(),    rays.origin_z.data(),
                               rays.direction_x.data(), rays.direction_y.data(), rays.direction_z.data(),
                               rays.t_far.data()};
    float* targets[7] = {packet.org_x, packet.org_y, packet.org_z, packet.dir_x, packet.dir_y, packet.dir_z, packet.tfar};
    const size_t end = first + count;
    for (size_t begin = first; begin < end; begin += kPacketSize) {
      const int active = static_cast<int>(std::min<size_t>(kPacketSize, end - begin));
      for (int k = 0; k < 7; ++k) std::copy_n(sources[k] + begin, active, targets[k]);
      for (int i = 0; i < active; ++i) valid[i] = packet.tfar[i] >= 0.0f ? -1 : 0;
      for (int i = active; i < kPacketSize; ++i) {  // well-defined values that can never hit
        valid[i] = 0;
        packet.org_x[i] = packet.org_y[i] = packet.org_z[i] = 0.0f;
        packet.dir_x[i] = packet.dir_y[i] = 0.0f;
        packet.dir_z[i] = 1.0f;
        packet.tfar[i] = -std::numeric_limits<float>::infinity();
      }
      rtcOccluded16(valid, scene, &contexts[tuning.Coherent([&] { return IsCoherent(packet, active); })], &packet);
      tuning.Traced();
      for (int i = 0; i < active; ++i) {
        occluded[begin + i] = (valid[i] != 0) & (packet.tfar[i] == -std::numeric_limits<float>::infinity());
      }
    }
  }

  // Number of surface crossings along `ray` (t_far = infinity), re-tracing from just past each hit.
  // A second triangle at exactly the same float t (a shared edge) is skipped: an edge counts once.
  int CountCrossings(Ray ray) const {
    constexpr int kMaxCrossings = 1 << 20;  // guards against a pathological endless loop
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    int crossings = 0;
    for (; crossings < kMaxCrossings; ++crossings) {
      alignas(16) RTCRayHit ray_hit;
      ToEmbree(ray, &ray_hit.ray);
      ray_hit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      ray_hit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &context, &ray_hit);
      if (ray_hit.hit.geomID == RTC_INVALID_GEOMETRY_ID) break;
      ray.t_near = std::nextafter(ray_hit.ray.tfar, std::numeric_limits<float>::infinity());  // exact in float
    }
    return crossings;
  }
};

namespace {

struct PointQueryState {
  const Mesh* mesh = nullptr;
  Eigen::Vector3d point_local;  // query point relative to mesh.origin_m, exact
  double query_error = 0.0;     // |float query point - point_local|, added to the radius Embree sees
  double best_distance = std::numeric_limits<double>::infinity();
  int best_triangle = -1;
  Eigen::Vector3d best_point_local = Eigen::Vector3d::Zero();
};

// Called by rtcPointQuery for every triangle whose bounds overlap the query sphere.
bool PointQueryCallback(RTCPointQueryFunctionArguments* args) {
  auto* state = static_cast<PointQueryState*>(args->userPtr);
  const Eigen::Vector3i& tri = state->mesh->triangles[args->primID];
  const Eigen::Vector3d closest = ClosestPointOnTriangle(
      state->point_local, state->mesh->positions[tri[0]].cast<double>(),
      state->mesh->positions[tri[1]].cast<double>(), state->mesh->positions[tri[2]].cast<double>());
  const double distance = (closest - state->point_local).norm();
  if (!(distance < state->best_distance)) return false;
  state->best_distance = distance;
  state->best_triangle = static_cast<int>(args->primID);
  state->best_point_local = closest;
  // Shrink the search sphere; Embree tests in float around the rounded query point, so widen a little.
  args->query->radius = RoundUpToFloat(distance + state->query_error);
  return true;
}

}  // namespace

RayCaster::RayCaster(const Mesh& mesh) : impl_(std::make_unique<Impl>()) {
  impl_->mesh = mesh;
  impl_->Build();
}

RayCaster::~RayCaster() = default;
RayCaster::RayCaster(RayCaster&&) noexcept = default;
RayCaster& RayCaster::operator=(RayCaster&&) noexcept = default;

RayHit RayCaster::Intersect(const Ray& ray) const {
  [[maybe_unused]] const ScopedFlushDenormals flush;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  alignas(16) RTCRayHit ray_hit;
  impl_->ToEmbree(ray, &ray_hit.ray);
  ray_hit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  ray_hit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &ray_hit);
  RayHit hit;
  if (ray_hit.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
    Impl::ToHit(ray, ray_hit.ray.tfar, ray_hit.hit.primID, ray_hit.hit.u, ray_hit.hit.v, ray_hit.hit.Ng_x,
                ray_hit.hit.Ng_y, ray_hit.hit.Ng_z, &hit);
  }
  return hit;
}

bool RayCaster::Occluded(const Ray& ray) const {
  [[maybe_unused]] const ScopedFlushDenormals flush;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  alignas(16) RTCRay embree_ray;
  impl_->ToEmbree(ray, &embree_ray);
  rtcOccluded1(impl_->scene, &context, &embree_ray);
  return embree_ray.tfar == -std::numeric_limits<float>::infinity();
}

void RayCaster::IntersectBatch(std::span<const Ray> rays, std::span<RayHit> hits) const {
  NOOK_CHECK(hits.size() == rays.size()) << hits.size() << " hits for " << rays.size() << " rays";
  const size_t num_chunks = (rays.size() + kChunkRays - 1) / kChunkRays;
  tbb::parallel_for(size_t{0}, num_chunks, [&](size_t chunk) {
    const size_t begin = chunk * kChunkRays;
    impl_->IntersectChunk(rays.data() + begin, std::min(kChunkRays, rays.size() - begin), hits.data() + begin);
  });
}

void RayCaster::OccludedBatch(std::span<const Ray> rays, std::span<uint8_t> occluded) const {
  NOOK_CHECK(occluded.size() == rays.size()) << occluded.size() << " results for " << rays.size() << " rays";
  const size_t num_chunks = (rays.size() + kChunkRays - 1) / kChunkRays;
  tbb::parallel_for(size_t{0}, num_chunks, [&](size_t chunk) {
    const size_t begin = chunk * kChunkRays;
    impl_->OccludedChunk(rays.data() + begin, std::min(kChunkRays, rays.size() - begin), occluded.data() + begin);
  });
}

void RayCaster::OccludedBatch(const LocalRayBatch& rays, std::span<uint8_t> occluded) const {
  const size_t count = rays.size();
  NOOK_CHECK(occluded.size() == count) << occluded.size() << " results for " << count << " rays";
  for (const std::span<const float>& array : {rays.origin_x, rays.origin_y, rays.origin_z, rays.direction_x,
                                              rays.direction_y, rays.direction_z}) {
    NOOK_CHECK(array.size() == count) << "ray batch: an array of " << array.size() << " for " << count << " rays";
  }
  if (count <= kChunkRays) {
    impl_->OccludedLocalChunk(rays, 0, count, occluded.data());
    return;
  }
  const size_t num_chunks = (count + kChunkRays - 1) / kChunkRays;
  tbb::parallel_for(size_t{0}, num_chunks, [&](size_t chunk) {
    const size_t begin = chunk * kChunkRays;
    impl_->OccludedLocalChunk(rays, begin, std::min(kChunkRays, count - begin), occluded.data());
  });
}

void RayCaster::SetCoherentOcclusion(CoherentTraversal policy) { impl_->occlusion_tuner.SetPolicy(policy); }

bool RayCaster::OcclusionUsesCoherent() const { return impl_->occlusion_tuner.UsesCoherent(); }

NearestSurface RayCaster::Nearest(const Eigen::Vector3d& point_m, double max_distance_m) const {
  NearestSurface result;
  if (impl_->mesh.triangles.empty() || !(max_distance_m >= 0)) return result;
  [[maybe_unused]] const ScopedFlushDenormals flush;
  PointQueryState state;
  state.mesh = &impl_->mesh;
  state.point_local = point_m - impl_->mesh.origin_m;
  // rtcPointQuery visits triangles within radius; the exact distance decides (ties keep the first).
  alignas(16) RTCPointQuery query;
  query.x = static_cast<float>(state.point_local.x());
  query.y = static_cast<float>(state.point_local.y());
  query.z = static_cast<float>(state.point_local.z());
  query.time = 0.0f;
  state.query_error = (Eigen::Vector3d(query.x, query.y, query.z) - state.point_local).norm();
  query.radius = RoundUpToFloat(max_distance_m + state.query_error);
  // The first candidate must be accepted even when it lies exactly at max_distance_m.
  state.best_distance = std::nextafter(max_distance_m, std::numeric_limits<double>::infinity());
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(impl_->scene, &query, &context, &PointQueryCallback, &state);
  if (state.best_triangle < 0 || state.best_distance > max_distance_m) return result;
  result.found = true;
  result.distance_m = state.best_distance;
  result.triangle = state.best_triangle;
  result.point_m = impl_->mesh.origin_m + state.best_point_local;
  return result;
}

bool RayCaster::IsInside(const Eigen::Vector3d& point_m) const {
  if (impl_->mesh.triangles.empty()) return false;
  [[maybe_unused]] const ScopedFlushDenormals flush;
  int odd_votes = 0;
  const auto& directions = InsideTestDirections();
  for (const Eigen::Vector3d& direction : directions) {
    Ray ray;
    ray.origin_m = point_m;
    ray.direction = direction;
    if (impl_->CountCrossings(ray) % 2 == 1) ++odd_votes;
  }
  return 2 * odd_votes > static_cast<int>(directions.size());
}

const Mesh& RayCaster::mesh() const { return impl_->mesh; }

}  // namespace nook
