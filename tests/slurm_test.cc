// scripts/slurm/ on a real scheduler: a single-node Slurm cluster of the test's own (munged,
// slurmctld and slurmd on localhost, a slurm.conf in a temporary folder, process tracking and
// task plugins that need no cgroups), submit_chunks.sh on a simulated recording, and the merged
// result bit for bit against `lvba run --chunk`. The outputs are polled, not squeue or sacct;
// every daemon started is stopped again, also when the test fails.

#include <gtest/gtest.h>
#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "support/read_file.h"
#include "support/run_command.h"
#include "support/temp_dir.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;
const std::string kLvba = LVBA_BINARY;
const std::string kSource = LVBA_SOURCE_DIR;

using testing::ReadText;

class SlurmCluster : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* tool : {"munged", "slurmctld", "slurmd", "sbatch", "sinfo"}) {
      ASSERT_EQ(testing::RunCommand(std::string("command -v ") + tool).exit_code, 0)
          << tool << " is missing (scripts/setup.sh installs slurm-wlm and munge)";
    }
    const std::string d = dir_.path();
    for (const char* sub : {"munge", "state", "spool", "log"}) fs::create_directories(d + "/" + sub);
    {
      std::mt19937_64 rng(std::random_device{}());
      std::ofstream key(d + "/munge/munge.key", std::ios::binary);
      for (int i = 0; i < 128; ++i) {
        const uint64_t v = rng();
        key.write(reinterpret_cast<const char*>(&v), sizeof(v));
      }
    }
    ::chmod((d + "/munge/munge.key").c_str(), 0400);
    const auto munge = testing::RunCommand("munged --force --key-file=" + d + "/munge/munge.key --socket=" + d +
                                           "/munge/munge.socket --pid-file=" + d + "/munge/munged.pid --log-file=" + d +
                                           "/munge/munged.log --seed-file=" + d + "/munge/munged.seed");
    ASSERT_EQ(munge.exit_code, 0) << munge.output;
    char host[256] = {0};
    ::gethostname(host, sizeof(host) - 1);
    std::string node = host;
    node = node.substr(0, node.find('.'));
    const std::string user = ::getpwuid(::getuid())->pw_name;
    const int port = 20000 + static_cast<int>(::getpid() % 20000) * 2 % 20000;  // two ports of our own
    {
      std::ofstream conf(d + "/slurm.conf");
      conf << "ClusterName=lvbatest\nSlurmctldHost=" << node << "(127.0.0.1)\nSlurmctldPort=" << port
           << "\nSlurmdPort=" << port + 1 << "\nSlurmUser=" << user << "\nSlurmdUser=" << user
           << "\nAuthType=auth/munge\nAuthInfo=socket=" << d << "/munge/munge.socket\nCredType=cred/munge\n"
           << "StateSaveLocation=" << d << "/state\nSlurmdSpoolDir=" << d << "/spool\nSlurmctldPidFile=" << d
           << "/slurmctld.pid\nSlurmdPidFile=" << d << "/slurmd.pid\nSlurmctldLogFile=" << d
           << "/log/slurmctld.log\nSlurmdLogFile=" << d << "/log/slurmd.log\n"
           << "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nSelectType=select/cons_tres\n"
           << "SelectTypeParameters=CR_Core\nSchedulerType=sched/backfill\nMpiDefault=none\nReturnToService=2\n"
           << "JobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\n"
           << "NodeName=" << node << " NodeAddr=127.0.0.1 CPUs=" << std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN))
           << " RealMemory=2000 State=UNKNOWN\nPartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n";
    }
    env_ = "SLURM_CONF=" + d + "/slurm.conf ";
    // In the foreground (-D), as children of a shell each, their pids recorded for TearDown.
    for (const auto& [daemon, args] : {std::pair{"slurmctld", " -D -i"}, std::pair{"slurmd", " -D"}}) {
      const auto r = testing::RunCommand(env_ + daemon + args + " -f " + d + "/slurm.conf > " + d + "/log/" + daemon +
                                         ".out 2>&1 < /dev/null & echo $! > " + d + "/" + daemon + ".fgpid");
      ASSERT_EQ(r.exit_code, 0) << r.output;
    }
    for (int i = 0; i < 300; ++i) {
      if (testing::RunCommand(env_ + "sinfo -h -o %T").output.find("idle") != std::string::npos) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    FAIL() << "the test cluster did not come up: " << ReadText(d + "/log/slurmctld.out") << ReadText(d + "/log/slurmd.out")
           << ReadText(d + "/log/slurmctld.log") << ReadText(d + "/log/slurmd.log");
  }

  void TearDown() override {
    const std::string d = dir_.path();
    testing::RunCommand(env_ + "scancel --full --quiet --user=" + std::string(::getpwuid(::getuid())->pw_name) + " 2> /dev/null");
    for (const char* pid_file : {"/slurmd.fgpid", "/slurmctld.fgpid", "/munge/munged.pid"}) {
      std::string pid;
      std::ifstream(d + pid_file) >> pid;
      if (pid.empty()) continue;
      testing::RunCommand("kill " + pid + " 2> /dev/null");
      for (int i = 0; i < 50 && testing::RunCommand("kill -0 " + pid + " 2> /dev/null").exit_code == 0; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      testing::RunCommand("kill -9 " + pid + " 2> /dev/null");
    }
  }

  testing::TempDir dir_;
  std::string env_;
};

