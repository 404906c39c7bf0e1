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
  std::vector<ViewRay> rays;
  std::vector<uint16_t> seen, at_gsd;  // per element: views that see it, and at the GSD limit
  std::vector<Eigen::Vector3f> directions;  // one element's at-GSD view directions
};

// The triangle-level aggregates over its observations: GSD, incidence, parallax and Smith's
// reconstructability at the centroid (what the maps and triangles.csv show).
void ObservationAggregates(const TriangleFrame& f, MetricsScratch* s, const std::vector<Eigen::Vector3d>& centers,
                           const CoverageCriteria& criteria, double gsd_limit, TriangleMetrics* m) {
  std::vector<Observation>& obs = s->observations;
  double max_cos = -1.0;
  for (const Observation& o : obs) max_cos = std::max(max_cos, static_cast<double>(o.cos_incidence));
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
}

// True when two of the (at most max_pair_views finest) views that see element j at the GSD limit
// are at least min_parallax apart, seen from the element's centre.
bool ElementHasParallax(const Eigen::Vector3d& x, int k, int j, const ObservationLog& log, MetricsScratch* s,
                        const std::vector<Eigen::Vector3d>& centers, const CoverageCriteria& criteria,
                        double gsd_limit, double min_cos) {
  std::vector<Eigen::Vector3f>& directions = s->directions;
  directions.clear();
  const size_t cap = static_cast<size_t>(std::max(2, criteria.max_pair_views));
  for (const Observation& o : s->observations) {
    if (!SightOf(log, o, k, j, gsd_limit).at_gsd) continue;
    const Eigen::Vector3d to_camera = centers[o.view] - x;
    const double distance = to_camera.norm();
    if (!(distance > 0)) continue;
    const Eigen::Vector3f direction = (to_camera / distance).cast<float>();
    for (const Eigen::Vector3f& other : directions) {
      if (direction.dot(other) <= min_cos) return true;
    }
    directions.push_back(direction);
    if (directions.size() >= cap) break;
  }
  return false;
}

UncoveredReason ElementReason(int seen, int at_gsd, bool oblique, bool parallax_ok, const CoverageCriteria& criteria) {
  if (seen == 0) return oblique ? UncoveredReason::kTooOblique : UncoveredReason::kNotSeen;
  if (at_gsd == 0) return UncoveredReason::kGsdTooCoarse;
  if (at_gsd < criteria.min_views) return at_gsd == 1 ? UncoveredReason::kSingleView : UncoveredReason::kTooFewViews;
  if (criteria.min_views > 1 && !parallax_ok) return UncoveredReason::kLowParallax;
  return UncoveredReason::kCovered;
}

uint16_t Median(std::vector<uint16_t> values) {
  if (values.empty()) return 0;
  const size_t half = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + half, values.end());
  return values[half];
}

void TriangleMetricsFrom(const SurfaceModel& model, const TriangleFrame& f, const ObservationLog& log,
                         MetricsScratch* s, const std::vector<Eigen::Vector3d>& centers,
                         const CoverageCriteria& criteria, double gsd_limit, TriangleMetrics* m,
                         uint8_t* element_reasons, const uint8_t* counted) {
  std::vector<Observation>& obs = s->observations;
  // By GSD, ties by view: the order the pairwise cap keeps and that makes results unique.
  std::sort(obs.begin(), obs.end(), [](const Observation& a, const Observation& b) {
    return a.gsd_m != b.gsd_m ? a.gsd_m < b.gsd_m : a.view < b.view;
  });
  if (!obs.empty()) ObservationAggregates(f, s, centers, criteria, gsd_limit, m);

  // Per element: the views that see it, and at the GSD limit.
  const int k = f.samples_per_side, elements = k * k;
  const int64_t first = model.element_begin[f.triangle];
  s->seen.assign(elements, 0);
  s->at_gsd.assign(elements, 0);
  for (const Observation& o : obs) {
    for (int j = 0; j < elements; ++j) {
      const SampleSight sight = SightOf(log, o, k, j, gsd_limit);
      s->seen[j] += sight.seen;
      s->at_gsd[j] += sight.at_gsd;
    }
  }
  const double min_cos = std::cos(DegToRad(criteria.min_parallax_deg));
  std::array<int, kNumReasons> all_reasons{};
  for (int j = 0; j < elements; ++j) {
    bool parallax = false;
    if (criteria.min_views > 1 && s->at_gsd[j] >= criteria.min_views) {
      const Eigen::Vector3d x = k == 1 ? f.centroid_m : model.ElementCentre(f.triangle, j);
      parallax = ElementHasParallax(x, k, j, log, s, centers, criteria, gsd_limit, min_cos);
    }
    const UncoveredReason reason = ElementReason(s->seen[j], s->at_gsd[j], m->oblique_views > 0, parallax, criteria);
    ++all_reasons[static_cast<int>(reason)];
    const bool exposed = model.Exposed(first + j) && (counted == nullptr || counted[j]);
    if (exposed) {
      ++m->target_elements;
      ++m->elements_by_reason[static_cast<int>(reason)];
    }
    if (element_reasons != nullptr) element_reasons[j] = exposed ? static_cast<uint8_t>(reason) : kUnexposedElement;
  }
  m->elements = static_cast<uint16_t>(elements);
  m->views = Median(s->seen);
  m->gsd_views = Median(s->at_gsd);
  // The reason of most of its (exposed) area, ties to the earlier reason (covered first).
  auto count = [&](int r) { return m->target_elements > 0 ? static_cast<int>(m->elements_by_reason[r]) : all_reasons[r]; };
  int best = 0;
  for (int r = 1; r < kNumReasons; ++r) {
    if (count(r) > count(best)) best = r;
  }
  m->reason = static_cast<UncoveredReason>(best);
}

}  // namespace

