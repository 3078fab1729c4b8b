// `lvba run`, `lvba demo` and the run config, end to end through the real binary: the outputs a
// user opens (our reader, the real colmap), report.json's metrics, atomic outputs, config errors.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "colmap_io/database.h"
#include "colmap_io/model_io.h"
#include "image/image_io.h"
#include "lidar/scan_io.h"
#include "pipeline/run_config.h"
#include "support/read_file.h"
#include "support/run_command.h"
#include "support/simulated_run.h"
#include "support/temp_dir.h"
#include "util/error.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;
const std::string kLvba = LVBA_BINARY;

using testing::ReadJson;

// One simulated run shared by the tests: 10 frames, drifting LiDAR, rough cameras.
struct RunArgs {
  static constexpr const char* kSimulate = "--frames 10 --width 320 --height 240 --pose-noise 0.05,0.5 --seed 2";
  static constexpr const char* kRun = "--no-keyframes --quiet";
};
class Run : public testing::SimulatedRunTest<RunArgs> {};

TEST_F(Run, WritesEveryOutputAndMetricsImprove) {
  ASSERT_EQ(run_->exit_code, 0) << run_->output;
  const std::string out = *dir_ / "out";
  for (const char* f : {"sparse/0/cameras.bin", "sparse/0/images.bin", "sparse/0/points3D.bin", "sparse/0/cameras.txt",
                        "sparse/0/images.txt", "sparse/0/points3D.txt", "sparse/0/points3D_normals.txt",
                        "database.db", "project.ini", "poses/camera_poses.txt", "poses/lidar_poses.txt",
                        "exposures.txt", "map_rgb.ply", "report.json", "report.html", "lvba.log"}) {
    EXPECT_TRUE(fs::is_regular_file(out + "/" + f)) << f;
  }
  // report.html stands alone: every picture it shows is a file beside it.
  std::ifstream html_file(out + "/report.html");
  const std::string html((std::istreambuf_iterator<char>(html_file)), std::istreambuf_iterator<char>());
  size_t images = 0;
  for (size_t at = html.find("<img src=\""); at != std::string::npos; at = html.find("<img src=\"", at + 1), ++images) {
    const size_t begin = at + 10, end = html.find('"', begin);
    EXPECT_TRUE(fs::is_regular_file(out + "/" + html.substr(begin, end - begin))) << html.substr(begin, end - begin);
  }
  EXPECT_GE(images, 4u);
  EXPECT_EQ(html.find("http"), std::string::npos);  // offline: nothing fetched
  const nlohmann::json report = ReadJson(out + "/report.json");
  const auto& m = report["metrics"];
  for (const char* stage : {"initial", "after_lidar_ba", "final"}) {
    for (const char* key : {"psnr", "ssim", "coverage", "n_images"}) EXPECT_TRUE(m[stage].contains(key)) << stage << key;
  }
  EXPECT_GT(m["final"]["psnr"].get<double>(), m["initial"]["psnr"].get<double>() + 1.0);
  // The coloured map reads back (colour and normal properties after x y z), one vertex per map point.
  std::ifstream ply_file(out + "/map_rgb.ply", std::ios::binary);
  const std::string ply((std::istreambuf_iterator<char>(ply_file)), std::istreambuf_iterator<char>());
  EXPECT_NE(ply.find("property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float nx"), std::string::npos);
  EXPECT_EQ(ReadScan(out + "/map_rgb.ply").points.size(), report["counts"]["map_points"].get<size_t>());
  EXPECT_TRUE(report["guards"]["lidar_ba_optimised"].get<bool>());
  EXPECT_TRUE(report["guards"]["visual_frames_kept_at_input"].empty());
  ASSERT_FALSE(report["stages"].empty());
  EXPECT_GT(report["stages"][0]["peak_rss_mib"].get<double>(), 0.0);
  EXPECT_GT(m["final"]["ssim"].get<double>(), m["initial"]["ssim"].get<double>());
  const auto& errors = report["evaluations"];
  EXPECT_LT(errors["final"]["pose_errors"]["rotation_deg"]["aligned"]["median"].get<double>(),
            errors["initial"]["pose_errors"]["rotation_deg"]["aligned"]["median"].get<double>());
  EXPECT_NE(run_->output.find("PSNR (dB)"), std::string::npos) << run_->output;
}

