#include "core/html.h"
#include "apps/run_report.h"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"
#include "core/logging.h"
#if NOOK_HAVE_ORTHO
#include "ortho/raster_io.h"
#endif

namespace nook::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json ReadJsonOrNull(const fs::path& path) {
  if (!fs::exists(path)) return nullptr;
  try {
    return json::parse(ReadFile(path));
  } catch (const std::exception& error) {
    NOOK_LOG(kWarning) << path.string() << ": " << error.what();
    return nullptr;
  }
}

// Value at a dotted path ("coverage.fraction"), null when absent.
json At(const json& document, const std::string& dotted) {
  const json* node = &document;
  std::stringstream parts(dotted);
  std::string key;
  while (std::getline(parts, key, '.')) {
    if (!node->is_object() || !node->contains(key)) return nullptr;
    node = &(*node)[key];
  }
  return *node;
}

std::string Number(const json& value, const char* format, double scale = 1.0) {
  if (!value.is_number()) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value.get<double>() * scale);
  return buffer;
}

// Browsers do not show TIFF: a JPEG preview (at most 2048 px) beside each GeoTIFF / TIFF image.
// A JPEG preview of a GeoTIFF (DOM, facades) at most kPreviewSidePx on its longer side, read
// decimated through the file's overviews: a 400 Mpx DOM costs the preview's memory, not its own.
fs::path PreviewOf(const fs::path& tiff) {
  constexpr int kPreviewSidePx = 2048;
  const fs::path preview = tiff.parent_path() / (tiff.stem().string() + "_preview.jpg");
  if (fs::exists(preview) && fs::last_write_time(preview) >= fs::last_write_time(tiff)) return preview;
#if NOOK_HAVE_ORTHO
  RgbaImage rgba;
  try {
    rgba = RasterFile::Open(tiff)->ReadDecimated(kPreviewSidePx);
  } catch (const Error& error) {
    NOOK_LOG(kWarning) << "no preview of " << tiff.string() << ": " << error.what();
    return {};
  }
  // Composited over white where alpha says nothing was seen; BGR for OpenCV.
  cv::Mat image(rgba.height, rgba.width, CV_8UC3);
  for (int y = 0; y < rgba.height; ++y) {
    for (int x = 0; x < rgba.width; ++x) {
      const uint8_t* p = rgba.Pixel(x, y);
      const int alpha = p[3];
      cv::Vec3b& out = image.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) out[2 - c] = static_cast<uint8_t>((p[c] * alpha + 255 * (255 - alpha) + 127) / 255);
    }
  }
  WriteFileAtomically(preview, [&](const fs::path& temporary) {
    cv::imwrite(temporary.string() + ".jpg", image, {cv::IMWRITE_JPEG_QUALITY, 88});
    fs::rename(temporary.string() + ".jpg", temporary);
  });
  return preview;
#else
  return {};
#endif
}

