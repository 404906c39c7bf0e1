#include "apps/pipeline.h"

#include <algorithm>
#include <chrono>
#include <vector>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <nlohmann/json.hpp>

#include "apps/command.h"
#include "apps/run_report.h"
#include "apps/stages.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/json_reader.h"
#include "core/logging.h"
#include "core/mission.h"
#include "core/mission_checks.h"
#include "core/version.h"
#include "renderer/backend.h"
#if NOOK_HAVE_ORTHO
#include "ortho/ortho.h"
#endif

namespace nook::cli {
namespace fs = std::filesystem;
using nlohmann::json;

const std::vector<std::string>& PipelineStageNames() {
  static const std::vector<std::string> names = {"plan", "render", "evaluate", "ortho", "baselines", "report"};
  return names;
}

namespace {

// FNV-1a, 64 bit: a fingerprint of stage inputs, not a security hash.
uint64_t Fnv1a(const std::string& bytes, uint64_t hash = 1469598103934665603ull) {
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  return hash;
}

std::string Hex(uint64_t value) {
  char buffer[17];
  std::snprintf(buffer, sizeof(buffer), "%016llx", static_cast<unsigned long long>(value));
  return buffer;
}

// Streamed, so a multi-GB dom.tif is hashed without being held in memory.
uint64_t StreamFnv1a(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> buffer(1 << 20);
  uint64_t hash = 1469598103934665603ull;
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    hash = Fnv1a(std::string(buffer.data(), static_cast<size_t>(in.gcount())), hash);
  }
  return hash;
}

std::string FileFingerprint(const fs::path& path) {
  if (!fs::exists(path)) return "missing:" + path.string();
  return Hex(StreamFnv1a(path));
}

// "<path> <size> <hash>" per output file (folders: every regular file in them, sorted; the
// stamps' own .nook folder and the report's *_preview.jpg beside the TIFFs left out), so a
// truncated or edited output runs its stage again.
std::string OutputsFingerprint(const std::vector<fs::path>& outputs) {
  std::string text;
  for (const fs::path& output : outputs) {
    std::vector<fs::path> files;
    std::error_code error;
    if (fs::is_directory(output, error)) {
      for (const auto& entry : fs::recursive_directory_iterator(output, error)) {
        const std::string name = entry.path().filename().string();
        if (entry.is_regular_file(error) && entry.path().string().find("/.nook/") == std::string::npos &&
            name.find("_preview.") == std::string::npos) {
          files.push_back(entry.path());
        }
      }
      std::sort(files.begin(), files.end());
    } else {
      files.push_back(output);
    }
    for (const fs::path& file : files) {
      if (!fs::is_regular_file(file, error)) {
        text += "missing " + file.string() + "\n";
        continue;
      }
      text += file.string() + " " + std::to_string(fs::file_size(file, error)) + " " + FileFingerprint(file) + "\n";
    }
  }
  return text;
}

// Removes every output file whose "<path> <size> <hash>" line is not in the stamp the stage last
// wrote (truncated, edited), so a resumable stage (render reuses images on disk) writes it anew.
void RemoveChangedOutputs(const std::string& stamp, const std::vector<fs::path>& outputs) {
  std::set<std::string> recorded;
  std::istringstream lines(stamp);
  for (std::string line; std::getline(lines, line);) recorded.insert(line);
  std::istringstream current(OutputsFingerprint(outputs));
  for (std::string line; std::getline(current, line);) {
    if (recorded.count(line) || line.rfind("missing ", 0) == 0) continue;
    const size_t hash = line.rfind(' '), size = hash == std::string::npos ? hash : line.rfind(' ', hash - 1);
    if (size == std::string::npos) continue;
    const fs::path file = line.substr(0, size);
    NOOK_LOG(kInfo) << file.string() << " changed since its stage wrote it; written again";
    std::error_code error;
    fs::remove(file, error);
  }
}

// The mission's "run" section (core/mission_checks.h ReadRunSpec, which ParseMission already
// applied) and what the pipeline needs of its "ortho" section, which belongs to `nook ortho`.
struct RunSettings {
  RunSpec run;
  bool ortho_gsd_given = false;    // ortho.gsd_m in the mission
  bool ortho_dodge_given = false;  // ortho.dodge in the mission
};

// Also checks, before any stage runs, what the ortho stage would refuse later: the `ortho` section
// and the syntax of run.ortho_views, with the ortho module's own parsers.
RunSettings ReadRunSettings(const Mission& mission) {
  RunSettings settings;
  const std::string file = mission.file.string();
  settings.run = ReadRunSpec(mission.run, file);
#if NOOK_HAVE_ORTHO
  ReadOrthoOptions(mission);
  ReadRunOrthoViews(mission);
#endif
  settings.ortho_gsd_given = mission.ortho.is_object() && mission.ortho.contains("gsd_m");
  settings.ortho_dodge_given = mission.ortho.is_object() && mission.ortho.contains("dodge");
  return settings;
}

// The mission without the sections a stage does not read, as canonical text.
std::string MissionWithout(const Mission& mission, const std::vector<std::string>& keys) {
  json copy = mission.raw;
  for (const std::string& key : keys) copy.erase(key);
  return copy.dump();
}

// One line per stage result at info level (the commands print theirs on stdout).
void LogStage(const std::string& stage, int count, const std::string& what) {
  NOOK_LOG(kInfo) << "stage " << stage << ": " << count << " " << what;
}

struct StageRunner {
  const PipelineOptions& options;
  PipelineSummary* summary;

