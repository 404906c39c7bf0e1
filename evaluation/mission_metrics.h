// Mission-level aggregates of the per-triangle metrics over the target surface: area-weighted
// coverage, GSD and view-count percentiles and histograms, uncovered area by object, body face and
// mesh group with the reason (docs/evaluation.md "Mission metrics").
#pragma once

#include <array>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "evaluation/target_surface.h"
#include "evaluation/triangle_metrics.h"

namespace nook::evaluation {

// Area-weighted percentiles of a per-triangle value: the smallest value v such that the triangles
// with value <= v hold at least p of the area. 0 when there is no area.
struct Percentiles {
  double p5 = 0, p50 = 0, p95 = 0, mean = 0;  // mean: area-weighted
  nlohmann::ordered_json ToJson() const;
};
Percentiles AreaWeightedPercentiles(std::vector<std::pair<double, double>> value_area);

// Coverage of one set of triangles (the mission target, one object, one face, one group).
struct CoverageSummary {
  int triangles = 0;
  int covered_triangles = 0;  // triangles most of whose target elements are covered
  double target_area_m2 = 0;  // of the exposed elements
  double covered_area_m2 = 0; // of the covered elements
  double seen_area_m2 = 0;    // of the elements seen by at least one view
  std::array<double, kNumReasons> area_by_reason{};  // index: UncoveredReason; [0] is the covered area
  Percentiles gsd_m;         // best GSD, over the seen area
  Percentiles median_gsd_m;  // median GSD, over the seen area
  Percentiles views;         // view count, over the whole area (unseen counts as 0)
  double Fraction() const { return target_area_m2 > 0 ? covered_area_m2 / target_area_m2 : 0.0; }
  nlohmann::ordered_json ToJson() const;
};
CoverageSummary Summarise(const std::vector<int>& triangles, const std::vector<double>& areas,
                          const std::vector<TriangleMetrics>& metrics);

struct MissionMetrics {
  CoverageSummary target;
  std::vector<double> view_histogram_area_m2;  // [v]: target area seen by exactly v views; last bin: >= kMaxHistogramViews
  std::vector<double> gsd_histogram_area_m2;   // best GSD in bins of gsd_histogram_bin_m from 0; last bin open
  double gsd_histogram_bin_m = 0;
  Percentiles min_incidence_deg;   // over the seen target area
  Percentiles reconstructability;  // over the whole target area
  std::vector<CoverageSummary> objects;                           // parallel to TargetSurface::objects
  std::vector<std::map<int, CoverageSummary>> object_faces;       // per object: face index -> summary
  std::map<std::string, CoverageSummary> groups;                  // mesh group -> target coverage
};
constexpr int kMaxHistogramViews = 20;

MissionMetrics ComputeMissionMetrics(const Mesh& mesh, const std::vector<double>& areas,
                                     const std::vector<TriangleMetrics>& metrics, const TargetSurface& target,
                                     double target_gsd_m);

}  // namespace nook::evaluation
