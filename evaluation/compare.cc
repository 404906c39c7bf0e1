#include "core/html.h"
#include "evaluation/compare.h"

#include <cmath>
#include <cstdio>
#include <functional>

#include "core/error.h"
#include "core/file_util.h"

namespace nook::evaluation {
namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

// The first of `keys` present in `stats` as a number, times `scale`; null when none.
ordered_json FindNumber(const nlohmann::json& stats, std::initializer_list<std::pair<const char*, double>> keys) {
  for (const auto& [key, scale] : keys) {
    if (stats.is_object() && stats.contains(key) && stats[key].is_number()) return stats[key].get<double>() * scale;
  }
  return nullptr;
}

struct Column {
  const char* title;
  const char* format;  // printf format for numbers
  std::function<ordered_json(const CompareEntry&)> value;
};

ordered_json At(const nlohmann::json& j, std::initializer_list<const char*> path) {
  const nlohmann::json* node = &j;
  for (const char* key : path) {
    if (!node->is_object() || !node->contains(key)) return nullptr;
    node = &(*node)[key];
  }
  return *node;
}

std::vector<Column> Columns() {
  return {
      {"photos", "%.0f", [](const CompareEntry& e) { return At(e.plan, {"photos"}); }},
      {"strips", "%.0f", [](const CompareEntry& e) { return At(e.plan, {"strips"}); }},
      {"path length (m)", "%.1f", [](const CompareEntry& e) { return At(e.plan, {"path_length_m"}); }},
      {"climb (m)", "%.1f", [](const CompareEntry& e) { return At(e.plan, {"climb_m"}); }},
      {"time (min)", "%.1f",
       [](const CompareEntry& e) {
         const ordered_json s = At(e.plan, {"flight_time_s"});
         return s.is_number() ? ordered_json(s.get<double>() / 60.0) : ordered_json(nullptr);
       }},
      {"energy (Wh)", "%.1f", [](const CompareEntry& e) { return At(e.plan, {"energy_wh"}); }},
      {"coverage (%)", "%.2f",
       [](const CompareEntry& e) {
         const ordered_json f = At(e.coverage, {"coverage", "fraction"});
         return f.is_number() ? ordered_json(100.0 * f.get<double>()) : ordered_json(nullptr);
       }},
      {"GSD p50 (mm)", "%.2f",
       [](const CompareEntry& e) {
         const ordered_json g = At(e.coverage, {"gsd_m", "p50"});
         return g.is_number() ? ordered_json(1000.0 * g.get<double>()) : ordered_json(nullptr);
       }},
      {"GSD p95 (mm)", "%.2f",
       [](const CompareEntry& e) {
         const ordered_json g = At(e.coverage, {"gsd_m", "p95"});
         return g.is_number() ? ordered_json(1000.0 * g.get<double>()) : ordered_json(nullptr);
       }},
      {"views p50", "%.0f", [](const CompareEntry& e) { return At(e.coverage, {"views", "p50"}); }},
  };
}

std::string Cell(const ordered_json& value, const char* format) {
  if (!value.is_number()) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value.get<double>());
  return buffer;
}

}  // namespace

ordered_json PlanSummaryJson(const Plan& plan) {
  const nlohmann::json& s = plan.stats;
  ordered_json out;
  out["generator"] = plan.generator;
  out["mission_file"] = plan.mission_file.string();
  out["photos"] = plan.NumViewpoints();
  out["strips"] = plan.strips.size();
  out["path_length_m"] = FindNumber(s, {{"path_length_m", 1}, {"length_m", 1}, {"distance_m", 1}, {"total_distance_m", 1}});
  out["climb_m"] = FindNumber(s, {{"climb_m", 1}, {"total_climb_m", 1}, {"ascent_m", 1}});
  out["flight_time_s"] = FindNumber(s, {{"flight_time_s", 1}, {"time_s", 1}, {"duration_s", 1}, {"total_time_s", 1},
                                        {"flight_time_min", 60}});
  out["energy_wh"] = FindNumber(s, {{"energy_wh", 1}, {"energy_Wh", 1}, {"energy_kj", 1 / 3.6}, {"energy_j", 1 / 3600.0}});
  if (out["path_length_m"].is_null() && plan.path.size() >= 2) {  // no stats: measure the path itself
    double length = 0, climb = 0;
    for (size_t i = 1; i < plan.path.size(); ++i) {
      const Eigen::Vector3d d = plan.path[i].position_m - plan.path[i - 1].position_m;
      length += d.norm();
      climb += std::max(0.0, d.z());
    }
    out["path_length_m"] = length;
    if (out["climb_m"].is_null()) out["climb_m"] = climb;
  }
  out["stats"] = plan.stats;
  return out;
}

