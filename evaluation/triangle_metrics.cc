#include "evaluation/triangle_metrics.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/pose.h"

namespace nook::evaluation {

const char* UncoveredReasonName(UncoveredReason reason) {
  switch (reason) {
    case UncoveredReason::kCovered: return "covered";
    case UncoveredReason::kNotSeen: return "not_seen";
    case UncoveredReason::kTooOblique: return "too_oblique";
    case UncoveredReason::kGsdTooCoarse: return "gsd_too_coarse";
    case UncoveredReason::kSingleView: return "single_view";
    case UncoveredReason::kTooFewViews: return "too_few_views";
    case UncoveredReason::kLowParallax: return "low_parallax";
  }
  return "unknown";
}

double ReconstructabilityPair(const Eigen::Vector3d& x, const Eigen::Vector3d& n, const Eigen::Vector3d& c1,
                              const Eigen::Vector3d& c2, double dmax_m) {
  const Eigen::Vector3d r1 = c1 - x, r2 = c2 - x;
  const double d1 = r1.norm(), d2 = r2.norm();
  if (!(d1 > 0) || !(d2 > 0)) return 0.0;
  const double alpha = std::acos(std::clamp(r1.dot(r2) / (d1 * d2), -1.0, 1.0));
  const double w1 = 1.0 / (1.0 + std::exp(-32.0 * (alpha - kPi / 16.0)));
  const double w2 = dmax_m > 0 ? 1.0 - std::min(std::max(d1, d2) / dmax_m, 1.0) : 1.0;
  const double w3 = 1.0 - 1.0 / (1.0 + std::exp(-8.0 * (alpha - kPi / 4.0)));
  const double cos_min = std::min(n.dot(r1) / d1, n.dot(r2) / d2);
  return w1 * w2 * w3 * std::max(cos_min, 0.0);
}

namespace {

// w1(alpha) * w3(alpha) of Smith's pair term, tabulated over u = sin(alpha / 2) = sqrt((1 - cos) / 2),
// which resolves small parallaxes finely (0.06 deg steps near 0) without an acos per pair.
constexpr int kLutSize = 4096;
const std::vector<float>& ParallaxWeightTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(kLutSize + 1);
    for (int i = 0; i <= kLutSize; ++i) {
      const double alpha = 2.0 * std::asin(static_cast<double>(i) / kLutSize);
      const double w1 = 1.0 / (1.0 + std::exp(-32.0 * (alpha - kPi / 16.0)));
      const double w3 = 1.0 - 1.0 / (1.0 + std::exp(-8.0 * (alpha - kPi / 4.0)));
      t[i] = static_cast<float>(w1 * w3);
    }
    return t;
  }();
  return table;
}

double ParallaxWeight(double cos_alpha) {
  const std::vector<float>& table = ParallaxWeightTable();
  const double u = std::sqrt(std::clamp(0.5 * (1.0 - cos_alpha), 0.0, 1.0)) * kLutSize;
  const int i = std::min(static_cast<int>(u), kLutSize - 1);
  const double f = u - i;
  return (1 - f) * table[i] + f * table[i + 1];
}

struct ViewRay {
  Eigen::Vector3d direction;  // unit, centroid -> camera
  double distance_m;
  double cos_incidence;
  bool at_gsd;
};

// Buffers reused across the triangles of one task.
struct MetricsScratch {
  std::vector<Observation> observations;
  std::vector<float> gsds;
  std::vector<ViewRay> rays;
};

