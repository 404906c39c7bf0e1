// Shards on a real scheduler (issue #15): a single-node Slurm (munged, slurmctld, slurmd on
// 127.0.0.1, private ports, state and sockets in a temporary folder) runs `nook submit slurm` on
// the bundled tower mission as a 4-task array, and the merged evaluation must be the same bytes as
// one `nook evaluate` of the same plan. Where Slurm or munge is missing or cannot start (no root,
// no Debian packages: scripts/install-deps.sh installs them), the test skips and says why.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "apps/job_array.h"
#include "core/error.h"
#include "core/file_util.h"
#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;

bool OnPath(const std::string& tool) {
  std::string output;
  return testing::RunCommand("command -v " + tool + " || test -x /usr/sbin/" + tool, &output) == 0;
}

// munged, slurmctld and slurmd for one test; stopped (and their state removed) at the end.
class LocalSlurm {
 public:
  explicit LocalSlurm(const fs::path& dir) : dir_(dir) {}
  ~LocalSlurm() {
    std::string output;
    for (const char* pid : {"slurmd.pid", "slurmctld.pid", "munge/munged.pid"}) {
      testing::RunCommand("test -f '" + (dir_ / pid).string() + "' && kill $(cat '" + (dir_ / pid).string() +
                              "') 2>/dev/null; true",
                          &output);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the daemons let go of their files
    std::error_code error;
    fs::remove_all(dir_, error);
  }

  // Empty when the cluster is up, else why it is not.
  std::string Start() {
    if (geteuid() != 0) return "slurmd must run as root here (job credentials for any user)";
    for (const char* tool : {"munged", "slurmctld", "slurmd", "sbatch", "sinfo"}) {
      if (!OnPath(tool)) return std::string(tool) + " not installed (Debian: slurm-wlm, munge)";
    }
    if (!fs::exists("/etc/munge/munge.key")) return "/etc/munge/munge.key missing (the munge package makes it)";
    CreateDirectories(dir_ / "munge");
    CreateDirectories(dir_ / "state");
    CreateDirectories(dir_ / "spool");
    std::string output;
    const std::string munge = (dir_ / "munge").string();
    if (testing::RunCommand("munged -f -S '" + munge + "/munge.socket' --key-file=/etc/munge/munge.key --pid-file='" +
                                munge + "/munged.pid' --log-file='" + munge + "/munged.log' --seed-file='" + munge +
                                "/munged.seed'",
                            &output) != 0) {
      return "munged did not start: " + output;
    }
    std::string host;
    testing::RunCommand("hostname -s", &host);
    while (!host.empty() && (host.back() == '\n' || host.back() == ' ')) host.pop_back();
    // Ports from the process id, so that parallel runs of the suite do not meet.
    const int port = 20000 + static_cast<int>(getpid() % 20000);
    const std::string d = dir_.string();
    std::ofstream(dir_ / "slurm.conf")
        << "ClusterName=nooktest\nSlurmctldHost=" << host << "(127.0.0.1)\nSlurmctldPort=" << port
        << "\nSlurmdPort=" << port + 1 << "\nAuthType=auth/munge\nCredType=cred/munge\nAuthInfo=socket=" << munge
        << "/munge.socket\nProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nSelectType=select/cons_tres\n"
        << "SelectTypeParameters=CR_CPU\nSchedulerType=sched/backfill\nMpiDefault=none\nReturnToService=2\n"
        << "StateSaveLocation=" << d << "/state\nSlurmdSpoolDir=" << d << "/spool\nSlurmctldPidFile=" << d
        << "/slurmctld.pid\nSlurmdPidFile=" << d << "/slurmd.pid\nSlurmctldLogFile=" << d
        << "/slurmctld.log\nSlurmdLogFile=" << d << "/slurmd.log\nSlurmUser=root\nJobCompType=jobcomp/none\n"
        << "AccountingStorageType=accounting_storage/none\nJobAcctGatherType=jobacct_gather/none\n"
        << "NodeName=" << host << " NodeAddr=127.0.0.1 CPUs=" << std::thread::hardware_concurrency()
        << " State=UNKNOWN\nPartitionName=nook Nodes=" << host << " Default=YES MaxTime=INFINITE State=UP\n";
    setenv("SLURM_CONF", (dir_ / "slurm.conf").c_str(), 1);
    if (testing::RunCommand("slurmctld -f '" + d + "/slurm.conf' && slurmd -f '" + d + "/slurm.conf'", &output) != 0) {
      return "slurmctld/slurmd did not start: " + output;
    }
    for (int i = 0; i < 60; ++i) {
      testing::RunCommand("sinfo -h -o %T", &output);
      if (output.find("idle") != std::string::npos) return "";
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    return "the node did not come up idle (sinfo: " + output + "; see " + d + "/slurmd.log)";
  }

 private:
  fs::path dir_;
};

TEST(SlurmArray, MergedShardsAreTheBytesOfOneProcess) {
  const fs::path dir = testing::MakeTempDir("slurm_array");
  // slurmd's step sockets live in its spool folder and a Unix socket path has at most 108 bytes:
  // the cluster's state goes to a short folder of its own.
  const fs::path state = fs::temp_directory_path() / ("nook-slurm-" + std::to_string(getpid()));
  fs::remove_all(state);
  LocalSlurm slurm(state);
  const std::string why = slurm.Start();
  if (!why.empty()) GTEST_SKIP() << "no local Slurm: " << why;

  const fs::path mission = testing::AssetsDir() / "tower" / "mission.json";
  const fs::path out = dir / "run";
  std::string output;
  ASSERT_EQ(testing::RunCommand(testing::NookBinary().string() + " submit slurm '" + mission.string() +
                                    "' --shards 4 --render-width 192 --out '" + out.string() + "'",
                                &output),
            0)
      << output;
  EXPECT_NE(output.find("submitted: plan"), std::string::npos) << output;
  const fs::path merged = out / "evaluation" / "coverage.json";
  // The cluster is this test's own: done when its queue is empty.
  for (int i = 0; i < 600; ++i) {
    std::string queue;
    testing::RunCommand("squeue -h -o '%i %T %r'", &queue);
    if (queue.find_first_not_of(" \n") == std::string::npos) break;
    // A job whose dependency failed never runs: stop waiting and show the logs.
    if (queue.find("DependencyNeverSatisfied") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  std::string logs;
  testing::RunCommand("tail -n 5 '" + (out / "slurm" / "logs").string() + "'/*", &logs);
  ASSERT_TRUE(fs::exists(merged)) << "the merge job wrote nothing; logs:\n" << logs;
  // The array really ran as 4 tasks, and each rendered its share of the previews.
  for (int k = 0; k < 4; ++k) EXPECT_TRUE(fs::exists(out / "shards" / std::to_string(k))) << k;
  int images = 0;
  for (const auto& entry : fs::directory_iterator(out / "render" / "images")) images += entry.is_regular_file();
  EXPECT_GT(images, 100);
  EXPECT_TRUE(fs::exists(out / "render" / "contact_sheet.jpg"));

  ASSERT_EQ(testing::RunCommand(testing::NookBinary().string() + " evaluate '" + (out / "plan" / "plan.json").string() +
                                    "' --out '" + (dir / "single").string() + "' -q",
                                &output),
            0)
      << output;
  for (const char* file : {"coverage.json", "triangles.csv", "coverage.ply", "report.html"}) {
    EXPECT_EQ(ReadFile(out / "evaluation" / file), ReadFile(dir / "single" / file)) << file;
  }
}

TEST(SlurmArray, ScriptsTakeTheTaskFromSlurmOrAKubernetesIndexedJob) {
  cli::JobArraySpec spec;
  spec.nook = "/opt/nook/bin/nook";
  spec.mission = "/data/site's mission.json";  // a quote in a path survives the shell
  spec.out_dir = "/scratch/run";
  spec.shards = 8;
  spec.render_width_px = 640;
  spec.partition = "gpu";
  const std::vector<cli::JobScript> scripts = cli::MakeSlurmScripts(spec);
  ASSERT_EQ(scripts.size(), 3u);
  EXPECT_NE(scripts[0].text.find("plan '/data/site'\\''s mission.json'"), std::string::npos) << scripts[0].text;
  EXPECT_NE(scripts[1].text.find("#SBATCH --array=0-7"), std::string::npos);
  EXPECT_NE(scripts[1].text.find("#SBATCH --partition=gpu"), std::string::npos);
  EXPECT_NE(scripts[1].text.find("${SLURM_ARRAY_TASK_ID:-${JOB_COMPLETION_INDEX"), std::string::npos);
  EXPECT_NE(scripts[1].text.find("--shard \"$task/8\" --width 640"), std::string::npos) << scripts[1].text;
  EXPECT_NE(scripts[2].text.find("--merge \"${shards[@]}\""), std::string::npos);

  // The shard script runs as a Kubernetes Indexed Job task would: JOB_COMPLETION_INDEX only.
  const fs::path dir = testing::MakeTempDir("slurm_scripts");
  spec.nook = dir / "fake_nook";
  spec.mission = dir / "m.json";
  spec.out_dir = dir / "run";
  std::ofstream(spec.nook) << "#!/bin/sh\necho \"$@\" >> '" << (dir / "calls").string() << "'\n";
  fs::permissions(spec.nook, fs::perms::owner_all);
  const std::vector<fs::path> paths = cli::WriteJobScripts(spec, cli::MakeSlurmScripts(spec));
  std::string output;
  ASSERT_EQ(testing::RunCommand("env -u SLURM_ARRAY_TASK_ID JOB_COMPLETION_INDEX=5 bash '" + paths[1].string() + "'",
                                &output),
            0)
      << output;
  const std::string calls = ReadFile(dir / "calls");
  EXPECT_NE(calls.find("--shard 5/8"), std::string::npos) << calls;
  EXPECT_NE(calls.find((spec.out_dir / "shards" / "5").string()), std::string::npos) << calls;
  EXPECT_NE(testing::RunCommand("env -u SLURM_ARRAY_TASK_ID -u JOB_COMPLETION_INDEX bash '" + paths[1].string() + "'",
                                &output),
            0)
      << "no task index must fail";
  cli::JobArraySpec no_shards = spec;
  no_shards.shards = 0;
  EXPECT_THROW(cli::MakeSlurmScripts(no_shards), InputError);
}

}  // namespace
}  // namespace nook