// points3D carry colour and error: the RGB is the exposure-compensated radiance, so it
// matches each observation's pixel divided by its image's exposure; the error is the patch's RMS
// photometric difference in 8-bit levels, of the order of the simulator's image noise (2 levels).
TEST_F(Run, Points3DCarryTheirRadianceAndPhotometricError) {
  ASSERT_EQ(run_->exit_code, 0) << run_->output;
  const Reconstruction model = ReadModel(*dir_ / "out/sparse/0");
  std::map<image_t, ImageRgb8> images;
  for (const auto& [id, image] : model.Images()) images[id] = ReadImageRgb8(*dir_ / "sim/camera/images/" + image.name);
  const double eps0 = model.GetImage(1).exposure;
  std::vector<double> differences, errors;
  for (const auto& [pid, point] : model.Points3D()) {
    errors.push_back(point.error);
    for (const TrackElement& el : point.track) {
      const Image& image = model.GetImage(el.image_id);
      Eigen::Vector3f rgb;
      if (!SampleBilinear(images.at(el.image_id), image.points2D[el.point2D_idx].xy.x(),
                          image.points2D[el.point2D_idx].xy.y(), &rgb)) {
        continue;
      }
      const Eigen::Vector3f expected = rgb * float(eps0 / image.exposure);
      for (int c = 0; c < 3; ++c) differences.push_back(std::abs(expected[c] - float(point.color[c])));
    }
  }
  ASSERT_GT(differences.size(), 300u);
  std::sort(differences.begin(), differences.end());
  std::sort(errors.begin(), errors.end());
  // Measured: median 1.07 levels between an observation and the track mean; error median 1.32.
  EXPECT_LT(differences[differences.size() / 2], 4.0);
  EXPECT_GT(errors.front(), 0.0);
  EXPECT_GT(errors[errors.size() / 2], 0.3);
  EXPECT_LT(errors[errors.size() / 2], 10.0);
}

TEST_F(Run, ModelOpensInOurReaderAndInColmapWithTheReportedCounts) {
  ASSERT_EQ(run_->exit_code, 0) << run_->output;
  const std::string out = *dir_ / "out";
  const Reconstruction model = ReadModel(out + "/sparse/0");
  EXPECT_EQ(model.Validate(), "");
  const nlohmann::json counts = ReadJson(out + "/report.json")["counts"];
  EXPECT_EQ(model.Images().size(), 10u);
  EXPECT_GT(model.Points3D().size(), 100u);
  EXPECT_EQ(model.Points3D().size(), counts["points3D"].get<size_t>());
  EXPECT_EQ(model.NumObservations(), counts["observations"].get<size_t>());
  // Image ids and names agree with the database; keypoint rows are the model's 2D points.
  Database db = Database::Open(out + "/database.db");
  for (const DatabaseImage& image : db.ReadAllImages()) {
    ASSERT_TRUE(model.ExistsImage(image.image_id));
    EXPECT_EQ(model.GetImage(image.image_id).name, image.name);
    EXPECT_EQ(db.ReadKeypoints(image.image_id).size(), model.GetImage(image.image_id).points2D.size());
    EXPECT_TRUE(image.prior_position_in_world.has_value());
  }
  EXPECT_EQ(db.NumRows("two_view_geometries"), counts["matched_pairs"].get<size_t>());
  ASSERT_TRUE(testing::ColmapAvailable());
  const auto analyzer = testing::RunCommand("colmap model_analyzer --path " + out + "/sparse/0");
  ASSERT_EQ(analyzer.exit_code, 0) << analyzer.output;
  EXPECT_EQ(testing::ColmapAnalyzerValue(analyzer.output, "Points"), double(model.Points3D().size()));
  EXPECT_EQ(testing::ColmapAnalyzerValue(analyzer.output, "Observations"), double(model.NumObservations()));
  EXPECT_EQ(testing::ColmapAnalyzerValue(analyzer.output, "Registered images"), 10.0);
}

TEST_F(Run, ColmapTriangulatesFromOurDatabaseAndModel) {
  ASSERT_EQ(run_->exit_code, 0) << run_->output;
  const std::string out = *dir_ / "out";
  const std::string tri = *dir_ / "triangulated";
  fs::create_directories(tri);
  const auto result = testing::RunCommand("colmap point_triangulator --database_path " + out + "/database.db" +
                                          " --image_path " + *dir_ / "sim/camera/images" + " --input_path " + out +
                                          "/sparse/0 --output_path " + tri);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const Reconstruction ours = ReadModel(out + "/sparse/0");
  const Reconstruction theirs = ReadModel(tri);
  EXPECT_EQ(theirs.Images().size(), 10u);
  // COLMAP finds most of our scene points again from the keypoints and matches alone.
  EXPECT_GT(theirs.Points3D().size(), ours.Points3D().size() / 2) << result.output;
}

