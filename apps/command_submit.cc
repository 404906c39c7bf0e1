// nook submit slurm MISSION.json --shards N --out DIR: the plan, an array of N render + evaluate
// shards and their merge as Slurm jobs chained by afterok dependencies (apps/job_array.h).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "apps/job_array.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/mission.h"
#include "core/mission_checks.h"

namespace nook::cli {
namespace fs = std::filesystem;

namespace {

// The running binary, so that the nodes run the same nook (a shared file system is assumed).
fs::path ThisBinary() {
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (error) throw Error("cannot find the nook binary (/proc/self/exe): " + error.message());
  return self;
}

}  // namespace

Command MakeSubmitCommand() {
  return {"submit", "submit a mission's plan, render and evaluate shards and their merge to Slurm",
          [](const std::vector<std::string>& args) {
            CLI::App app("nook submit slurm: the plan, a job array of render + evaluate shards, and their merge",
                         "nook submit");
            std::string scheduler, mission_path, out_dir;
            JobArraySpec spec;
            bool dry_run = false, no_render = false;
            std::optional<int> width;
            app.add_option("scheduler", scheduler, "slurm")->required()->check(CLI::IsMember({"slurm"}));
            app.add_option("mission", mission_path, "mission JSON file")->required();
            app.add_option("--out", out_dir, "output folder (plan/, render/, shards/, evaluation/, slurm/)")->required();
            app.add_option("--shards", spec.shards, "array tasks, each a share of the views")->required();
            app.add_option("--render-width", width, "preview width in px (default: the mission's run.preview_width_px; 0: full size)");
            app.add_flag("--no-render", no_render, "evaluate only, no previews");
            app.add_option("--partition", spec.partition, "#SBATCH --partition");
            app.add_option("--time-limit", spec.time_limit, "#SBATCH --time, e.g. 01:00:00");
            app.add_option("--cpus-per-task", spec.cpus_per_task, "#SBATCH --cpus-per-task");
            app.add_flag("--dry-run", dry_run, "write the scripts and print the sbatch commands; submit nothing");
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;

            const Mission mission = LoadMission(mission_path);  // a bad mission is refused before any job
            const RunSpec run = ReadRunSpec(mission.run, mission.file.string());
            spec.nook = ThisBinary();
            spec.mission = mission.file;
            spec.out_dir = fs::absolute(out_dir).lexically_normal();
            spec.render = !no_render;
            spec.render_width_px = width.value_or(run.preview_width_px);
            if (spec.render_width_px < 0) throw InputError("--render-width: must be >= 0");
            const std::vector<JobScript> scripts = MakeSlurmScripts(spec);
            const std::vector<fs::path> paths = WriteJobScripts(spec, scripts);
            if (dry_run) {
              for (size_t i = 0; i < paths.size(); ++i) {
                std::printf("sbatch --parsable%s %s\n", i == 0 ? "" : " --dependency=afterok:<previous job>",
                            paths[i].c_str());
              }
              return 0;
            }
            const std::vector<std::string> ids = SubmitSlurm(paths);
            nlohmann::ordered_json jobs = {{"scheduler", "slurm"}, {"shards", spec.shards}};
            for (size_t i = 0; i < ids.size(); ++i) jobs[scripts[i].name] = ids[i];
            WriteFileAtomically(spec.out_dir / "slurm" / "jobs.json", jobs.dump(1) + "\n");
            std::printf("submitted: plan %s, shards %s_[0-%d], merge %s; outputs in %s\n", ids[0].c_str(),
                        ids[1].c_str(), spec.shards - 1, ids[2].c_str(), spec.out_dir.c_str());
            return 0;
          }};
}

}  // namespace nook::cli