CompareEntry LoadCompareEntry(const fs::path& path) {
  CompareEntry entry;
  entry.source = path.string();
  fs::path coverage_file, plan_file;
  if (fs::is_directory(path)) {
    if (fs::exists(path / "coverage.json")) coverage_file = path / "coverage.json";
    if (fs::exists(path / "plan.json")) plan_file = path / "plan.json";
    entry.label = path.filename().empty() ? path.parent_path().filename().string() : path.filename().string();
  } else if (fs::exists(path)) {
    (path.filename() == "coverage.json" ? coverage_file : plan_file) = path;
    entry.label = path.parent_path().filename().string() + "/" + path.filename().string();
  }
  if (coverage_file.empty() && plan_file.empty()) {
    throw InputError(path.string() + ": neither an evaluation (coverage.json) nor a plan (plan.json)");
  }
  if (!coverage_file.empty()) {
    try {
      entry.coverage = nlohmann::json::parse(ReadFile(coverage_file));
    } catch (const nlohmann::json::exception& error) {
      throw InputError(coverage_file.string() + ": invalid JSON: " + error.what());
    }
    if (entry.coverage.value("schema", "") != "nook.coverage") throw InputError(coverage_file.string() + ": not a nook coverage.json");
    if (entry.coverage.contains("plan")) entry.plan = entry.coverage["plan"];
  }
  if (!plan_file.empty()) entry.plan = PlanSummaryJson(ReadPlan(plan_file));  // the plan's own figures win
  return entry;
}

ordered_json CompareJson(const std::vector<CompareEntry>& entries) {
  ordered_json rows = ordered_json::array();
  const std::vector<Column> columns = Columns();
  for (const CompareEntry& e : entries) {
    ordered_json row = {{"label", e.label}, {"source", e.source}, {"generator", At(e.plan, {"generator"})}};
    row["photos"] = At(e.plan, {"photos"});
    row["strips"] = At(e.plan, {"strips"});
    row["path_length_m"] = At(e.plan, {"path_length_m"});
    row["climb_m"] = At(e.plan, {"climb_m"});
    row["flight_time_s"] = At(e.plan, {"flight_time_s"});
    row["energy_wh"] = At(e.plan, {"energy_wh"});
    row["coverage_fraction"] = At(e.coverage, {"coverage", "fraction"});
    row["target_area_m2"] = At(e.coverage, {"coverage", "target_area_m2"});
    row["covered_area_m2"] = At(e.coverage, {"coverage", "covered_area_m2"});
    row["gsd_p50_m"] = At(e.coverage, {"gsd_m", "p50"});
    row["gsd_p95_m"] = At(e.coverage, {"gsd_m", "p95"});
    row["views_p50"] = At(e.coverage, {"views", "p50"});
    rows.push_back(row);
  }
  return {{"schema", "nook.compare"}, {"version", 1}, {"entries", rows}};
}

std::string CompareMarkdown(const std::vector<CompareEntry>& entries) {
  const std::vector<Column> columns = Columns();
  std::string out = "| plan | generator |";
  std::string rule = "|---|---|";
  for (const Column& c : columns) {
    out += std::string(" ") + c.title + " |";
    rule += "---:|";
  }
  out += "\n" + rule + "\n";
  for (const CompareEntry& e : entries) {
    const ordered_json generator = At(e.plan, {"generator"});
    out += "| " + e.label + " | " + (generator.is_string() ? generator.get<std::string>() : "-") + " |";
    for (const Column& c : columns) out += " " + Cell(c.value(e), c.format) + " |";
    out += "\n";
  }
  return out;
}

std::string CompareHtml(const std::vector<CompareEntry>& entries) {
  const std::vector<Column> columns = Columns();
  std::string out =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>nook compare</title><style>"
      "body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}td,th{border:1px solid #ccc;"
      "padding:4px 8px;text-align:right}td:first-child,th:first-child,td:nth-child(2){text-align:left}"
      "th{background:#eee}</style></head><body><h1>Plan comparison</h1><table><tr><th>plan</th><th>generator</th>";
  for (const Column& c : columns) out += "<th>" + HtmlEscape(c.title) + "</th>";
  out += "</tr>\n";
  for (const CompareEntry& e : entries) {
    const ordered_json generator = At(e.plan, {"generator"});
    out += "<tr><td>" + HtmlEscape(e.label) + "</td><td>" + HtmlEscape(generator.is_string() ? generator.get<std::string>() : "-") + "</td>";
    for (const Column& c : columns) out += "<td>" + Cell(c.value(e), c.format) + "</td>";
    out += "</tr>\n";
  }
  out += "</table><p>Flight figures from plan.json's stats (path length and climb measured from the path when "
         "the stats lack them); coverage and GSD (best per triangle, area-weighted) from coverage.json.</p></body></html>\n";
  return out;
}

}  // namespace nook::evaluation
