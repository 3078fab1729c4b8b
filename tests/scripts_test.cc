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

// The comparison scripts' table rules (scripts/lib/eval_table.sh): registered / frames in every
// row, a peer with fewer than half the frames FLAGGED (and the script's exit code 3), and the
// frames every method registered found from their models.
TEST_F(Scripts, ComparisonTablesFlagAPeerThatRegisteredFewerThanHalfAndFindTheCommonFrames) {
  const std::string lvba = LVBA_BINARY;
  for (const auto& [name, frames] : {std::pair{"all", "0:8"}, std::pair{"few", "2:5"}}) {
    const auto r = testing::RunCommand(lvba + " run --dataset " + dir_ / "sim" + " --frames " + frames +
                                       " --no-keyframes --skip-visual-ba --no-eval --no-trainer-outputs --quiet --out " +
                                       dir_ / name);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  std::ofstream(dir_ / "two.json") << R"({"summary": {"psnr": 20.35, "ssim": 0.6487, "coverage": 0.2, "n_images": 2}})";
  std::ofstream(dir_ / "all.json") << R"({"summary": {"psnr": 17.6, "ssim": 0.45, "coverage": 0.3, "n_images": 51}})";
  const std::string lib = "lvba=" + lvba + "; source " + kSource + "/scripts/lib/eval_table.sh; ";
  const auto rows = testing::RunCommand("bash -c '" + lib + "eval_row peer " + dir_ / "two.json" + " 3.5 note 51; eval_row lvba " +
                                        dir_ / "all.json" + " 27 note 51; any_flagged 51 " + dir_ / "all.json" +
                                        " && echo all-flagged; any_flagged 51 " + dir_ / "all.json" + " " +
                                        dir_ / "two.json" + " && echo some-flagged; common_images " + dir_ / "common.txt" +
                                        " " + dir_ / "all/sparse/0" + " " + dir_ / "few/sparse/0" + "'");
  ASSERT_EQ(rows.exit_code, 0) << rows.output;
  EXPECT_NE(rows.output.find("| peer | 20.35 | 0.6487 | 0.2 | 2 / 51 | 3.5 | FLAGGED: registered fewer than half"), std::string::npos)
      << rows.output;
  EXPECT_NE(rows.output.find("| lvba | 17.6 | 0.45 | 0.3 | 51 / 51 | 27 | note |"), std::string::npos) << rows.output;
  EXPECT_EQ(rows.output.find("all-flagged"), std::string::npos) << rows.output;
  EXPECT_NE(rows.output.find("some-flagged"), std::string::npos) << rows.output;
  EXPECT_NE(rows.output.find("\n3\n"), std::string::npos) << rows.output;  // frames 2, 3, 4
  EXPECT_EQ(Slurp(dir_ / "common.txt"), "000002.png\n000003.png\n000004.png\n");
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
  EXPECT_NE(Slurp(dir_ / "batch/results.md").find("| 8 / 8 | ok |"), std::string::npos) << Slurp(dir_ / "batch/results.md");
}

}  // namespace
}  // namespace lvba
