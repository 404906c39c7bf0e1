// nook run MISSION.json --out DIR and nook demo: every deliverable of a mission in one command.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "apps/pipeline.h"
#include "core/error.h"

namespace nook::cli {
namespace fs = std::filesystem;

namespace {

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

void PrintSummary(const PipelineSummary& summary) {
  std::printf("%-10s %-28s %8s\n", "stage", "status", "seconds");
  double total = 0;
  for (const StageResult& stage : summary.stages) {
    const std::string status = stage.ran ? "ran" : stage.skipped ? "skipped (inputs unchanged)" : stage.note;
    std::printf("%-10s %-28s %8.1f\n", stage.name.c_str(), status.c_str(), stage.seconds);
    if (!stage.error.empty()) std::fprintf(stderr, "nook run: stage %s failed: %s\n", stage.name.c_str(), stage.error.c_str());
    total += stage.seconds;
  }
  std::printf("%-10s %-28s %8.1f\n", "total", "", total);
  // Stages that stop before the report (--stages plan) leave no index.html to open.
  if (!summary.index_html.empty() && fs::exists(summary.index_html)) std::printf("open %s\n", summary.index_html.c_str());
}

// assets/ of the source tree (compiled in), else beside the binary (build/apps/nook -> ../../assets).
fs::path AssetsDir() {
  const fs::path compiled = NOOK_SOURCE_ASSETS_DIR;
  if (fs::exists(compiled / "tower" / "mission.json")) return compiled;
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  for (fs::path dir = self.parent_path(); !dir.empty() && dir != dir.root_path(); dir = dir.parent_path()) {
    if (fs::exists(dir / "assets" / "tower" / "mission.json")) return dir / "assets";
  }
  throw Error("bundled assets not found (looked in " + compiled.string() + " and above " + self.string() + ")");
}

}  // namespace

Command MakeRunCommand() {
  return {"run", "plan, export, render previews, evaluate, ortho, report: every deliverable of a mission",
          [](const std::vector<std::string>& args) {
            CLI::App app("nook run: every deliverable of a mission into one folder with an index.html", "nook run");
            PipelineOptions options;
            std::string mission, out, stages, baselines;
            app.add_option("mission", mission, "mission JSON file")->required();
            app.add_option("--out", out, "output directory")->required();
            app.add_option("--stages", stages, "comma list of plan, render, evaluate, ortho, baselines, report");
            app.add_option("--baselines", baselines, "comma list of orbit, structure-scan, oblique-grid to compare");
            app.add_flag("--force", options.force, "run every selected stage even when its inputs are unchanged");
            app.add_flag("--full-size", options.full_size_previews, "render previews at the camera's full size");
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;
            options.mission = mission;
            options.out_dir = out;
            options.stages = SplitList(stages);
            options.baselines = SplitList(baselines);
            const PipelineSummary summary = RunPipeline(options);
            PrintSummary(summary);
            return summary.Failed() ? 1 : 0;
          }};
}

Command MakeDemoCommand() {
  return {"demo", "run the bundled tower mission (assets/tower) with an orbit baseline for comparison",
          [](const std::vector<std::string>& args) {
            CLI::App app("nook demo: the bundled tower mission, every deliverable, compared with an orbit", "nook demo");
            PipelineOptions options;
            std::string out = "out/demo";
            app.add_option("--out", out, "output directory (default out/demo)");
            app.add_flag("--force", options.force, "run every stage even when its inputs are unchanged");
            app.add_flag("--full-size", options.full_size_previews, "render previews at the camera's full size");
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;
            options.mission = AssetsDir() / "tower" / "mission.json";
            options.out_dir = out;
            options.baselines = {"orbit"};
            const PipelineSummary summary = RunPipeline(options);
            PrintSummary(summary);
            return summary.Failed() ? 1 : 0;
          }};
}

}  // namespace nook::cli
