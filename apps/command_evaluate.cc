// nook evaluate PLAN.json --out DIR: what a plan will capture (coverage.json, triangles.csv,
// coverage.ply, report.html). --shard K/N evaluates a share of the views into DIR; --merge DIR...
// combines the shares into the same outputs as a single run.
#include <cstdio>
#include <sstream>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "apps/stages.h"
#include "core/error.h"
#include "core/logging.h"
#include "evaluation/evaluate.h"

namespace nook::cli {
namespace {

// "x,y;x,y;..." or "x,y,z" lists of numbers.
std::vector<double> ParseNumbers(const std::string& text, const std::string& option) {
  std::vector<double> values;
  std::string normalised = text;
  for (char& c : normalised) {
    if (c == ';' || c == ',') c = ' ';
  }
  std::stringstream numbers(normalised);
  double v;
  while (numbers >> v) values.push_back(v);
  if (!numbers.eof()) throw InputError(option + " = \"" + text + "\": not a list of numbers");
  return values;
}

void ParseShard(const std::string& text, int* index, int* count) {
  const size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    *index = std::stoi(text.substr(0, slash));
    *count = std::stoi(text.substr(slash + 1));
  } catch (const std::exception&) {
    throw InputError("--shard = \"" + text + "\": expected K/N, e.g. 0/4");
  }
  if (*count < 1 || *index < 0 || *index >= *count) throw InputError("--shard = \"" + text + "\": need 0 <= K < N");
}

}  // namespace

Command MakeEvaluateCommand() {
  return {"evaluate", "measure a plan: per-triangle GSD, views, coverage; coverage.json and report.html",
          [](const std::vector<std::string>& args) {
            CLI::App app("nook evaluate: what a plan will capture, at what GSD, and what it misses", "nook evaluate");
            std::string plan_path, out_dir, shard, target_region, target_normal;
            std::vector<std::string> merge_dirs;
            EvaluationOverrides overrides;
            EvaluationTargetSpec selection;
            app.add_option("plan", plan_path, "plan.json")->required();
            app.add_option("--out", out_dir, "output folder")->required();
            app.add_option("--shard", shard, "evaluate share K of N of the views (K/N, 0-based) into --out");
            app.add_option("--merge", merge_dirs, "shard folders to merge into the outputs")->expected(1, -1);
            app.add_option("--max-incidence-deg", overrides.max_incidence_deg, "override evaluation.max_incidence_deg");
            app.add_option("--min-views", overrides.min_views, "override evaluation.min_views");
            app.add_option("--gsd-tolerance", overrides.gsd_tolerance, "override evaluation.gsd_tolerance");
            app.add_option("--min-parallax-deg", overrides.min_parallax_deg, "override evaluation.min_parallax_deg");
            app.add_option("--samples-per-m2", overrides.samples_per_m2, "override evaluation.samples_per_m2");
            app.add_option("--region-margin-m", overrides.region_margin_m, "override evaluation.region_margin_m");
            app.add_option("--target-group", selection.groups, "target: triangles of these mesh groups");
            app.add_option("--target-material", selection.materials, "target: triangles of these materials");
            app.add_option("--target-region", target_region, "target: centroid inside this XY polygon \"x,y;x,y;...\"");
            app.add_option("--target-normal", target_normal, "target: normal within --target-normal-max-deg of \"x,y,z\"");
            app.add_option("--target-normal-max-deg", selection.normal_max_angle_deg, "default 60");
            app.add_flag("--target-all", selection.all, "target: every triangle");
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;
            EvaluateStageOptions stage;
            stage.plan = plan_path;
            stage.out_dir = out_dir;
            stage.overrides = overrides;
            stage.selection = selection;
            if (!target_region.empty()) {
              const std::vector<double> v = ParseNumbers(target_region, "--target-region");
              if (v.size() < 6 || v.size() % 2 != 0) throw InputError("--target-region: need 3 or more x,y points");
              for (size_t i = 0; i < v.size(); i += 2) stage.selection.region_m.emplace_back(v[i], v[i + 1]);
            }
            if (!target_normal.empty()) {
              const std::vector<double> v = ParseNumbers(target_normal, "--target-normal");
              if (v.size() != 3 || Eigen::Vector3d(v[0], v[1], v[2]).norm() == 0) throw InputError("--target-normal: need x,y,z");
              stage.selection.normal = Eigen::Vector3d(v[0], v[1], v[2]).normalized();
            }
            if (!shard.empty()) ParseShard(shard, &stage.shard_index, &stage.shard_count);
            stage.merge.assign(merge_dirs.begin(), merge_dirs.end());
            const EvaluateStageResult result = RunEvaluateStage(stage);
            if (result.shard) {
              std::printf("shard %s: %d views, %lld rays, %zu observations in %.2f s, written to %s\n", shard.c_str(),
                          result.views, static_cast<long long>(result.rays), result.observations, result.trace_seconds,
                          out_dir.c_str());
              return 0;
            }
            for (const std::string& w : result.warnings) NOOK_LOG(kWarning) << w;
            const evaluation::CoverageSummary& s = result.target;
            std::printf("coverage %.2f %% of %.2f m2 (%.2f m2 covered); GSD p50 %.2f mm, p95 %.2f mm; views p50 %.0f; "
                        "%d views, %lld rays, %.2f s; written to %s\n",
                        100 * s.Fraction(), s.target_area_m2, s.covered_area_m2, 1000 * s.gsd_m.p50, 1000 * s.gsd_m.p95,
                        s.views.p50, result.views, static_cast<long long>(result.rays), result.seconds, out_dir.c_str());
            return 0;
          }};
}

}  // namespace nook::cli
