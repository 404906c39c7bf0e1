// Per-triangle metrics from the observations of all views (docs/evaluation.md "Per triangle"):
// view count, best and median effective GSD, min incidence, max parallax, Smith-2018
// reconstructability, and whether the triangle is covered (and if not, why).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "evaluation/surface_samples.h"
#include "evaluation/visibility.h"

namespace nook::evaluation {

// Why a triangle is not covered, checked in this order (the first that applies).
enum class UncoveredReason : uint8_t {
  kCovered = 0,
  kNotSeen,       // no view sees it (outside every image, back-facing, occluded or out of range)
  kTooOblique,    // no view sees it, but some would at a smaller incidence angle
  kGsdTooCoarse,  // seen, but no view reaches (1 + gsd_tolerance) x target GSD
  kSingleView,    // exactly one view at the GSD, min_views > 1
  kTooFewViews,   // 2 .. min_views-1 views at the GSD
  kLowParallax,   // enough views at the GSD, but their largest parallax < min_parallax_deg
};
constexpr int kNumReasons = 7;
const char* UncoveredReasonName(UncoveredReason reason);  // "covered", "not_seen", "too_oblique", ...

struct CoverageCriteria {
  double target_gsd_m = 0.0;      // Requirements::gsd_m
  double gsd_tolerance = 0.25;    // a view counts when its GSD <= (1 + tolerance) x target
  int min_views = 2;
  double min_parallax_deg = 5.0;  // among the counted views; not required when min_views == 1
  double reconstructability_dmax_m = 0.0;  // Smith w2; Evaluate sets 2 x stand-off distance
  int max_pair_views = 64;        // pairwise measures use at most the this many finest views
};

struct TriangleMetrics {
  int views = 0;           // views that see the triangle (overlap)
  int gsd_views = 0;       // of those, views at (1 + tolerance) x target GSD or finer
  int oblique_views = 0;   // views rejected only by the incidence limit
  float best_gsd_m = 0;    // 0 when not seen
  float median_gsd_m = 0;  // median over its views (mean of the two middle ones for even counts)
  float min_incidence_deg = 90;
  float max_parallax_deg = 0;  // largest angle between two of its views' rays to the centroid
  float gsd_parallax_deg = 0;  // the same among the gsd_views
  float reconstructability = 0;
  UncoveredReason reason = UncoveredReason::kNotSeen;
  bool covered() const { return reason == UncoveredReason::kCovered; }
};

// Smith et al. 2018 pair term h (formats.md) for cameras c1, c2 seeing x with unit normal n.
double ReconstructabilityPair(const Eigen::Vector3d& x, const Eigen::Vector3d& n, const Eigen::Vector3d& c1,
                              const Eigen::Vector3d& c2, double dmax_m);

// Metrics of every triangle of `model` from `log` (its observations in any order; each triangle's
// are sorted by view first, so results do not depend on how the log was produced).
// `view_centers_m[v]` is the camera centre of global view v. TBB-parallel, deterministic.
std::vector<TriangleMetrics> ComputeTriangleMetrics(const SurfaceModel& model, const ObservationLog& log,
                                                    const std::vector<Eigen::Vector3d>& view_centers_m,
                                                    const CoverageCriteria& criteria);

}  // namespace nook::evaluation
