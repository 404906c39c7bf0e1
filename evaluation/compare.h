// Side-by-side comparison of plans and evaluations (`nook compare`): photos, path length, climb,
// flight time and energy from plan.json's stats (or computed from its path), and coverage and GSD
// from coverage.json (docs/evaluation.md "Comparison").
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/plan.h"

namespace nook::evaluation {

// The plan's flight figures: generator, photos, strips, path_length_m, climb_m, flight_time_s,
// energy_wh (null when neither the stats nor the path give them) and the raw stats.
nlohmann::ordered_json PlanSummaryJson(const Plan& plan);

struct CompareEntry {
  std::string label;  // folder or file name
  std::string source; // the path given
  nlohmann::ordered_json plan;      // PlanSummaryJson, or coverage.json's "plan"
  nlohmann::json coverage;          // coverage.json, null for a plan without evaluation
};

// `path`: an evaluation folder (coverage.json), a plan folder (plan.json), or either file.
// Throws nook::InputError when it holds neither.
CompareEntry LoadCompareEntry(const std::filesystem::path& path);

nlohmann::ordered_json CompareJson(const std::vector<CompareEntry>& entries);
std::string CompareMarkdown(const std::vector<CompareEntry>& entries);
std::string CompareHtml(const std::vector<CompareEntry>& entries);

}  // namespace nook::evaluation
