#include "apps/job_array.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>

#include "core/error.h"
#include "core/file_util.h"

namespace nook::cli {
namespace fs = std::filesystem;

std::string ShellQuote(const std::string& word) {
  std::string quoted = "'";
  for (char c : word) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

namespace {

std::string Header(const JobArraySpec& spec, const std::string& name, bool array) {
  const fs::path logs = spec.out_dir / "slurm" / "logs";
  std::string text = "#!/bin/bash\n";
  text += "#SBATCH --job-name=nook-" + name + "\n";
  if (array) text += "#SBATCH --array=0-" + std::to_string(spec.shards - 1) + "\n";
  // %x the job name, %A the array's job id, %a the task, %j the job id.
  text += "#SBATCH --output=" + (logs / (array ? "%x_%A_%a.out" : "%x_%j.out")).string() + "\n";
  if (!spec.partition.empty()) text += "#SBATCH --partition=" + spec.partition + "\n";
  if (!spec.time_limit.empty()) text += "#SBATCH --time=" + spec.time_limit + "\n";
  if (spec.cpus_per_task > 0) text += "#SBATCH --cpus-per-task=" + std::to_string(spec.cpus_per_task) + "\n";
  text += "# Written by nook submit slurm (apps/job_array.h).\nset -euo pipefail\n";
  text += "nook=" + ShellQuote(spec.nook.string()) + "\n";
  text += "out=" + ShellQuote(spec.out_dir.string()) + "\n";
  return text;
}

std::string RenderWidth(const JobArraySpec& spec) {
  return spec.render_width_px > 0 ? " --width " + std::to_string(spec.render_width_px) : "";
}

}  // namespace

std::vector<JobScript> MakeSlurmScripts(const JobArraySpec& spec) {
  if (spec.shards < 1 || spec.shards > 10000) {
    throw InputError("--shards " + std::to_string(spec.shards) + ": must be in [1, 10000]");
  }
  if (!spec.nook.is_absolute() || !spec.mission.is_absolute() || !spec.out_dir.is_absolute()) {
    throw InputError("job scripts need absolute paths (the nodes do not start in this folder)");
  }
  for (const std::string* value : {&spec.partition, &spec.time_limit}) {
    if (value->find_first_of(" \t\n'\"\\$`;") != std::string::npos) {
      throw InputError("--partition / --time-limit \"" + *value + "\": no spaces, quotes or shell characters");
    }
  }
  const std::string n = std::to_string(spec.shards);
  std::vector<JobScript> scripts;

  std::string plan = Header(spec, "plan", false);
  plan += "\"$nook\" plan " + ShellQuote(spec.mission.string()) + " --out \"$out/plan\" -q\n";
  scripts.push_back({"plan", plan});

  std::string shards = Header(spec, "shards", true);
  shards += "# The task index: a Slurm array's, or a Kubernetes Indexed Job's.\n";
  shards += "task=${SLURM_ARRAY_TASK_ID:-${JOB_COMPLETION_INDEX:?neither SLURM_ARRAY_TASK_ID nor JOB_COMPLETION_INDEX is set}}\n";
  if (spec.render) {
    shards += "\"$nook\" render \"$out/plan/plan.json\" --out \"$out/render\" --shard \"$task/" + n + "\"" +
              RenderWidth(spec) + " --no-overview -q\n";
  }
  shards += "\"$nook\" evaluate \"$out/plan/plan.json\" --out \"$out/shards/$task\" --shard \"$task/" + n + "\" -q\n";
  scripts.push_back({"shards", shards});

  std::string merge = Header(spec, "merge", false);
  merge += "shards=()\nfor ((k = 0; k < " + n + "; ++k)); do shards+=(\"$out/shards/$k\"); done\n";
  merge += "\"$nook\" evaluate \"$out/plan/plan.json\" --merge \"${shards[@]}\" --out \"$out/evaluation\" -q\n";
  if (spec.render) {
    // Every image is on disk: this only writes the contact sheet and the overview.
    merge += "\"$nook\" render \"$out/plan/plan.json\" --out \"$out/render\"" + RenderWidth(spec) + " -q\n";
  }
  scripts.push_back({"merge", merge});
  return scripts;
}

std::vector<fs::path> WriteJobScripts(const JobArraySpec& spec, const std::vector<JobScript>& scripts) {
  const fs::path dir = spec.out_dir / "slurm";
  CreateDirectories(dir / "logs");
  std::vector<fs::path> paths;
  for (const JobScript& script : scripts) {
    const fs::path path = dir / (script.name + ".sbatch");
    WriteFileAtomically(path, script.text);
    fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
    paths.push_back(path);
  }
  return paths;
}

std::vector<std::string> SubmitSlurm(const std::vector<fs::path>& scripts) {
  std::vector<std::string> ids;
  for (const fs::path& script : scripts) {
    std::string command = "sbatch --parsable";
    if (!ids.empty()) command += " --dependency=afterok:" + ids.back();
    command += " " + ShellQuote(script.string()) + " 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) throw Error(script.string() + ": could not run sbatch");
    std::string output;
    std::array<char, 512> buffer{};
    while (fgets(buffer.data(), static_cast<int>(buffer.size()), pipe)) output += buffer.data();
    const int status = pclose(pipe);
    while (!output.empty() && (output.back() == '\n' || output.back() == '\r')) output.pop_back();
    if (status != 0) {
      const bool missing = WIFEXITED(status) && WEXITSTATUS(status) == 127;
      throw Error(script.string() + ": " +
                  (missing ? "sbatch not found (Debian: apt-get install slurm-client; or --dry-run writes the "
                             "scripts only)"
                           : "sbatch refused it: " + output));
    }
    // --parsable prints "id" or "id;cluster".
    const std::string id = output.substr(output.rfind('\n') + 1);
    ids.push_back(id.substr(0, id.find(';')));
  }
  return ids;
}

}  // namespace nook::cli
