// Which views see which triangles, and at what effective GSD: the per-(sample, view) tests of the
// evaluation, streamed one view at a time (docs/evaluation.md "Visibility").
//
// A sample (surface_samples.h) is seen by a view when all of these hold:
//   in range     min_range_m <= |C - X| <= max_range_m (C: camera centre, X: the sample);
//   front-facing the triangle's normal points to the camera side of its plane;
//   in the image Camera::Project (distortion included) lands inside [0,W) x [0,H), in front (z > 0);
//   incidence    angle(normal, C - X) <= max_incidence_deg;
//   unoccluded   no triangle on the segment from X + surface_offset_m * normal to C
//                (RayCaster::OccludedBatch on float rays relative to the mesh origin, ending 1e-4
//                of that distance short of C).
// Each sample is a surface element (surface_samples.h): coverage is decided per element, so an
// observation records which of a triangle's samples the view sees, and which of those it sees at
// the GSD limit (the sample's own GSD, 1 / sqrt(magnification)). The observation's effective GSD
// is sqrt(A_world / A_image_px) over the seen samples, A_image_px from the exact local Jacobian of
// the projection (distortion included) at each sample.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "core/camera.h"
#include "core/pose.h"
#include "core/ray_caster.h"
#include "evaluation/surface_samples.h"

namespace nook::evaluation {

struct VisibilityOptions {
  double max_incidence_deg = 70.0;   // EvaluationSpec::max_incidence_deg
  // A seen sample is "at the GSD" in a view when its own GSD is at most this (Evaluate sets
  // (1 + gsd_tolerance) x target GSD; infinite: every seen sample is).
  double gsd_limit_m = std::numeric_limits<double>::infinity();
  double min_range_m = 0.05;         // nearer samples are not seen (lens minimum focus distance)
  double max_range_m = std::numeric_limits<double>::infinity();  // Evaluate sets 10 x stand-off
  double surface_offset_m = 0.005;   // occlusion rays start this far off the surface (float BVH)
  int clusters_per_task = 16;        // TBB work unit: at most 16 clusters of 64 triangles (fewer on small meshes)
  // Called with every batch of occlusion rays, as traced (local float frame of the mesh, see
  // RayCaster::OccludedBatch), for benchmarks; concurrently from several threads.
  std::function<void(const LocalRayBatch&)> ray_observer;
};

// Observation::masks of a triangle whose every sample the view sees at the GSD limit, and of
// every one-sample triangle (its sample is at the GSD when gsd_m <= the limit).
constexpr uint32_t kWholeTriangle = UINT32_MAX;

// One (triangle, view) pair where the view sees at least one of the triangle's samples.
struct Observation {
  uint32_t triangle = 0;
  uint32_t view = 0;          // global index of the view in Plan::Viewpoints() order
  float gsd_m = 0.0f;         // effective GSD of the triangle in this view, over its seen samples
  float cos_incidence = 0.0f; // cos angle(normal, camera centre - triangle centroid)
  // kWholeTriangle, or where ObservationLog::sample_masks holds two bit sets of MaskWords(k)
  // words each: the samples seen, then the samples seen at the GSD limit (bit j: sample j).
  uint32_t masks = kWholeTriangle;
};

// 64-bit words of one sample bit set of a triangle with k x k samples.
inline int MaskWords(int samples_per_side) { return (samples_per_side * samples_per_side + 63) / 64; }

// Everything the views of one evaluation (or one shard of it) produced.
struct ObservationLog {
  std::vector<Observation> observations;  // view by view, ascending view index
  std::vector<uint64_t> sample_masks;     // the bit sets that observations' `masks` point into
  std::vector<uint16_t> oblique_views;    // per triangle: views rejected only by incidence
  int64_t rays = 0;                       // occlusion rays traced
  int64_t samples_tested = 0;             // samples projected (after cluster and triangle culling)
  int views = 0;                          // views evaluated
};

// Whether the view of `o` sees sample j of its triangle (k samples per side), and sees it at the
// GSD limit (the one the log was traced with, VisibilityOptions::gsd_limit_m; a one-sample
// triangle's is tested here against `gsd_limit_m`, the same value).
struct SampleSight {
  bool seen = false, at_gsd = false;
};
inline SampleSight SightOf(const ObservationLog& log, const Observation& o, int k, int j, double gsd_limit_m) {
  if (o.masks == kWholeTriangle) return {true, k > 1 || o.gsd_m <= gsd_limit_m};
  const uint64_t* seen = log.sample_masks.data() + o.masks;
  const uint64_t bit = uint64_t{1} << (j & 63);
  return {(seen[j >> 6] & bit) != 0, (seen[MaskWords(k) + (j >> 6)] & bit) != 0};
}

// Evaluates views against a mesh. Thread-safe after construction except EvaluateView(s), which use
// internal scratch: call them from one thread at a time (they parallelise internally with TBB).
class VisibilityEvaluator {
 public:
  // All references must outlive the evaluator. `model` must be BuildSurfaceModel(caster.mesh()).
  VisibilityEvaluator(const RayCaster& caster, const SurfaceModel& model, const Camera& camera,
                      const VisibilityOptions& options);
  ~VisibilityEvaluator();

  // Appends the view's observations to `log` (results do not depend on the thread count).
  void EvaluateView(const CameraPose& pose, uint32_t view_index, ObservationLog* log);
  // The same for many views, indices first_view_index, first_view_index + 1, ...: the same log as
  // one EvaluateView after another. Views go through in groups of a few, one parallel loop each,
  // and a group's merge into the log overlaps the next group's work; `on_views_done(n)` is called
  // (on this thread) after each group with its number of views, for progress.
  void EvaluateViews(std::span<const CameraPose> poses, uint32_t first_view_index, ObservationLog* log,
                     const std::function<void(int)>& on_views_done = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nook::evaluation