TEST_F(SlurmCluster, SubmittedChunksAndMergeGiveTheChunkedRunsResult) {
  const std::string d = dir_.path();
  const auto sim = testing::RunCommand(kLvba + " simulate --out " + d + "/sim --frames 20 --width 240 --height 180 "
                                       "--pose-noise 0.05,0.5 --seed 3");
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  // Two levels of the hierarchy (windows of two chunks, then the top), as an array each.
  std::ofstream(d + "/levels.yaml") << "chunks:\n  hierarchy_window: 2\n  hierarchy_top: 2\n";
  // One thread per chunk job, as the array tasks below get (--cpus-per-task=1).
  const auto local = testing::RunCommand(kLvba + " run --dataset " + d + "/sim --no-keyframes --quiet --threads 1 "
                                         "--chunk 10 --overlap 4 --jobs 1 --config " + d + "/levels.yaml --out " + d + "/local");
  ASSERT_EQ(local.exit_code, 0) << local.output;

  const auto submitted = testing::RunCommand("cd " + d + " && " + env_ + "LVBA_BIN=" + kLvba +
                                             " LVBA_SBATCH_ARGS='--cpus-per-task=1 --mem=500M' bash " + kSource +
                                             "/scripts/slurm/submit_chunks.sh " + d + "/sim " + d +
                                             "/cluster 10 4 --no-keyframes --config " + d + "/levels.yaml");
  ASSERT_EQ(submitted.exit_code, 0) << submitted.output;
  EXPECT_NE(submitted.output.find("submitted: chunks array"), std::string::npos) << submitted.output;
  const std::string merged = d + "/cluster/merged/report.json";
  for (int i = 0; i < 3000 && !fs::exists(merged); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(fs::exists(merged)) << "no merged result after 10 minutes; chunk logs:\n"
                                  << ReadText(d + "/cluster/plan/run_000.log") << ReadText(d + "/cluster/plan/run_002.log")
                                  << ReadText(d + "/log/slurmctld.log");
  EXPECT_EQ(ReadText(d + "/cluster/merged/poses/camera_poses.txt"), ReadText(d + "/local/poses/camera_poses.txt"));
  EXPECT_EQ(ReadText(d + "/cluster/merged/exposures.txt"), ReadText(d + "/local/exposures.txt"));
  // Each chunk ran as an array task of the cluster (its job output names the task).
  size_t task_outputs = 0, node_outputs = 0;
  for (const auto& e : fs::directory_iterator(d)) {
    task_outputs += e.path().filename().string().rfind("lvba-chunk-", 0) == 0;
    node_outputs += e.path().filename().string().rfind("lvba-hierarchy-", 0) == 0;
  }
  EXPECT_EQ(task_outputs, 3u);
  EXPECT_EQ(node_outputs, 3u);  // two nodes of level 1, the top
  // Every node ran as a task: the merge kept them all.
  EXPECT_NE(ReadText(d + "/cluster/merged/report.json").find("\"nodes_run\": 0"), std::string::npos);
}

}  // namespace
}  // namespace lvba
