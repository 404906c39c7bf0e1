#include "core/html.h"
#include "evaluation/report_html.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "evaluation/raster.h"
#include "evaluation/writers.h"

namespace nook::evaluation {
namespace {

std::string Num(double v, const char* format = "%.3g") {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

std::string Mm(double metres) { return Num(1000 * metres, "%.2f") + " mm"; }
std::string Pct(double fraction) { return Num(100 * fraction, "%.2f") + " %"; }

// A bar chart of (label, value) as inline SVG.
std::string BarChart(const std::string& title, const std::vector<std::pair<std::string, double>>& bars,
                     const std::string& unit, const std::vector<std::string>& colors = {}) {
  const int width = 560, height = 220, left = 50, bottom = 40, top = 24;
  double max_value = 0;
  for (const auto& bar : bars) max_value = std::max(max_value, bar.second);
  if (max_value <= 0) max_value = 1;
  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(width) + "\" height=\"" +
                    std::to_string(height) + "\" font-size=\"10\"><text x=\"" + std::to_string(left) +
                    "\" y=\"14\" font-size=\"12\" font-weight=\"bold\">" + HtmlEscape(title) + "</text>";
  const double slot = static_cast<double>(width - left - 10) / std::max<size_t>(1, bars.size());
  const double plot = height - bottom - top;
  for (size_t i = 0; i < bars.size(); ++i) {
    const double h = plot * bars[i].second / max_value;
    const double x = left + i * slot;
    const std::string color = i < colors.size() ? colors[i] : "#4a7bd0";
    svg += "<rect x=\"" + Num(x + 1, "%.1f") + "\" y=\"" + Num(top + plot - h, "%.1f") + "\" width=\"" +
           Num(std::max(1.0, slot - 2), "%.1f") + "\" height=\"" + Num(h, "%.1f") + "\" fill=\"" + color +
           "\"><title>" + HtmlEscape(bars[i].first) + ": " + Num(bars[i].second, "%.4g") + " " + unit + "</title></rect>";
    if (bars.size() <= 24 || i % 3 == 0) {
      svg += "<text x=\"" + Num(x + slot / 2, "%.1f") + "\" y=\"" + std::to_string(height - bottom + 12) +
             "\" text-anchor=\"middle\">" + HtmlEscape(bars[i].first) + "</text>";
    }
  }
  svg += "<line x1=\"" + std::to_string(left) + "\" y1=\"" + Num(top + plot, "%.1f") + "\" x2=\"" + std::to_string(width - 10) +
         "\" y2=\"" + Num(top + plot, "%.1f") + "\" stroke=\"#333\"/>";
  svg += "<text x=\"4\" y=\"" + std::to_string(top + 8) + "\">" + Num(max_value, "%.4g") + "</text><text x=\"4\" y=\"" +
         std::to_string(top + 20) + "\">" + HtmlEscape(unit) + "</text></svg>";
  return svg;
}

std::string Hex(const Rgb& c) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x", c[0], c[1], c[2]);
  return buffer;
}

std::string SummaryRow(const std::string& name, const std::string& value) {
  return "<tr><th>" + HtmlEscape(name) + "</th><td>" + HtmlEscape(value) + "</td></tr>";
}

std::string SummaryCells(const CoverageSummary& s) {
  std::string main_reason = "-";
  double worst = 0;
  for (int r = 1; r < kNumReasons; ++r) {
    if (s.area_by_reason[r] > worst) {
      worst = s.area_by_reason[r];
      main_reason = UncoveredReasonName(static_cast<UncoveredReason>(r));
    }
  }
  return "<td>" + Num(s.target_area_m2, "%.2f") + "</td><td>" + Pct(s.Fraction()) + "</td><td>" + Mm(s.gsd_m.p50) +
         "</td><td>" + Mm(s.gsd_m.p95) + "</td><td>" + Num(s.views.p50, "%.0f") + "</td><td>" +
         Num(s.target_area_m2 - s.covered_area_m2, "%.2f") + "</td><td>" + HtmlEscape(main_reason) + "</td>";
}

const char* kSummaryHeader =
    "<th>target m&sup2;</th><th>covered</th><th>GSD p50</th><th>GSD p95</th><th>views p50</th>"
    "<th>uncovered m&sup2;</th><th>main reason</th>";

}  // namespace

std::string ReportHtml(const Plan& plan, const Mesh& mesh, const Evaluation& e, const nlohmann::ordered_json& coverage,
                       int picture_size_px) {
  const CoverageSummary& s = e.mission.target;
  const double target_gsd = e.criteria.target_gsd_m;
  std::string html =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>nook coverage report</title><style>"
      "body{font-family:sans-serif;margin:1.5em;max-width:1400px}table{border-collapse:collapse;margin:0.5em 0}"
      "td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}th{background:#f0f0f0}"
      "td:first-child,th:first-child{text-align:left}.pics{display:flex;flex-wrap:wrap;gap:12px}"
      "figure{margin:0}figcaption{font-size:12px;color:#444}.warn{color:#a40}.legend span{display:inline-block;"
      "width:12px;height:12px;margin:0 4px 0 12px;vertical-align:middle}</style></head><body>\n";
  html += "<h1>Coverage report</h1><p>Plan by <b>" + HtmlEscape(plan.generator) + "</b>, mission " +
          HtmlEscape(plan.mission_file.string()) + ", proxy " + HtmlEscape(plan.proxy.path.filename().string()) + ".</p>\n";

  const nlohmann::ordered_json& p = coverage["plan"];
  auto plan_value = [&](const char* key, const char* format, double scale = 1) {
    return p.contains(key) && p[key].is_number() ? Num(p[key].get<double>() * scale, format) : std::string("-");
  };
  html += "<h2>Summary</h2><table>";
  html += SummaryRow("coverage", Pct(s.Fraction()) + " of " + Num(s.target_area_m2, "%.2f") + " m² (" +
                                     Num(s.covered_area_m2, "%.2f") + " m² covered)");
  html += SummaryRow("target GSD", Mm(target_gsd) + " (counted up to " + Mm((1 + e.criteria.gsd_tolerance) * target_gsd) + ")");
  html += SummaryRow("best GSD p50 / p95", Mm(s.gsd_m.p50) + " / " + Mm(s.gsd_m.p95));
  html += SummaryRow("median GSD p50 / p95", Mm(s.median_gsd_m.p50) + " / " + Mm(s.median_gsd_m.p95));
  html += SummaryRow("views p50 / p95", Num(s.views.p50, "%.0f") + " / " + Num(s.views.p95, "%.0f"));
  html += SummaryRow("covered means", ">= " + std::to_string(e.criteria.min_views) + " views at the GSD, parallax >= " +
                                          Num(e.criteria.min_parallax_deg, "%g") + " deg, incidence <= " +
                                          Num(e.options.visibility.max_incidence_deg, "%g") + " deg");
  html += SummaryRow("photos / strips", plan_value("photos", "%.0f") + " / " + plan_value("strips", "%.0f"));
  html += SummaryRow("path length / climb", plan_value("path_length_m", "%.1f") + " m / " + plan_value("climb_m", "%.1f") + " m");
  html += SummaryRow("flight time / energy", plan_value("flight_time_s", "%.1f", 1 / 60.0) + " min / " +
                                                 plan_value("energy_wh", "%.1f") + " Wh");
  html += SummaryRow("target rule", e.target.rule);
  html += SummaryRow("mesh", std::to_string(mesh.NumTriangles()) + " triangles, " + std::to_string(e.samples) +
                                 " samples, " + std::to_string(e.rays) + " occlusion rays");
  html += "</table>\n";

  std::vector<std::string> warnings = e.warnings;
  for (const PlanWarning& w : plan.warnings) warnings.push_back("plan: " + w.message);
  if (!warnings.empty()) {
    html += "<h2>Warnings</h2><ul>";
    for (const std::string& w : warnings) html += "<li class=\"warn\">" + HtmlEscape(w) + "</li>";
    html += "</ul>\n";
  }

  // Pictures: three directions x three colourings; the viewpoints and path over the top views.
  std::vector<Eigen::Vector3d> centers = ViewCenters(plan);
  std::vector<Rgb> gsd(mesh.NumTriangles()), views(mesh.NumTriangles()), covered(mesh.NumTriangles());
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    gsd[t] = GsdColor(e.triangles[t], target_gsd);
    views[t] = ViewsColor(e.triangles[t]);
    covered[t] = CoveredColor(e.triangles[t], e.target.mask[t] != 0);
  }
  struct Direction {
    const char* name;
    Eigen::Vector3d direction, up;
    bool overlay;
  };
  const Direction directions[] = {{"top", -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(), true},
                                  {"from the south", Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), false},
                                  {"from the east", -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), false}};
  const std::pair<const char*, const std::vector<Rgb>*> colourings[] = {{"best GSD", &gsd}, {"view count", &views}, {"covered", &covered}};
  html += "<h2>Pictures</h2><p class=\"legend\">GSD: <span style=\"background:" + Hex({40, 90, 220}) +
          "\"></span>&le; half the target <span style=\"background:" + Hex({40, 180, 70}) + "\"></span>target <span style=\"background:" +
          Hex({240, 220, 40}) + "\"></span>1.4&times; <span style=\"background:" + Hex({215, 40, 35}) +
          "\"></span>&ge; 2&times; <span style=\"background:#969696\"></span>not seen. Views: <span style=\"background:" +
          Hex({215, 40, 35}) + "\"></span>1 <span style=\"background:" + Hex({245, 140, 40}) + "\"></span>2 <span style=\"background:" +
          Hex({240, 220, 40}) + "\"></span>3-4 <span style=\"background:" + Hex({40, 180, 70}) + "\"></span>5-8 <span style=\"background:" +
          Hex({40, 90, 220}) + "\"></span>9+. Covered: <span style=\"background:" + Hex({40, 180, 70}) +
          "\"></span>yes <span style=\"background:" + Hex({215, 40, 35}) + "\"></span>no <span style=\"background:#cdcdcd\"></span>not a target.</p>\n";
  for (const Direction& d : directions) {
    // Framed on the target (and the viewpoints from the top), not the whole model.
    const OrthoView view = FitOrthoView(mesh, d.overlay ? centers : std::vector<Eigen::Vector3d>{}, d.direction, d.up,
                                        picture_size_px, e.target.mask);
    html += "<div class=\"pics\">";
    for (const auto& [name, colours] : colourings) {
      const std::string png = Base64(EncodePng(RenderOrtho(mesh, *colours, view)));
      html += "<figure><svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(view.width) + "\" height=\"" +
              std::to_string(view.height) + "\"><image width=\"" + std::to_string(view.width) + "\" height=\"" +
              std::to_string(view.height) + "\" href=\"data:image/png;base64," + png + "\"/>";
      if (d.overlay) {
        std::string points;
        for (const Waypoint& w : plan.path) {
          const Eigen::Vector2d q = view.Pixel(w.position_m);
          points += Num(q.x(), "%.1f") + "," + Num(q.y(), "%.1f") + " ";
        }
        if (!points.empty()) html += "<polyline points=\"" + points + "\" fill=\"none\" stroke=\"#333\" stroke-width=\"0.8\"/>";
        for (const Eigen::Vector3d& c : centers) {
          const Eigen::Vector2d q = view.Pixel(c);
          html += "<circle cx=\"" + Num(q.x(), "%.1f") + "\" cy=\"" + Num(q.y(), "%.1f") + "\" r=\"1.6\" fill=\"#222\"/>";
        }
      }
      html += "</svg><figcaption>" + HtmlEscape(std::string(name) + ", " + d.name) +
              (d.overlay ? " (dots: viewpoints, line: path)" : "") + "</figcaption></figure>";
    }
    html += "</div>\n";
  }

  html += "<h2>Histograms</h2><div class=\"pics\">";
  std::vector<std::pair<std::string, double>> view_bars;
  std::vector<std::string> view_colors;
  for (size_t v = 0; v < e.mission.view_histogram_area_m2.size(); ++v) {
    view_bars.emplace_back(std::to_string(v) + (v + 1 == e.mission.view_histogram_area_m2.size() ? "+" : ""),
                           e.mission.view_histogram_area_m2[v]);
    TriangleMetrics m;
    m.views = static_cast<int>(v);
    view_colors.push_back(Hex(ViewsColor(m)));
  }
  html += BarChart("Target area by view count", view_bars, "m²", view_colors);
  std::vector<std::pair<std::string, double>> gsd_bars;
  std::vector<std::string> gsd_colors;
  for (size_t b = 0; b < e.mission.gsd_histogram_area_m2.size(); ++b) {
    const double from = b * e.mission.gsd_histogram_bin_m;
    gsd_bars.emplace_back(Num(1000 * from, "%.3g") + (b + 1 == e.mission.gsd_histogram_area_m2.size() ? "+" : ""),
                          e.mission.gsd_histogram_area_m2[b]);
    TriangleMetrics m;
    m.views = 1;
    m.best_gsd_m = static_cast<float>(from + 0.5 * e.mission.gsd_histogram_bin_m);
    gsd_colors.push_back(Hex(GsdColor(m, target_gsd)));
  }
  html += BarChart("Seen target area by best GSD (mm)", gsd_bars, "m²", gsd_colors);
  std::vector<std::pair<std::string, double>> reason_bars;
  for (int r = 1; r < kNumReasons; ++r) {
    reason_bars.emplace_back(UncoveredReasonName(static_cast<UncoveredReason>(r)), s.area_by_reason[r]);
  }
  html += BarChart("Uncovered target area by reason", reason_bars, "m²", std::vector<std::string>(kNumReasons, "#d0402a"));
  html += "</div>\n";

  html += "<h2>Objects</h2><table><tr><th>object</th><th>type</th>" + std::string(kSummaryHeader) + "<th>rule</th></tr>";
  for (size_t i = 0; i < e.target.objects.size(); ++i) {
    const ObjectTarget& object = e.target.objects[i];
    html += "<tr><td>" + HtmlEscape(object.name) + "</td><td>" + HtmlEscape(object.type) + "</td>" + SummaryCells(e.mission.objects[i]) +
            "<td style=\"text-align:left\">" + HtmlEscape(object.rule) + "</td></tr>";
    for (const auto& [face, summary] : e.mission.object_faces[i]) {
      html += "<tr><td>&nbsp;&nbsp;face " + (face == -2 ? std::string("top") : std::to_string(face)) + "</td><td></td>" +
              SummaryCells(summary) + "<td></td></tr>";
    }
  }
  html += "</table>\n<h2>Mesh groups</h2><table><tr><th>group</th>" + std::string(kSummaryHeader) + "</tr>";
  for (const auto& [group, summary] : e.mission.groups) html += "<tr><td>" + HtmlEscape(group) + "</td>" + SummaryCells(summary) + "</tr>";
  html += "</table>\n<p>Definitions: docs/evaluation.md. Reasons: not_seen (no view sees it), too_oblique (only views "
          "beyond the incidence limit), gsd_too_coarse, single_view, too_few_views, low_parallax.</p></body></html>\n";
  return html;
}

}  // namespace nook::evaluation