TEST_F(Run, AFailedRunLeavesTheEarlierOutputIntact) {
  ASSERT_EQ(run_->exit_code, 0) << run_->output;
  const std::string out = *dir_ / "out";
  const auto before = fs::last_write_time(out + "/report.json");
  std::ofstream(*dir_ / "bad.yaml") << "visual:\n  alpha_3: 0.9\n";
  const auto bad = testing::RunCommand(kLvba + " run --dataset " + *dir_ / "sim" + " --config " + *dir_ / "bad.yaml" +
                                       " --quiet --out " + out);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("bad.yaml:2"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("visual.alpha3"), std::string::npos) << bad.output;
  const auto missing = testing::RunCommand(kLvba + " run --dataset " + *dir_ / "nothing" + " --quiet --out " + out);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_EQ(fs::last_write_time(out + "/report.json"), before);
  EXPECT_TRUE(fs::is_regular_file(out + "/sparse/0/images.bin"));
}

// Every stage reads the images and scans again; the run's frame cache decodes each file once and
// changes no result: the same run reading every file each time writes the same poses and scores.
TEST_F(Run, EachFileIsReadOnceAndTheFrameCacheChangesNoResult) {
  ASSERT_EQ(run_->exit_code, 0) << run_->output;
  const std::string out = *dir_ / "out";
  const nlohmann::json report = ReadJson(out + "/report.json");
  EXPECT_EQ(report["frame_reads"]["images_decoded"].get<size_t>(), 10u) << report["frame_reads"];
  EXPECT_EQ(report["frame_reads"]["scans_read"].get<size_t>(), 10u) << report["frame_reads"];
  EXPECT_GT(report["frame_reads"]["reads_saved"].get<size_t>(), 40u) << report["frame_reads"];
  std::ofstream(*dir_ / "no_cache.yaml") << "input:\n  frame_cache_mib: 0\n";
  const std::string uncached = *dir_ / "uncached";
  const auto again = testing::RunCommand(kLvba + " run --dataset " + *dir_ / "sim" + " " + RunArgs::kRun + " --config " +
                                         *dir_ / "no_cache.yaml" + " --out " + uncached);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  const nlohmann::json other = ReadJson(uncached + "/report.json");
  EXPECT_EQ(other["frame_reads"]["reads_saved"].get<size_t>(), 0u);
  EXPECT_EQ(testing::ReadText(uncached + "/poses/camera_poses.txt"), testing::ReadText(out + "/poses/camera_poses.txt"));
  EXPECT_EQ(testing::ReadText(uncached + "/exposures.txt"), testing::ReadText(out + "/exposures.txt"));
  EXPECT_EQ(other["metrics"], report["metrics"]);
}