void TriangleMetricsFrom(const TriangleFrame& f, MetricsScratch* s, const std::vector<Eigen::Vector3d>& centers,
                         const CoverageCriteria& criteria, double gsd_limit, TriangleMetrics* m) {
  std::vector<Observation>& obs = s->observations;
  m->views = static_cast<int>(obs.size());
  if (m->views == 0) {
    m->reason = m->oblique_views > 0 ? UncoveredReason::kTooOblique : UncoveredReason::kNotSeen;
    return;
  }
  // By GSD, ties by view: the order the pairwise cap keeps and that makes results unique.
  std::sort(obs.begin(), obs.end(), [](const Observation& a, const Observation& b) {
    return a.gsd_m != b.gsd_m ? a.gsd_m < b.gsd_m : a.view < b.view;
  });
  double max_cos = -1.0;
  for (const Observation& o : obs) {
    max_cos = std::max(max_cos, static_cast<double>(o.cos_incidence));
    if (o.gsd_m <= gsd_limit) ++m->gsd_views;
  }
  m->best_gsd_m = obs.front().gsd_m;
  const size_t half = obs.size() / 2;
  m->median_gsd_m = obs.size() % 2 == 1 ? obs[half].gsd_m : 0.5f * (obs[half - 1].gsd_m + obs[half].gsd_m);
  m->min_incidence_deg = static_cast<float>(RadToDeg(std::acos(std::clamp(max_cos, -1.0, 1.0))));

  const size_t k = std::min(obs.size(), static_cast<size_t>(std::max(1, criteria.max_pair_views)));
  s->rays.clear();
  for (size_t i = 0; i < k; ++i) {
    const Eigen::Vector3d to_camera = centers[obs[i].view] - f.centroid_m;
    const double distance = to_camera.norm();
    const Eigen::Vector3d direction = distance > 0 ? Eigen::Vector3d(to_camera / distance) : Eigen::Vector3d::UnitZ();
    s->rays.push_back({direction, distance, f.normal.dot(direction), obs[i].gsd_m <= gsd_limit});
  }
  const double dmax = criteria.reconstructability_dmax_m;
  double reconstructability = 0.0, min_cos_all = 1.0, min_cos_gsd = 1.0;
  for (size_t i = 0; i < k; ++i) {
    const ViewRay& a = s->rays[i];
    for (size_t j = 0; j < i; ++j) {
      const ViewRay& b = s->rays[j];
      const double c = a.direction.dot(b.direction);
      min_cos_all = std::min(min_cos_all, c);
      if (a.at_gsd && b.at_gsd) min_cos_gsd = std::min(min_cos_gsd, c);
      const double w2 = dmax > 0 ? 1.0 - std::min(std::max(a.distance_m, b.distance_m) / dmax, 1.0) : 1.0;
      reconstructability += ParallaxWeight(c) * w2 * std::max(0.0, std::min(a.cos_incidence, b.cos_incidence));
    }
  }
  m->reconstructability = static_cast<float>(reconstructability);
  m->max_parallax_deg = static_cast<float>(RadToDeg(std::acos(std::clamp(min_cos_all, -1.0, 1.0))));
  m->gsd_parallax_deg = static_cast<float>(RadToDeg(std::acos(std::clamp(min_cos_gsd, -1.0, 1.0))));

  if (m->gsd_views == 0) {
    m->reason = UncoveredReason::kGsdTooCoarse;
  } else if (m->gsd_views < criteria.min_views) {
    m->reason = m->gsd_views == 1 ? UncoveredReason::kSingleView : UncoveredReason::kTooFewViews;
  } else if (criteria.min_views > 1 && m->gsd_parallax_deg < criteria.min_parallax_deg) {
    m->reason = UncoveredReason::kLowParallax;
  } else {
    m->reason = UncoveredReason::kCovered;
  }
}

}  // namespace

std::vector<TriangleMetrics> ComputeTriangleMetrics(const SurfaceModel& model, const ObservationLog& log,
                                                    const std::vector<Eigen::Vector3d>& view_centers_m,
                                                    const CoverageCriteria& criteria) {
  NOOK_CHECK(criteria.target_gsd_m > 0) << "target GSD " << criteria.target_gsd_m;
  const size_t n = model.frames.size();
  // Observations grouped by triangle through an index (CSR): 4 bytes per observation, not a copy.
  std::vector<int64_t> begin(n + 1, 0);
  for (const Observation& o : log.observations) {
    NOOK_CHECK(o.triangle < n && o.view < view_centers_m.size()) << "observation of triangle " << o.triangle
                                                                << ", view " << o.view;
    ++begin[o.triangle + 1];
  }
  for (size_t t = 0; t < n; ++t) begin[t + 1] += begin[t];
  NOOK_CHECK(log.observations.size() < (uint64_t{1} << 32)) << log.observations.size() << " observations";
  std::vector<uint32_t> order(log.observations.size());
  {
    std::vector<int64_t> cursor(begin.begin(), begin.end() - 1);
    for (size_t i = 0; i < log.observations.size(); ++i) order[cursor[log.observations[i].triangle]++] = static_cast<uint32_t>(i);
  }
  const double gsd_limit = (1.0 + criteria.gsd_tolerance) * criteria.target_gsd_m;
  std::vector<TriangleMetrics> metrics(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& range) {
    MetricsScratch scratch;
    for (size_t t = range.begin(); t != range.end(); ++t) {
      TriangleMetrics& m = metrics[t];
      m.oblique_views = log.oblique_views.size() == n ? log.oblique_views[t] : 0;
      scratch.observations.clear();
      for (int64_t i = begin[t]; i < begin[t + 1]; ++i) scratch.observations.push_back(log.observations[order[i]]);
      TriangleMetricsFrom(model.Frame(static_cast<int>(t)), &scratch, view_centers_m, criteria, gsd_limit, &m);
    }
  });
  return metrics;
}

}  // namespace nook::evaluation
