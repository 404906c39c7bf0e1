// Shards on a scheduler (issue #15): the `--shard K/N` + `--merge` design of `nook render` and
// `nook evaluate` as a job array. Three batch scripts: the plan, an array of N tasks (each renders
// and evaluates share K of the views; K from SLURM_ARRAY_TASK_ID, or a Kubernetes Indexed Job's
// JOB_COMPLETION_INDEX), and a merge that depends on the whole array. The merged outputs are the
// same bytes as one process's (tests/apps/slurm_array_test.cc).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace nook::cli {

struct JobArraySpec {
  std::filesystem::path nook;     // the nook binary the nodes run (absolute)
  std::filesystem::path mission;  // absolute
  std::filesystem::path out_dir;  // absolute; plan/, render/, shards/K/, evaluation/ and slurm/ go there
  int shards = 1;                 // array tasks, [1, 10000]
  bool render = true;             // render the previews in the array too
  int render_width_px = 0;        // preview width (0: the camera's full size)
  std::string partition;          // #SBATCH --partition (empty: the cluster's default)
  std::string time_limit;         // #SBATCH --time (empty: the partition's default)
  int cpus_per_task = 0;          // #SBATCH --cpus-per-task (0: the cluster's default)
};

struct JobScript {
  std::string name;  // plan, shards, merge
  std::string text;  // a bash script with #SBATCH lines
};

// The plan, shards and merge scripts, in submission order. Throws nook::InputError on a bad spec.
std::vector<JobScript> MakeSlurmScripts(const JobArraySpec& spec);

// Writes the scripts into out_dir/slurm/ (atomically) and returns their paths.
std::vector<std::filesystem::path> WriteJobScripts(const JobArraySpec& spec, const std::vector<JobScript>& scripts);

// `sbatch --parsable [--dependency=afterok:PREVIOUS] SCRIPT` for each script in turn; returns the
// job ids. Throws nook::Error naming the script when sbatch is missing or refuses it.
std::vector<std::string> SubmitSlurm(const std::vector<std::filesystem::path>& scripts);

// A word for bash: single-quoted, with embedded quotes escaped.
std::string ShellQuote(const std::string& word);

}  // namespace nook::cli
