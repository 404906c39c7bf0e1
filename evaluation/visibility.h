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
// A view sees a triangle when it sees at least min_visible_fraction of the triangle's samples.
// Its effective GSD in that view is sqrt(A_world / A_image_px) over the seen samples, A_image_px
// from the exact local Jacobian of the projection (distortion included) at each sample.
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
  double min_visible_fraction = 0.5; // of a triangle's samples, for the view to count
  double min_range_m = 0.05;         // nearer samples are not seen (lens minimum focus distance)
  double max_range_m = std::numeric_limits<double>::infinity();  // Evaluate sets 10 x stand-off
  double surface_offset_m = 0.005;   // occlusion rays start this far off the surface (float BVH)
  int clusters_per_task = 16;        // TBB work unit: at most 16 clusters of 64 triangles (fewer on small meshes)
  // Called with every batch of occlusion rays, as traced (local float frame of the mesh, see
  // RayCaster::OccludedBatch), for benchmarks; concurrently from several threads.
  std::function<void(const LocalRayBatch&)> ray_observer;
};

// One (triangle, view) pair where the view sees the triangle.
struct Observation {
  uint32_t triangle = 0;
  uint32_t view = 0;          // global index of the view in Plan::Viewpoints() order
  float gsd_m = 0.0f;         // effective GSD of the triangle in this view
  float cos_incidence = 0.0f; // cos angle(normal, camera centre - triangle centroid)
};

// Everything the views of one evaluation (or one shard of it) produced.
struct ObservationLog {
  std::vector<Observation> observations;  // view by view, ascending view index
  std::vector<uint16_t> oblique_views;    // per triangle: views rejected only by incidence
  int64_t rays = 0;                       // occlusion rays traced
  int64_t samples_tested = 0;             // samples projected (after cluster and triangle culling)
  int views = 0;                          // views evaluated
};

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
