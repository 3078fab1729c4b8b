#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "colmap_io/model_io.h"
#include "support/random_reconstruction.h"
#include "support/run_command.h"
#include "support/temp_dir.h"

namespace lvba {
namespace {

const std::string kLvba = LVBA_BINARY;

TEST(Cli, HelpListsCommandsAndExitsZero) {
  const auto result = testing::RunCommand(kLvba + " --help");
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_NE(result.output.find("convert-model"), std::string::npos) << result.output;
  EXPECT_EQ(testing::RunCommand(kLvba + " convert-model --help").exit_code, 0);
}

TEST(Cli, BadInputIsOneClearLineAndExitOne) {
  testing::TempDir dir;
  const auto result =
      testing::RunCommand(kLvba + " convert-model --input " + dir / "missing" + " --output " + dir / "out");
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.output.find("lvba: error: " + dir / "missing"), std::string::npos) << result.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(Cli, UnwritableOutputFolderFailsBeforeAnyWork) {
  testing::TempDir dir;
  ASSERT_EQ(testing::RunCommand(kLvba + " simulate --out " + dir / "sim" + " --frames 4 --width 96 --height 72").exit_code, 0);
  std::ofstream(dir / "file") << "a file, not a folder";
  for (const std::string& out : {dir / "file/out", std::string("/proc/lvba-out")}) {
    const auto result = testing::RunCommand(kLvba + " run --no-keyframes --dataset " + dir / "sim" + " --out " + out);
    EXPECT_EQ(result.exit_code, 1) << result.output;
    EXPECT_NE(result.output.find("lvba: error: " + out + ": cannot create the output folder"), std::string::npos)
        << result.output;
    EXPECT_EQ(result.output.find("lidar stage"), std::string::npos) << "work started before the check: " << result.output;
  }
}

TEST(Cli, BadCommandLineExitsTwo) {
  EXPECT_EQ(testing::RunCommand(kLvba + " convert-model --output-type XML --input a --output b").exit_code, 2);
  EXPECT_EQ(testing::RunCommand(kLvba + " no-such-command").exit_code, 2);
}

TEST(Cli, ConvertModelWritesTheRequestedFormat) {
  testing::TempDir dir;
  const Reconstruction rec = testing::MakeRandomReconstruction(70);
  WriteModel(dir / "in", rec, ModelFormat::kBinary);
  const auto result = testing::RunCommand(kLvba + " convert-model --input " + dir / "in" +
                                          " --output " + dir / "out" + " --output-type TXT");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "out/images.txt"));
  EXPECT_FALSE(std::filesystem::exists(dir / "out/images.bin"));
  EXPECT_EQ(testing::DescribeDifference(rec, ReadModel(dir / "out")), "");
}

TEST(Cli, SimulateThenInspect) {
  testing::TempDir dir;
  const auto sim = testing::RunCommand(kLvba + " simulate --out " + dir / "sim" +
                                       " --frames 3 --width 64 --height 48 --lidar spinning32 --pose-noise 0.1,1");
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  EXPECT_NE(sim.output.find("simulate: 3 images"), std::string::npos) << sim.output;
  const auto inspect = testing::RunCommand(kLvba + " inspect --dataset " + dir / "sim" + " --no-keyframes");
  ASSERT_EQ(inspect.exit_code, 0) << inspect.output;
  EXPECT_NE(inspect.output.find("format: folder"), std::string::npos) << inspect.output;
  EXPECT_NE(inspect.output.find("camera frames: 3"), std::string::npos) << inspect.output;
  EXPECT_NE(inspect.output.find("ground truth: yes"), std::string::npos) << inspect.output;
  const auto bad = testing::RunCommand(kLvba + " simulate --out " + dir / "x" + " --pose-noise 0.1");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("--pose-noise: expected two numbers"), std::string::npos) << bad.output;
  const auto missing = testing::RunCommand(kLvba + " inspect --dataset " + dir / "nothing");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("dataset folder not found"), std::string::npos) << missing.output;
}

TEST(Cli, EvalWritesReportAndDump) {
  testing::TempDir dir;
  ASSERT_EQ(testing::RunCommand(kLvba + " simulate --out " + dir / "sim" + " --frames 3 --width 80 --height 60").exit_code, 0);
  const auto eval = testing::RunCommand(kLvba + " eval --dataset " + dir / "sim" + " --no-keyframes --out " + dir / "eval" +
                                        " --dump " + dir / "dump");
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  EXPECT_NE(eval.output.find("eval: 3 images, PSNR"), std::string::npos) << eval.output;
  EXPECT_NE(eval.output.find("camera error (aligned)"), std::string::npos) << eval.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "eval/report.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "dump/map_rgb.ply"));
  std::ofstream(dir / "exposures.txt") << "000000.png 1.0\n";
  const auto missing = testing::RunCommand(kLvba + " eval --dataset " + dir / "sim" + " --no-keyframes --out " + dir / "e2" +
                                           " --exposures " + dir / "exposures.txt");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("no exposure for image 000001.png"), std::string::npos) << missing.output;
  const auto held = testing::RunCommand(kLvba + " eval --dataset " + dir / "sim" + " --no-keyframes --held-out --out " +
                                        dir / "held");
  ASSERT_EQ(held.exit_code, 0) << held.output;
  std::ifstream report(dir / "held/report.json");
  const std::string text((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"colouring\": \"held_out\""), std::string::npos) << text;
  const auto one_shot = testing::RunCommand(kLvba + " eval --dataset " + dir / "sim" +
                                            " --frames 0:1 --no-keyframes --held-out --out " + dir / "held1");
  EXPECT_EQ(one_shot.exit_code, 1);
  EXPECT_NE(one_shot.output.find("at least two evaluated shots"), std::string::npos) << one_shot.output;
}

TEST(Cli, LidarBAWritesPosesPlanePointsAndReport) {
  testing::TempDir dir;
  ASSERT_EQ(testing::RunCommand(kLvba + " simulate --out " + dir / "sim" + " --frames 6 --width 64 --height 48 --lidar-drift 0.02,0.2").exit_code, 0);
  const auto r = testing::RunCommand(kLvba + " lidar-ba --dataset " + dir / "sim" + " --no-keyframes --out " + dir / "ba");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("lidar-ba:"), std::string::npos) << r.output;
  for (const char* f : {"poses/lidar_poses.txt", "poses/camera_poses.txt", "plane_points.ply", "report.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "ba/" + f)) << f;
  }
  std::ifstream report(dir / "ba/report.json");
  const std::string text((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"thickness_after_m\""), std::string::npos);
  // The written poses are readable, one per frame, and evaluate.
  const auto eval = testing::RunCommand(kLvba + " eval --dataset " + dir / "sim" + " --no-keyframes --out " + dir / "ev" +
                                        " --lidar-poses " + dir / "ba/poses/lidar_poses.txt --camera-poses " +
                                        dir / "ba/poses/camera_poses.txt");
  EXPECT_EQ(eval.exit_code, 0) << eval.output;
}

}  // namespace
}  // namespace lvba