  bool Selected(const std::string& stage) const {
    return options.stages.empty() ||
           std::find(options.stages.begin(), options.stages.end(), stage) != options.stages.end();
  }

  bool FailedStage(const std::string& stage) const {
    return std::any_of(summary->stages.begin(), summary->stages.end(),
                       [&](const StageResult& s) { return s.name == stage && s.failed; });
  }

  // Runs `body` unless the stamp matches `fingerprint` and every output exists with the size and
  // hash the stamp recorded when the stage wrote it, or a stage in `needs` failed.
  void Run(const std::string& stage, const std::vector<std::string>& needs, const std::string& fingerprint,
           const std::vector<fs::path>& outputs, const std::function<void()>& body) {
    StageResult result;
    result.name = stage;
    if (!Selected(stage)) {
      result.note = "not selected";
      summary->stages.push_back(result);
      return;
    }
    for (const std::string& need : needs) {
      if (!FailedStage(need)) continue;
      result.failed = true;
      result.note = "not run: the " + need + " stage failed";
      NOOK_LOG(kWarning) << "stage " << stage << ": " << result.note;
      summary->stages.push_back(result);
      return;
    }
    const fs::path stamp = options.out_dir / ".nook" / (stage + ".stamp");
    const std::string stamp_text = std::string("nook ") + Version() + "\n" + fingerprint + "\n";
    const bool outputs_exist =
        std::all_of(outputs.begin(), outputs.end(), [](const fs::path& p) { return fs::exists(p); });
    if (!options.force && outputs_exist && fs::is_regular_file(stamp) &&
        ReadFile(stamp) == stamp_text + OutputsFingerprint(outputs)) {
      result.skipped = true;
      result.note = "inputs unchanged";
      NOOK_LOG(kInfo) << "stage " << stage << ": inputs unchanged, skipped";
      summary->stages.push_back(result);
      return;
    }
    if (!options.force && fs::is_regular_file(stamp)) RemoveChangedOutputs(ReadFile(stamp), outputs);
    NOOK_LOG(kInfo) << "stage " << stage << " ...";
    const auto start = std::chrono::steady_clock::now();
    fs::remove(stamp);  // a failed stage must run again next time
    try {
      body();
    } catch (const Error& error) {  // the mission was checked before any stage: this is the stage's
      result.error = error.what();
    } catch (const std::bad_alloc&) {
      result.error = "out of memory (a raster or a model too large for this machine: see docs/limits.md)";
    } catch (const std::exception& error) {  // a library's own (OpenCV, GDAL through a wrapper)
      result.error = error.what();
    }
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!result.error.empty()) {
      result.failed = true;
      result.note = "failed";
      NOOK_LOG(kError) << "stage " << stage << " failed: " << result.error;
      summary->stages.push_back(result);
      return;
    }
    result.ran = true;
    WriteFileAtomically(stamp, stamp_text + OutputsFingerprint(outputs));
    NOOK_LOG(kInfo) << "stage " << stage << " done in " << result.seconds << " s";
    summary->stages.push_back(result);
  }
};

}  // namespace

bool PipelineSummary::Failed() const {
  return std::any_of(stages.begin(), stages.end(), [](const StageResult& s) { return s.failed; });
}

