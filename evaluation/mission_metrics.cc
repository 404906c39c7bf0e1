#include "evaluation/mission_metrics.h"

#include <algorithm>
#include <cmath>

namespace nook::evaluation {

nlohmann::ordered_json Percentiles::ToJson() const {
  return {{"p5", p5}, {"p50", p50}, {"p95", p95}, {"mean", mean}};
}

Percentiles AreaWeightedPercentiles(std::vector<std::pair<double, double>> value_area) {
  Percentiles result;
  std::sort(value_area.begin(), value_area.end());
  double total = 0, weighted = 0;
  for (const auto& [value, area] : value_area) {
    total += area;
    weighted += value * area;
  }
  if (!(total > 0)) return result;
  result.mean = weighted / total;
  auto at = [&](double p) {
    double cumulative = 0;
    for (const auto& [value, area] : value_area) {
      cumulative += area;
      if (cumulative >= p * total * (1 - 1e-12)) return value;
    }
    return value_area.back().first;
  };
  result.p5 = at(0.05);
  result.p50 = at(0.5);
  result.p95 = at(0.95);
  return result;
}

nlohmann::ordered_json CoverageSummary::ToJson() const {
  nlohmann::ordered_json reasons;
  for (int r = 1; r < kNumReasons; ++r) reasons[UncoveredReasonName(static_cast<UncoveredReason>(r))] = area_by_reason[r];
  return {{"fraction", Fraction()},
          {"target_area_m2", target_area_m2},
          {"covered_area_m2", covered_area_m2},
          {"seen_area_m2", seen_area_m2},
          {"uncovered_area_m2", target_area_m2 - covered_area_m2},
          {"target_triangles", triangles},
          {"covered_triangles", covered_triangles},
          {"uncovered_area_by_reason_m2", reasons},
          {"gsd_m", gsd_m.ToJson()},
          {"median_gsd_m", median_gsd_m.ToJson()},
          {"views", views.ToJson()}};
}

CoverageSummary Summarise(const std::vector<int>& triangles, const std::vector<double>& areas,
                          const std::vector<TriangleMetrics>& metrics) {
  CoverageSummary s;
  std::vector<std::pair<double, double>> gsd, median_gsd, views;
  for (int t : triangles) {
    const TriangleMetrics& m = metrics[t];
    // Only the exposed elements are target; each element carries an equal share of the area.
    const double area = areas[t] * m.TargetShare();
    ++s.triangles;
    s.target_area_m2 += area;
    for (int r = 0; r < kNumReasons; ++r) s.area_by_reason[r] += areas[t] * m.ShareByReason(r);
    s.covered_area_m2 += areas[t] * m.CoveredShare();
    if (m.covered()) ++s.covered_triangles;
    s.seen_area_m2 += areas[t] * (m.TargetShare() - m.ShareByReason(static_cast<int>(UncoveredReason::kNotSeen)) -
                                  m.ShareByReason(static_cast<int>(UncoveredReason::kTooOblique)));
    if (m.best_gsd_m > 0) {
      gsd.emplace_back(m.best_gsd_m, area);
      median_gsd.emplace_back(m.median_gsd_m, area);
    }
    views.emplace_back(m.views, area);
  }
  s.gsd_m = AreaWeightedPercentiles(std::move(gsd));
  s.median_gsd_m = AreaWeightedPercentiles(std::move(median_gsd));
  s.views = AreaWeightedPercentiles(std::move(views));
  return s;
}

MissionMetrics ComputeMissionMetrics(const Mesh& mesh, const std::vector<double>& areas,
                                     const std::vector<TriangleMetrics>& metrics, const TargetSurface& target,
                                     double target_gsd_m) {
  MissionMetrics result;
  std::vector<int> target_triangles;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    if (target.mask[t]) target_triangles.push_back(t);
  }
  result.target = Summarise(target_triangles, areas, metrics);

  result.view_histogram_area_m2.assign(kMaxHistogramViews + 1, 0.0);
  // GSD bins of a tenth of the target, up to 3x the target (last bin open).
  result.gsd_histogram_bin_m = target_gsd_m / 10.0;
  result.gsd_histogram_area_m2.assign(31, 0.0);
  std::vector<std::pair<double, double>> incidence, reconstructability;
  std::map<std::string, std::vector<int>> by_group;
  for (int t : target_triangles) {
    const TriangleMetrics& m = metrics[t];
    const double area = areas[t] * m.TargetShare();
    result.view_histogram_area_m2[std::min(m.views, kMaxHistogramViews)] += area;
    if (m.best_gsd_m > 0) {
      const int bin = static_cast<int>(std::min(30.0, std::floor(m.best_gsd_m / result.gsd_histogram_bin_m)));
      result.gsd_histogram_area_m2[bin] += area;
      incidence.emplace_back(m.min_incidence_deg, area);
    }
    reconstructability.emplace_back(m.reconstructability, area);
    by_group[mesh.groups[mesh.triangle_group[t]]].push_back(t);
  }
  result.min_incidence_deg = AreaWeightedPercentiles(std::move(incidence));
  result.reconstructability = AreaWeightedPercentiles(std::move(reconstructability));
  for (const auto& [group, triangles] : by_group) result.groups[group] = Summarise(triangles, areas, metrics);

  for (const ObjectTarget& object : target.objects) {
    result.objects.push_back(Summarise(object.triangles, areas, metrics));
    std::map<int, std::vector<int>> faces;
    for (size_t i = 0; i < object.triangles.size(); ++i) {
      if (object.face[i] != -1) faces[object.face[i]].push_back(object.triangles[i]);
    }
    std::map<int, CoverageSummary> summaries;
    for (const auto& [face, triangles] : faces) summaries[face] = Summarise(triangles, areas, metrics);
    result.object_faces.push_back(std::move(summaries));
  }
  return result;
}

}  // namespace nook::evaluation