std::vector<TriangleMetrics> ComputeTriangleMetrics(const SurfaceModel& model, const ObservationLog& log,
                                                    const std::vector<Eigen::Vector3d>& view_centers_m,
                                                    const CoverageCriteria& criteria,
                                                    std::vector<uint8_t>* element_reasons,
                                                    const std::vector<uint8_t>* counted) {
  NOOK_CHECK(criteria.target_gsd_m > 0) << "target GSD " << criteria.target_gsd_m;
  const size_t n = model.frames.size();
  // Observations grouped by triangle through an index (CSR): 4 bytes per observation, not a copy.
  std::vector<int64_t> begin(n + 1, 0);
  for (const Observation& o : log.observations) {
    NOOK_CHECK(o.triangle < n && o.view < view_centers_m.size()) << "observation of triangle " << o.triangle
                                                                << ", view " << o.view;
    NOOK_CHECK(o.masks == kWholeTriangle || o.masks + 2 * MaskWords(model.Frame(o.triangle).samples_per_side) <=
                                                log.sample_masks.size())
        << "observation masks beyond the log's " << log.sample_masks.size() << " words";
    ++begin[o.triangle + 1];
  }
  for (size_t t = 0; t < n; ++t) begin[t + 1] += begin[t];
  NOOK_CHECK(log.observations.size() < (uint64_t{1} << 32)) << log.observations.size() << " observations";
  std::vector<uint32_t> order(log.observations.size());
  {
    std::vector<int64_t> cursor(begin.begin(), begin.end() - 1);
    for (size_t i = 0; i < log.observations.size(); ++i) order[cursor[log.observations[i].triangle]++] = static_cast<uint32_t>(i);
  }
  const double gsd_limit = criteria.GsdLimitM();
  std::vector<TriangleMetrics> metrics(n);
  if (element_reasons != nullptr) element_reasons->assign(model.total_samples, 0);
  NOOK_CHECK(counted == nullptr || static_cast<int64_t>(counted->size()) == model.total_samples);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](const tbb::blocked_range<size_t>& range) {
    MetricsScratch scratch;
    for (size_t t = range.begin(); t != range.end(); ++t) {
      TriangleMetrics& m = metrics[t];
      m.oblique_views = log.oblique_views.size() == n ? log.oblique_views[t] : 0;
      scratch.observations.clear();
      for (int64_t i = begin[t]; i < begin[t + 1]; ++i) scratch.observations.push_back(log.observations[order[i]]);
      uint8_t* reasons = element_reasons != nullptr ? element_reasons->data() + model.element_begin[t] : nullptr;
      const uint8_t* counts = counted != nullptr ? counted->data() + model.element_begin[t] : nullptr;
      TriangleMetricsFrom(model, model.Frame(static_cast<int>(t)), log, &scratch, view_centers_m, criteria, gsd_limit,
                          &m, reasons, counts);
    }
  });
  return metrics;
}

}  // namespace nook::evaluation
