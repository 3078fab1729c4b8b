// Faults and determinism of `lvba run`: a run killed half-way leaves the earlier
// output exactly as it was and a re-run works; two runs with the same input and thread count give
// bit-identical poses, model and report numbers.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "support/run_command.h"
#include "support/temp_dir.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;
const std::string kLvba = LVBA_BINARY;

std::string Slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// report.json without the wall-clock and memory figures, which differ between runs by nature.
nlohmann::json Numbers(const std::string& path) {
  nlohmann::json j = nlohmann::json::parse(Slurp(path));
  j.erase("timings_s"), j.erase("stages"), j.erase("peak_rss_mib");
  for (auto& [key, e] : j["evaluations"].items()) {
    if (e.is_object()) e.erase("timings");
  }
  return j;
}

class RunFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto sim = testing::RunCommand(kLvba + " simulate --out " + dir_ / "sim" +
                                         " --frames 10 --width 320 --height 240 --pose-noise 0.05,0.5 --seed 9");
    ASSERT_EQ(sim.exit_code, 0) << sim.output;
  }
  testing::CommandResult Run(const std::string& out, const std::string& prefix = "") {
    return testing::RunCommand(prefix + kLvba + " run --dataset " + dir_ / "sim" + " --no-keyframes --quiet --threads 2 --out " + out);
  }
  testing::TempDir dir_;
};

TEST_F(RunFaults, SameInputSameThreadsSameResults) {
  ASSERT_EQ(Run(dir_ / "a").exit_code, 0);
  ASSERT_EQ(Run(dir_ / "b").exit_code, 0);
  for (const char* f : {"poses/camera_poses.txt", "poses/lidar_poses.txt", "exposures.txt", "sparse/0/images.bin",
                        "sparse/0/points3D.bin", "map_rgb.ply"}) {
    EXPECT_EQ(Slurp(dir_ / "a/" + f), Slurp(dir_ / "b/" + f)) << f;
  }
  EXPECT_EQ(Numbers(dir_ / "a/report.json"), Numbers(dir_ / "b/report.json"));
}

TEST_F(RunFaults, AKilledRunLeavesTheEarlierOutputAsItWas) {
  const std::string out = dir_ / "out";
  ASSERT_EQ(Run(out).exit_code, 0);
  std::map<std::string, std::string> before;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (e.is_regular_file()) before[e.path().string()] = Slurp(e.path().string());
  }
  // SIGTERM two seconds in (the run takes several): mid-way through a stage.
  const auto killed = Run(out, "timeout -s TERM 2 ");
  EXPECT_EQ(killed.exit_code, 124) << killed.output;  // timeout's code: the run was killed
  std::map<std::string, std::string> after;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (e.is_regular_file()) after[e.path().string()] = Slurp(e.path().string());
  }
  EXPECT_TRUE(before == after) << "the earlier output changed";
  // A re-run after the kill works, replaces it and clears the killed run's temporary folder.
  EXPECT_EQ(Run(out).exit_code, 0);
  EXPECT_TRUE(fs::is_regular_file(out + "/report.json"));
  for (const auto& e : fs::directory_iterator(dir_.path())) {
    EXPECT_EQ(e.path().filename().string().find("out.tmp-"), std::string::npos) << e.path();
  }
}

}  // namespace
}  // namespace lvba
