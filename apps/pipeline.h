// `nook run`: mission in, every deliverable out. Stages run the CLI commands in-process, each into
// its own folder of the output directory, and are skipped when their inputs are unchanged (a
// fingerprint of the inputs is stored in DIR/.nook/<stage>.stamp), so editing only the ortho
// settings re-runs only the ortho stage.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace nook::cli {

struct PipelineOptions {
  std::filesystem::path mission;
  std::filesystem::path out_dir;
  std::vector<std::string> stages;  // subset of PipelineStageNames(); empty = all
  bool force = false;               // run stages even when their inputs are unchanged
  bool full_size_previews = false;  // render at the camera's full size instead of the preview size
  std::vector<std::string> baselines;  // e.g. {"orbit"}: planned, evaluated and compared too
};

struct StageResult {
  std::string name;
  bool skipped = false;  // inputs unchanged since the last run
  bool ran = false;
  double seconds = 0.0;
  std::string note;      // why a stage did not run ("no planner in this build")
  bool failed = false;   // it ran and failed (`error`), or a stage it needs did (`note`)
  std::string error;
};

struct PipelineSummary {
  std::vector<StageResult> stages;
  std::filesystem::path index_html;
  bool Failed() const;  // any stage
};

// "plan", "render", "evaluate", "ortho", "baselines", "report".
const std::vector<std::string>& PipelineStageNames();

// Runs the pipeline; throws nook::InputError for a bad mission or stage name. A stage that fails
// (nook::Error, out of memory) is recorded with its reason and its stamp is not written, so the
// next run retries it; the stages that do not need it still run (ortho and baselines need no
// plan), and the report shows the failure. The caller exits non-zero when summary.Failed().
PipelineSummary RunPipeline(const PipelineOptions& options);

}  // namespace nook::cli