PipelineSummary RunPipeline(const PipelineOptions& options) {
  for (const std::string& stage : options.stages) {
    const auto& names = PipelineStageNames();
    if (std::find(names.begin(), names.end(), stage) == names.end()) {
      throw InputError("--stages: unknown stage \"" + stage + "\" (plan, render, evaluate, ortho, baselines, report)");
    }
  }
  const Mission mission = LoadMission(options.mission);  // validates everything before any work
  const RunSettings settings = ReadRunSettings(mission);
  const fs::path out = options.out_dir;
  CreateDirectories(out);
  PipelineSummary summary;
  StageRunner runner{options, &summary};
  const std::string mission_path = mission.file.string();
  const std::string proxy = FileFingerprint(mission.proxy.path);
  const fs::path plan_json = out / "plan" / "plan.json";

  runner.Run("plan", {}, MissionWithout(mission, {"run", "ortho", "evaluation"}) + proxy, {plan_json}, [&] {
    const PlanStageResult plan = RunPlanStage({mission.file, out / "plan", {}});
    LogStage("plan", plan.plan.NumViewpoints(), "viewpoints, " + plan.outcome.path.BriefReport());
    if (plan.outcome.exit_code != 0) {
      throw Error("the plan is not flyable (exit " + std::to_string(plan.outcome.exit_code) + "): " +
                  (plan.outcome.violations.empty() ? plan.outcome.path.message : plan.outcome.violations.front()));
    }
  });

  const int render_width = options.full_size_previews ? 0 : settings.run.preview_width_px;
  runner.Run("render", {"plan"},
             FileFingerprint(plan_json) + std::to_string(render_width) + settings.run.backend + settings.run.outputs,
             {out / "render"}, [&] {  // every image: a truncated JPEG runs the stage again
               RenderStageOptions render{plan_json, {}};
               render.images.out_dir = out / "render";
               render.images.render.backend = ParseRenderBackend(settings.run.backend);
               render.images.width_px = render_width;
               ParseImageOutputs(settings.run.outputs, &render.images);
               const ImageSetSummary summary = RunRenderStage(render);
               LogStage("render", summary.rendered, "images rendered, " + std::to_string(summary.skipped) + " reused");
             });

  runner.Run("evaluate", {"plan"}, FileFingerprint(plan_json) + MissionWithout(mission, {"run", "ortho"}),
             {out / "evaluation" / "coverage.json"}, [&] {
               EvaluateStageOptions evaluate;
               evaluate.plan = plan_json;
               evaluate.out_dir = out / "evaluation";
               const EvaluateStageResult result = RunEvaluateStage(evaluate);
               for (const std::string& w : result.warnings) NOOK_LOG(kWarning) << w;
               LogStage("evaluate", result.views, "views, coverage " + std::to_string(100 * result.target.Fraction()) + " %");
             });

  // The DOM and facades depend on the proxy, its placement and the ortho settings only (and on the
  // GSD, their default pixel size).
  json ortho_inputs = {mission.raw["proxy"], mission.raw.value("ortho", json()), mission.requirements.gsd_m,
                       settings.run.ortho_views};
  runner.Run("ortho", {}, ortho_inputs.dump() + proxy, {out / "ortho"}, [&] {
#if NOOK_HAVE_ORTHO
    for (const std::string& view : settings.run.ortho_views) {
      OrthoOptions ortho = OrthoOptionsForView(mission, view);
      ortho.out_dir = out / "ortho";
      // Defaults of a run: Wallis dodging, and a DOM/facade pixel of twice the photo GSD (the proxy's
      // textures rarely carry more), with no floor: a 1 mm statue mission gets a 2 mm DOM. The
      // mission's ortho section overrides both; the options files record what was used.
      if (!settings.ortho_dodge_given) ortho.dodge.method = DodgeMethod::kWallis;
      if (!settings.ortho_gsd_given) ortho.gsd_m = 2 * mission.requirements.gsd_m;
      const OrthoSummary summary = RunOrthoStage(mission, ortho);
      // A view with nothing to show (a statue has no facade plane) is the model's, not an error.
      if (summary.images.empty()) NOOK_LOG(kWarning) << "the " << view << " view has nothing to show: no image written";
      LogStage("ortho " + view, static_cast<int>(summary.images.size()), "images");
    }
#else
    throw Error("this nook was built without the ortho module");
#endif
  });

  if (!options.baselines.empty()) {
    runner.Run("baselines", {}, MissionWithout(mission, {"run", "ortho"}) + proxy + [&] {
      std::string names;
      for (const std::string& b : options.baselines) names += b + ",";
      return names;
    }(), {out / "comparison" / "compare.json"}, [&] {
      std::vector<std::string> compare = {(out / "evaluation").string()};
      for (const std::string& baseline : options.baselines) {
        const fs::path dir = out / ("baseline_" + baseline);
        RunBaselineStage(baseline, mission.file, dir);
        EvaluateStageOptions evaluate;
        evaluate.plan = dir / "plan.json";
        evaluate.out_dir = dir / "evaluation";
        RunEvaluateStage(evaluate);
        compare.push_back(evaluate.out_dir.string());
      }
      NOOK_LOG(kInfo) << "comparison:\n" << RunCompareStage(compare, out / "comparison");
    });
  }

  // The report always runs: it is cheap and reflects whatever the other stages left.
  if (runner.Selected("report")) {
    const auto start = std::chrono::steady_clock::now();
    StageResult report{"report", false, true, 0.0, ""};
    summary.index_html = WriteRunReport(mission, out, summary);
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    summary.stages.push_back(report);
  }
  return summary;
}

}  // namespace nook::cli
