// nook evaluate PLAN.json --out DIR: what a plan will capture (coverage.json, triangles.csv,
// coverage.ply, report.html). --shard K/N evaluates a share of the views into DIR; --merge DIR...
// combines the shares into the same outputs as a single run.
#include <chrono>
#include <cstdio>
#include <sstream>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/logging.h"
#include "core/mesh_io.h"
#include "core/plan.h"
#include "evaluation/evaluate.h"
#include "evaluation/exposure.h"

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
            evaluation::EvaluateOptions options;
            std::optional<double> max_incidence, gsd_tolerance, min_parallax, samples, margin;
            std::optional<int> min_views;
            app.add_option("plan", plan_path, "plan.json")->required();
            app.add_option("--out", out_dir, "output folder")->required();
            app.add_option("--shard", shard, "evaluate share K of N of the views (K/N, 0-based) into --out");
            app.add_option("--merge", merge_dirs, "shard folders to merge into the outputs")->expected(1, -1);
            app.add_option("--max-incidence-deg", max_incidence, "override evaluation.max_incidence_deg");
            app.add_option("--min-views", min_views, "override evaluation.min_views");
            app.add_option("--gsd-tolerance", gsd_tolerance, "override evaluation.gsd_tolerance");
            app.add_option("--min-parallax-deg", min_parallax, "override evaluation.min_parallax_deg");
            app.add_option("--samples-per-m2", samples, "override evaluation.samples_per_m2");
            app.add_option("--region-margin-m", margin, "override evaluation.region_margin_m");
            app.add_option("--target-group", options.selection.groups, "target: triangles of these mesh groups");
            app.add_option("--target-material", options.selection.materials, "target: triangles of these materials");
            app.add_option("--target-region", target_region, "target: centroid inside this XY polygon \"x,y;x,y;...\"");
            app.add_option("--target-normal", target_normal, "target: normal within --target-normal-max-deg of \"x,y,z\"");
            app.add_option("--target-normal-max-deg", options.selection.normal_max_angle_deg, "default 60");
            app.add_flag("--target-all", options.selection.all, "target: every triangle");
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;
            if (!shard.empty() && !merge_dirs.empty()) throw InputError("--shard and --merge exclude each other");

            const Plan plan = ReadPlan(plan_path);
            std::string mission_problem;
            const Mission mission = MissionOfPlan(plan, &mission_problem);
            if (!mission_problem.empty() && plan.mission.is_object() && !plan.mission.empty()) {
              NOOK_LOG(kWarning) << mission_problem << " (objects and evaluation thresholds fall back to defaults)";
            }
            const evaluation::EvaluateOptions of_mission = evaluation::OptionsForMission(mission);
            options.spec = of_mission.spec;  // the command line's --target-* selection stays
            options.target_rules = of_mission.target_rules;
            if (max_incidence) options.spec.max_incidence_deg = *max_incidence;
            if (min_views) options.spec.min_views = *min_views;
            if (gsd_tolerance) options.spec.gsd_tolerance = *gsd_tolerance;
            if (min_parallax) options.spec.min_parallax_deg = *min_parallax;
            if (samples) options.spec.samples_per_m2 = *samples;
            if (margin) options.spec.region_margin_m = *margin;
            if (!target_region.empty()) {
              const std::vector<double> v = ParseNumbers(target_region, "--target-region");
              if (v.size() < 6 || v.size() % 2 != 0) throw InputError("--target-region: need 3 or more x,y points");
              for (size_t i = 0; i < v.size(); i += 2) options.selection.region_m.emplace_back(v[i], v[i + 1]);
            }
            if (!target_normal.empty()) {
              const std::vector<double> v = ParseNumbers(target_normal, "--target-normal");
              if (v.size() != 3 || Eigen::Vector3d(v[0], v[1], v[2]).norm() == 0) throw InputError("--target-normal: need x,y,z");
              options.selection.normal = Eigen::Vector3d(v[0], v[1], v[2]).normalized();
            }
            if (!shard.empty()) ParseShard(shard, &options.shard_index, &options.shard_count);
            options.Validate();

            const auto start = std::chrono::steady_clock::now();
            const Mesh mesh = LoadMesh(plan.proxy.path, plan.proxy.LoadOptions());
            const evaluation::EvaluateOptions resolved = evaluation::ResolveOptions(plan, options);
            evaluation::SurfaceModel model = evaluation::BuildSurfaceModel(mesh, resolved.spec.samples_per_m2);
            evaluation::ObservationLog log;
            {
              const RayCaster caster(mesh);
              if (!merge_dirs.empty()) {
                std::vector<std::filesystem::path> dirs(merge_dirs.begin(), merge_dirs.end());
                log = evaluation::ReadShards(plan, mesh, resolved, dirs);
              } else {
                log = evaluation::ObserveViews(plan, caster, model, resolved);
              }
              if (shard.empty()) {
                model.exposed = evaluation::ExposedElements(model, caster, evaluation::ExposureOf(resolved));
              }
            }
            const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            if (!shard.empty()) {
              evaluation::WriteShard(plan, mesh, resolved, log, out_dir);
              std::printf("shard %s: %d views, %lld rays, %zu observations in %.2f s, written to %s\n", shard.c_str(),
                          log.views, static_cast<long long>(log.rays), log.observations.size(), seconds, out_dir.c_str());
              return 0;
            }
            const evaluation::Evaluation result =
                evaluation::EvaluateObservations(plan, mesh, model, log, mission.objects, resolved);
            evaluation::WriteEvaluation(plan, mesh, result, out_dir);
            const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            const nlohmann::ordered_json run = {{"seconds", total}, {"trace_seconds", seconds}, {"views", log.views},
                                                {"rays", log.rays}, {"rays_per_s", seconds > 0 ? log.rays / seconds : 0.0}};
            WriteFileAtomically(std::filesystem::path(out_dir) / "run.json", run.dump(1) + "\n");
            for (const std::string& w : result.warnings) NOOK_LOG(kWarning) << w;
            const evaluation::CoverageSummary& s = result.mission.target;
            std::printf("coverage %.2f %% of %.2f m2 (%.2f m2 covered); GSD p50 %.2f mm, p95 %.2f mm; views p50 %.0f; "
                        "%d views, %lld rays, %.2f s; written to %s\n",
                        100 * s.Fraction(), s.target_area_m2, s.covered_area_m2, 1000 * s.gsd_m.p50, 1000 * s.gsd_m.p95,
                        s.views.p50, log.views, static_cast<long long>(log.rays), total, out_dir.c_str());
            return 0;
          }};
}

}  // namespace nook::cli