std::vector<fs::path> FilesIn(const fs::path& dir, const std::vector<std::string>& extensions) {
  std::vector<fs::path> files;
  if (!fs::is_directory(dir)) return files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    if (name.front() == '.' || name.find("_preview.") != std::string::npos) continue;
    for (const std::string& extension : extensions) {
      if (entry.path().extension() == extension) files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

fs::path WriteRunReport(const Mission& mission, const fs::path& out, const PipelineSummary& summary) {
  const json plan = ReadJsonOrNull(out / "plan" / "plan.json");
  const json coverage = ReadJsonOrNull(out / "evaluation" / "coverage.json");
  std::ostringstream html;
  const std::string title = mission.raw.value("name", mission.file.stem().string());
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>nook: " << HtmlEscape(title)
       << "</title>\n<style>body{font-family:sans-serif;margin:2em;max-width:1200px;color:#222}"
          "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:4px 8px;text-align:right}"
          "th{background:#eee}td:first-child,th:first-child{text-align:left}img{max-width:100%;border:1px solid #ccc}"
          ".missing{color:#a00}.grid{display:flex;flex-wrap:wrap;gap:12px}.grid figure{margin:0;max-width:380px}.grid figure.wide{max-width:100%;flex-basis:100%}"
          "</style></head><body>\n";
  html << "<h1>nook: " << HtmlEscape(title) << "</h1>\n<p>Mission <code>" << HtmlEscape(mission.file.string())
       << "</code>, proxy <code>" << HtmlEscape(mission.proxy.path.filename().string()) << "</code>, camera "
       << HtmlEscape(mission.camera.name) << ", target GSD " << mission.requirements.gsd_m * 1000 << " mm, stand-off "
       << Number(mission.StandOffDistanceM(), "%.2f") << " m.</p>\n";

  html << "<h2>Key numbers</h2>\n<table><tr><th>quantity</th><th>value</th></tr>\n";
  auto row = [&](const std::string& name, const std::string& value) {
    html << "<tr><td>" << HtmlEscape(name) << "</td><td>" << HtmlEscape(value) << "</td></tr>\n";
  };
  row("photos", Number(At(plan, "stats.viewpoints"), "%.0f"));
  row("strips", Number(At(plan, "stats.strips"), "%.0f"));
  row("path length (m)", Number(At(plan, "stats.length_m"), "%.1f"));
  row("climb (m)", Number(At(plan, "stats.climb_m"), "%.1f"));
  row("flight time (min)", Number(At(plan, "stats.time_s"), "%.1f", 1.0 / 60));
  row("energy (Wh)", Number(At(plan, "stats.energy_wh"), "%.1f"));
  const json sorties = At(plan, "stats.sorties");
  row("sorties", sorties.is_array() ? std::to_string(sorties.size()) : "-");
  const json sites = At(plan, "stats.takeoff_sites");
  row("take-off sites", sites.is_array() ? std::to_string(sites.size()) : "-");
  const json feasible = At(plan, "stats.feasible");
  row("flyable", feasible.is_boolean() ? (feasible.get<bool>() ? "yes" : "NO: a sortie breaks the battery or waypoint limit") : "-");
  const json georeference = At(plan, "stats.georeference");
  if (georeference.is_object()) {
    const json accuracy = georeference.value("horizontal_accuracy_m", json());
    row("geo-reference", georeference.value("horizontal_operation", std::string("-")) + ", accuracy " +
                             (accuracy.is_number() ? Number(accuracy, "%.2f") + " m" : std::string("unknown")));
  }
  row("coverage at target GSD", Number(At(coverage, "coverage.fraction"), "%.1f %%", 100));
  row("target area (m²)", Number(At(coverage, "coverage.target_area_m2"), "%.1f"));
  row("GSD p50 (mm)", Number(At(coverage, "gsd_m.p50"), "%.2f", 1000));
  row("GSD p95 (mm)", Number(At(coverage, "gsd_m.p95"), "%.2f", 1000));
  row("views per triangle p50", Number(At(coverage, "views.p50"), "%.0f"));
  html << "</table>\n";
  if (plan.is_object() && plan.contains("warnings") && !plan["warnings"].empty()) {
    html << "<h3>Planner warnings</h3><ul>\n";
    for (const json& warning : plan["warnings"]) html << "<li>" << HtmlEscape(warning.value("message", "")) << "</li>\n";
    html << "</ul>\n";
  }

  html << "<h2>Pictures</h2>\n<div class=\"grid\">\n";
  // The overview and the coverage maps take the page's width (readable); the rest are thumbnails.
  auto figure = [&](const fs::path& file, const std::string& caption, bool wide = false) {
    if (file.empty() || !fs::exists(file)) return;
    const std::string relative = fs::relative(file, out).string();
    html << (wide ? "<figure class=\"wide\">" : "<figure>") << "<a href=\"" << HtmlEscape(relative) << "\"><img src=\"" << HtmlEscape(relative) << "\"></a><figcaption>"
         << HtmlEscape(caption) << "</figcaption></figure>\n";
  };
  figure(out / "render" / "overview.jpg", "overview: proxy, path and camera frusta", true);
  figure(out / "render" / "contact_sheet.jpg", "every planned photo (rendered)");
  for (const fs::path& image : FilesIn(out / "evaluation", {".png", ".jpg", ".svg"})) figure(image, image.stem().string(), true);
  for (const fs::path& image : FilesIn(out / "ortho", {".tif", ".tiff"})) figure(PreviewOf(image), image.filename().string());
  for (const fs::path& image : FilesIn(out / "ortho", {".png", ".jpg"})) figure(image, image.filename().string());
  html << "</div>\n";

  if (fs::exists(out / "comparison" / "comparison.md")) {
    html << "<h2>Comparison with baselines</h2>\n<pre>" << HtmlEscape(ReadFile(out / "comparison" / "comparison.md"))
         << "</pre>\n<p><a href=\"comparison/comparison.html\">comparison.html</a></p>\n";
  }

  html << "<h2>Deliverables</h2>\n<ul>\n";
  auto link = [&](const fs::path& file, const std::string& what) {
    const std::string relative = fs::relative(file, out).string();
    if (fs::exists(file)) {
      html << "<li><a href=\"" << HtmlEscape(relative) << "\">" << HtmlEscape(relative) << "</a>: " << HtmlEscape(what) << "</li>\n";
    } else {
      html << "<li class=\"missing\">" << HtmlEscape(relative) << ": " << HtmlEscape(what) << " (not produced)</li>\n";
    }
  };
  link(out / "plan" / "plan.json", "the plan (strips, viewpoints, path, statistics)");
  for (const fs::path& file : FilesIn(out / "plan", {".kmz", ".plan", ".waypoints", ".csv", ".kml", ".geojson"})) {
    link(file, "flight-controller export");
  }
  link(out / "render" / "images", "rendered preview of every planned photo");
  link(out / "render" / "colmap" / "cameras.txt", "COLMAP text model (with images.txt, points3D.txt)");
  link(out / "render" / "cameras.json", "cameras with intrinsics, poses and WGS84 positions");
  link(out / "evaluation" / "report.html", "coverage report");
  link(out / "evaluation" / "coverage.json", "coverage metrics");
  link(out / "evaluation" / "coverage.ply", "proxy coloured by GSD (MeshLab, CloudCompare)");
  link(out / "evaluation" / "triangles.csv", "per-triangle metrics");
  for (const fs::path& file : FilesIn(out / "ortho", {".tif", ".tiff", ".png", ".jpg", ".json", ".tfw", ".pgw"})) {
    link(file, "orthographic image or its sidecar");
  }
  html << "</ul>\n";

  html << "<h2>Stages</h2>\n<table><tr><th>stage</th><th>status</th><th>seconds</th></tr>\n";
  for (const StageResult& stage : summary.stages) {
    std::string status = stage.ran ? "ran" : stage.skipped ? "skipped (inputs unchanged)" : stage.note;
    if (!stage.error.empty()) status += ": " + stage.error;
    html << "<tr" << (stage.failed ? " class=\"missing\"" : "") << "><td>" << HtmlEscape(stage.name) << "</td><td>"
         << HtmlEscape(status) << "</td><td>" << (stage.ran || stage.failed ? Number(stage.seconds, "%.1f") : "-")
         << "</td></tr>\n";
  }
  html << "</table>\n</body></html>\n";
  const fs::path index = out / "index.html";
  WriteFileAtomically(index, html.str());
  return index;
}

}  // namespace nook::cli