TEST(RunConfig, DefaultConfigIsAValidConfigAndKeysApply) {
  testing::TempDir dir;
  const auto printed = testing::RunCommand(kLvba + " default-config");
  ASSERT_EQ(printed.exit_code, 0);
  std::ofstream(dir / "all.yaml") << printed.output;
  RunOptions o;
  ApplyConfigFile(dir / "all.yaml", &o);
  EXPECT_EQ(ConfigToYaml(o), ConfigToYaml(RunOptions()));
  std::ofstream(dir / "some.yaml") << "visual:\n  alpha3: 0.7\n  loss: cauchy\n  solver: ceres\nlidar:\n  root_voxel_sizes: [3, 1.5]\n"
                                    << "evaluation:\n  render: splat\n";
  ApplyConfigFile(dir / "some.yaml", &o);
  EXPECT_EQ(o.visual.alpha3, 0.7);
  EXPECT_EQ(o.visual.loss, LossFunctionType::kCauchy);
  EXPECT_EQ(o.visual.solver, VisualSolverType::kCeres);
  EXPECT_EQ(o.evaluation.render.mode, RenderMode::kSplat);
  for (const auto& [yaml, message] :
       {std::pair<std::string, std::string>{"visual:\n  loss: tukey\n", "expected huber, cauchy or none, got 'tukey'"},
        {"visual:\n  solver: dense\n", "expected direct or ceres, got 'dense'"},
        {"evaluation:\n  render: point\n", "expected points or splat, got 'point'"}}) {
    std::ofstream(dir / "bad.yaml") << yaml;
    try {
      ApplyConfigFile(dir / "bad.yaml", &o);
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(o.lidar.ba.root_voxel_sizes, (std::vector<double>{3, 1.5}));
}

TEST(RunConfig, EveryExampleConfigLoads) {
  size_t configs = 0;
  for (const auto& entry : fs::recursive_directory_iterator(std::string(LVBA_SOURCE_DIR) + "/examples")) {
    if (entry.path().extension() != ".yaml" || entry.path().filename() == "rig.yaml") continue;
    RunOptions o;
    EXPECT_NO_THROW(ApplyConfigFile(entry.path().string(), &o)) << entry.path();
    ++configs;
  }
  EXPECT_GE(configs, 3u);
}

TEST(RunConfig, BadValuesNameFileLineAndExpectation) {
  testing::TempDir dir;
  RunOptions o;
  std::ofstream(dir / "type.yaml") << "visual:\n  patch_size: five\n";
  try {
    ApplyConfigFile(dir / "type.yaml", &o);
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("type.yaml:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("an integer"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "range.yaml") << "visual:\n  patch_size: 4\n";
  EXPECT_THROW(ApplyConfigFile(dir / "range.yaml", &o), OptionError);
  std::ofstream(dir / "tie.yaml") << "visual:\n  rig_tie_m: 0\n";
  EXPECT_THROW(ApplyConfigFile(dir / "tie.yaml", &o), OptionError);
  std::ofstream(dir / "syntax.yaml") << "visual: [\n";
  EXPECT_THROW(ApplyConfigFile(dir / "syntax.yaml", &o), FormatError);
  EXPECT_EQ(NearestConfigKey("visual.windw"), "visual.window");
}

TEST(Demo, ExitsZeroAndPrintsTheBeforeAfterTable) {
  testing::TempDir dir;
  const auto demo = testing::RunCommand(kLvba + " demo --quiet --frames 8 --out " + dir / "demo");
  ASSERT_EQ(demo.exit_code, 0) << demo.output;
  for (const char* row : {"PSNR (dB)", "SSIM", "camera error", "exposure error", "project.ini"}) {
    EXPECT_NE(demo.output.find(row), std::string::npos) << row << "\n" << demo.output;
  }
  EXPECT_TRUE(fs::is_regular_file(dir / "demo/run/sparse/0/points3D.bin"));
}

TEST(Help, EveryCommandDocumentsItself) {
  for (const char* cmd : {"convert-model", "simulate", "inspect", "eval", "lidar-ba", "run", "demo", "default-config"}) {
    const auto help = testing::RunCommand(kLvba + " " + cmd + " --help");
    EXPECT_EQ(help.exit_code, 0) << cmd;
    EXPECT_NE(help.output.find("Options:"), std::string::npos) << cmd << help.output;
  }
}

}  // namespace
}  // namespace lvba

namespace lvba {
namespace {

// A simulated surround rig (three cameras) through `lvba run` and the real colmap: one COLMAP
// camera per rig camera, every image registered under the dataset's image root, ground-truth
// errors and the evaluation per camera.
TEST(RigRun, SurroundRigGivesOneModelThatColmapReads) {
  testing::TempDir dir;
  const std::string sim = dir / "sim", out = dir / "out";
  ASSERT_EQ(testing::RunCommand(kLvba + " simulate --cameras surround --frames 8 --width 160 --height 120 --out " + sim)
                .exit_code, 0);
  const auto run = testing::RunCommand(kLvba + " run --dataset " + sim + " --no-keyframes --no-trainer-outputs --quiet --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  ASSERT_TRUE(testing::ColmapAvailable());
  const auto analyzer = testing::RunCommand("colmap model_analyzer --path " + out + "/sparse/0");
  ASSERT_EQ(analyzer.exit_code, 0) << analyzer.output;
  EXPECT_EQ(testing::ColmapAnalyzerValue(analyzer.output, "Cameras"), 3.0) << analyzer.output;
  EXPECT_EQ(testing::ColmapAnalyzerValue(analyzer.output, "Registered images"), 24.0) << analyzer.output;
  // The image root is the dataset's: every name resolves there.
  const std::string ini = testing::ReadText(out + "/project.ini");
  EXPECT_NE(ini.find("image_path=" + fs::absolute(sim + "/camera/images").lexically_normal().string()), std::string::npos) << ini;
  const Reconstruction model = ReadModel(out + "/sparse/0");
  for (const auto& [id, image] : model.Images()) {
    EXPECT_TRUE(fs::exists(sim + "/camera/images/" + image.name)) << image.name;
    const std::string camera = image.name.substr(0, image.name.find('/'));
    EXPECT_EQ(image.camera_id, camera == "front" ? 1u : camera == "left" ? 2u : 3u) << image.name;
  }
  const nlohmann::json m = ReadJson(out + "/report.json")["metrics"];
  ASSERT_EQ(m["final"]["cameras"].size(), 3u) << m.dump();
  for (size_t c = 0; c < 3; ++c) {
    EXPECT_GT(m["final"]["cameras"][c]["psnr"].get<double>(), m["initial"]["cameras"][c]["psnr"].get<double>()) << m.dump();
  }
  // Per-camera TUM files.
  for (const char* f : {"camera_poses.txt", "camera_poses_left.txt", "camera_poses_right.txt"}) {
    EXPECT_TRUE(fs::is_regular_file(out + "/poses/" + f)) << f;
  }
}

}  // namespace
}  // namespace lvba
