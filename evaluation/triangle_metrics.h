// Coverage per surface element, and per-triangle aggregates, from the observations of all views
// (docs/evaluation.md "Coverage"). An element is covered when >= min_views views see it at the GSD
// limit, two of them at least min_parallax_deg apart; a triangle reports the share of its
// (exposed) elements by reason, its median view counts, best and median effective GSD, min
// incidence, max parallax and Smith-2018 reconstructability at its centroid.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "evaluation/surface_samples.h"
#include "evaluation/visibility.h"

namespace nook::evaluation {

// Why an element is not covered, checked in this order (the first that applies).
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
// ComputeTriangleMetrics' per-element reason of an element that is not exposed (not target).
constexpr uint8_t kUnexposedElement = 255;
const char* UncoveredReasonName(UncoveredReason reason);  // "covered", "not_seen", "too_oblique", ...

struct CoverageCriteria {
  double target_gsd_m = 0.0;      // Requirements::gsd_m
  double gsd_tolerance = 0.25;    // a view counts when its GSD <= (1 + tolerance) x target
  int min_views = 2;
  double min_parallax_deg = 5.0;  // among the counted views; not required when min_views == 1
  double reconstructability_dmax_m = 0.0;  // Smith w2; Evaluate sets 2 x stand-off distance
  int max_pair_views = 64;        // pairwise measures use at most the this many finest views
  double GsdLimitM() const { return (1.0 + gsd_tolerance) * target_gsd_m; }
};

struct TriangleMetrics {
  int views = 0;           // views that see an element, median over the triangle's elements (overlap)
  int gsd_views = 0;       // of those, views at (1 + tolerance) x target GSD or finer (median)
  int oblique_views = 0;   // views that see some element only beyond the incidence limit
  float best_gsd_m = 0;    // over the views that see any of it; 0 when not seen
  float median_gsd_m = 0;  // median over those views (mean of the two middle ones for even counts)
  float min_incidence_deg = 90;
  float max_parallax_deg = 0;  // largest angle between two of its views' rays to the centroid
  float gsd_parallax_deg = 0;  // the same among the gsd_views
  float reconstructability = 0;
  // The reason of most of its exposed elements (ties: the earlier reason), kCovered included.
  UncoveredReason reason = UncoveredReason::kNotSeen;
  uint16_t elements = 1;          // k^2
  // Of those, the ones counted: exposed (open to the outside) and, on a target triangle, within
  // its element rule (a point's or line's footprint); the rest of a triangle is not target.
  uint16_t target_elements = 0;
  std::array<uint16_t, kNumReasons> elements_by_reason{};  // counted elements by reason ([0]: covered)
  bool covered() const { return reason == UncoveredReason::kCovered; }
  // Shares of the triangle's area: counted (target), and covered.
  double TargetShare() const { return static_cast<double>(target_elements) / elements; }
  double CoveredShare() const { return static_cast<double>(elements_by_reason[0]) / elements; }
  double ShareByReason(int reason) const { return static_cast<double>(elements_by_reason[reason]) / elements; }
};

// Smith et al. 2018 pair term h (formats.md) for cameras c1, c2 seeing x with unit normal n.
double ReconstructabilityPair(const Eigen::Vector3d& x, const Eigen::Vector3d& n, const Eigen::Vector3d& c1,
                              const Eigen::Vector3d& c2, double dmax_m);

// Metrics of every triangle of `model` from `log` (its observations in any order; each triangle's
// are sorted by GSD and view first, so results do not depend on how the log was produced).
// `view_centers_m[v]` is the camera centre of global view v; `log` must have been traced with
// VisibilityOptions::gsd_limit_m = criteria.GsdLimitM(). With `element_reasons`, also each
// element's UncoveredReason (kUnexposedElement when not exposed), SurfaceModel::element_begin
// numbering. `counted` (per element, optional) restricts the counted elements further than
// exposure (TargetSurface::element_mask). TBB-parallel, deterministic.
std::vector<TriangleMetrics> ComputeTriangleMetrics(const SurfaceModel& model, const ObservationLog& log,
                                                    const std::vector<Eigen::Vector3d>& view_centers_m,
                                                    const CoverageCriteria& criteria,
                                                    std::vector<uint8_t>* element_reasons = nullptr,
                                                    const std::vector<uint8_t>* counted = nullptr);

}  // namespace nook::evaluation
