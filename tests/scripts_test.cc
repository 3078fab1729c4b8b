// The scripted runs users publish: scripts/compare_colmap.sh (COLMAP 3.8's known-pose refinement
// beside ours, on the same frames) and scripts/batch_run.sh (many runs, one table, failures
// reported), end to end on a small simulated recording.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "support/run_command.h"
#include "support/temp_dir.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;
const std::string kSource = LVBA_SOURCE_DIR;
const std::string kEnv = std::string("LVBA_BIN=") + LVBA_BINARY + " ";

std::string Slurp(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

class Scripts : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto sim = testing::RunCommand(std::string(LVBA_BINARY) + " simulate --out " + dir_ / "sim" +
                                         " --frames 8 --width 320 --height 240 --pose-noise 0.05,0.5 --seed 8");
    ASSERT_EQ(sim.exit_code, 0) << sim.output;
  }
  testing::TempDir dir_;
};

TEST_F(Scripts, CompareColmapPrintsOneRowPerMethod) {
  ASSERT_TRUE(testing::ColmapAvailable());
  const auto r = testing::RunCommand(kEnv + "bash " + kSource + "/scripts/compare_colmap.sh " + dir_ / "sim" + " " +
                                     dir_ / "cmp" + " --no-keyframes");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string table = Slurp(dir_ / "cmp/comparison.md");
  for (const char* row : {"| input poses |", "| COLMAP 3.8 known-pose BA |", "| lvba |", "similarity-aligned"}) {
    EXPECT_NE(table.find(row), std::string::npos) << row << "\n" << table;
  }
  EXPECT_TRUE(fs::is_directory(dir_ / "cmp/colmap/adjusted"));
  EXPECT_TRUE(fs::is_regular_file(dir_ / "cmp/eval_colmap/report.json"));
}

TEST_F(Scripts, CompareColmapPcdStopsCleanlyWithoutTheBinary) {
  const auto r = testing::RunCommand("env -u COLMAP_PCD_BIN bash " + kSource + "/scripts/compare_colmap_pcd.sh " + dir_ / "sim" +
                                     " " + dir_ / "pcd");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("github.com/XiaoBaiiiiii/colmap-pcd"), std::string::npos) << r.output;
}

TEST_F(Scripts, BatchRunCollectsReportsAndGoesOnPastAFailure) {
  // "unrefined": a config no scene can satisfy makes the LiDAR BA find nothing to optimise (exit 3).
  std::ofstream(dir_ / "no_planes.yaml") << "lidar:\n  min_planes: 100000000\n";
  std::ofstream(dir_ / "list.txt") << "# name dataset config options\n"
                                   << "good " << dir_ / "sim" << " - --no-keyframes --skip-visual-ba\n"
                                   << "unrefined " << dir_ / "sim" << " " << dir_ / "no_planes.yaml"
                                   << " --no-keyframes --skip-visual-ba\n"
                                   << "bad " << dir_ / "missing" << "\n";
  const auto r = testing::RunCommand(kEnv + "bash " + kSource + "/scripts/batch_run.sh " + dir_ / "list.txt" + " " + dir_ / "batch");
  EXPECT_EQ(r.exit_code, 1) << r.output;  // one run failed
  EXPECT_NE(Slurp(dir_ / "batch/results.csv").find("unrefined,LiDAR BA,"), std::string::npos);
  EXPECT_NE(Slurp(dir_ / "batch/results.md").find("| degraded |"), std::string::npos) << Slurp(dir_ / "batch/results.md");
  const std::string csv = Slurp(dir_ / "batch/results.csv");
  EXPECT_NE(csv.find("good,input,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("good,LiDAR BA,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("bad,,,,,failed"), std::string::npos) << csv;
  EXPECT_NE(Slurp(dir_ / "batch/results.md").find("| good |"), std::string::npos);
}

}  // namespace
}  // namespace lvba
