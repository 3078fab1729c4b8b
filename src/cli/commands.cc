#include "cli/commands.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <map>
#include <memory>

#include "cli/dataset_args.h"
#include "cli/interop_commands.h"
#include "cli/model_commands.h"
#include "cli/output_args.h"
#include "cli/run_commands.h"
#include "colmap_io/model_io.h"
#include "dataset/dataset_loader.h"
#include "dataset/rosbag_dataset.h"
#include "evaluation/evaluator.h"
#include "geometry/timed_pose.h"
#include "pipeline/lidar_stage.h"
#include "pipeline/run_outputs.h"
#include "simulator/simulator.h"
#include "util/atomic_directory.h"
#include "util/error.h"
#include "util/progress.h"
#include "util/termination.h"
#include "util/text_lines.h"

namespace lvba {
namespace {

void AddConvertModel(CLI::App* app) {
  auto* cmd = app->add_subcommand(
      "convert-model",
      "Read a COLMAP sparse model (.bin or .txt, with lvba side files) and write it as BIN, TXT "
      "or both");
  struct Options {
    std::string input, output, type = "BOTH";
    bool overwrite = false;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("--input", opt->input, "model folder to read")->required();
  cmd->add_option("--output", opt->output, "model folder to write (replaced atomically)")->required();
  AddOverwriteFlag(cmd, &opt->overwrite);
  cmd->add_option("--output-type", opt->type, "BIN, TXT or BOTH")
      ->check(CLI::IsMember({"BIN", "TXT", "BOTH"}))
      ->capture_default_str();
  cmd->callback([opt] {
    AtomicDirectory out(opt->output, {"convert-model", opt->overwrite, {opt->input}});
    const Reconstruction reconstruction = ReadModel(opt->input);
    const std::map<std::string, ModelFormat> formats = {
        {"BIN", ModelFormat::kBinary}, {"TXT", ModelFormat::kText}, {"BOTH", ModelFormat::kBoth}};
    WriteModel(out.path(), reconstruction, formats.at(opt->type));
    out.Commit();
    std::cout << "convert-model: " << reconstruction.Cameras().size() << " cameras, "
              << reconstruction.Images().size() << " images, "
              << reconstruction.Points3D().size() << " points -> " << opt->output << "\n";
  });
}

void AddSimulate(CLI::App* app) {
  auto* cmd = app->add_subcommand("simulate",
                                  "Simulate a LiDAR + camera rig in a textured scene; writes the lvba folder "
                                  "format with ground truth (gt/)");
  struct Options {
    SimulatorOptions sim;
    std::string out, pose_noise, lidar_drift, extrinsic_error, exposure_range;
    bool overwrite = false;
  };
  auto opt = std::make_shared<Options>();
  SimulatorOptions& s = opt->sim;
  auto pair_text = [](double a, double b) { return std::to_string(a).substr(0, 6) + "," + std::to_string(b).substr(0, 6); };
  opt->pose_noise = pair_text(s.pose_noise_m, s.pose_noise_deg);
  opt->lidar_drift = pair_text(s.lidar_drift_m, s.lidar_drift_deg);
  opt->extrinsic_error = pair_text(s.extrinsic_error_m, s.extrinsic_error_deg);
  opt->exposure_range = pair_text(s.exposure_min, s.exposure_max);
  cmd->add_option("--out", opt->out, "output folder (replaced atomically)")->required();
  AddOverwriteFlag(cmd, &opt->overwrite);
  cmd->add_option("--frames", s.frames, "number of LiDAR and camera frames (10 Hz)")->capture_default_str();
  cmd->add_option("--seed", s.seed, "random seed (same seed, same files)")->capture_default_str();
  cmd->add_option("--width", s.width, "image width")->capture_default_str();
  cmd->add_option("--height", s.height, "image height")->capture_default_str();
  cmd->add_option("--trajectory", s.trajectory, "street (car drive) or loop (handheld loop back to the start)")
      ->capture_default_str();
  cmd->add_option("--lidar", s.lidar, "spinning32, spinning64 or livox")->capture_default_str();
  cmd->add_option("--pose-noise", opt->pose_noise, "T_M,R_DEG: independent error of each initial camera pose")
      ->capture_default_str();
  cmd->add_option("--lidar-drift", opt->lidar_drift,
                  "T_M,R_DEG: random-walk error per frame of the initial LiDAR and camera poses")
      ->capture_default_str();
  cmd->add_option("--extrinsic-error", opt->extrinsic_error, "T_M,R_DEG: error of rig.yaml's lidar_from_cam")
      ->capture_default_str();
  cmd->add_option("--time-offset", s.time_offset, "seconds by which the initial camera poses lag the images")
      ->capture_default_str();
  cmd->add_option("--exposure-range", opt->exposure_range, "LO,HI: range of the per-frame exposure")
      ->capture_default_str();
  cmd->add_option("--image-noise", s.image_noise, "sigma of the image noise in 8-bit levels")->capture_default_str();
  cmd->add_option("--cameras", s.cameras, "mono, stereo (left/right 0.5 m apart) or surround (front/left/right)")
      ->capture_default_str();
  cmd->callback([opt] {
    SimulatorOptions& s = opt->sim;
    std::tie(s.pose_noise_m, s.pose_noise_deg) = ParsePair(opt->pose_noise, "--pose-noise");
    std::tie(s.lidar_drift_m, s.lidar_drift_deg) = ParsePair(opt->lidar_drift, "--lidar-drift");
    std::tie(s.extrinsic_error_m, s.extrinsic_error_deg) = ParsePair(opt->extrinsic_error, "--extrinsic-error");
    std::tie(s.exposure_min, s.exposure_max) = ParsePair(opt->exposure_range, "--exposure-range");
    const SimulationSummary summary = Simulate(s, opt->out, opt->overwrite);
    std::cout << "simulate: " << summary.images << " images, " << summary.lidar_points << " LiDAR points -> "
              << opt->out << "\n";
  });
}

void AddInspect(CLI::App* app) {
  auto* cmd = app->add_subcommand("inspect", "Load a dataset (any format) and print what was found");
  auto opt = std::make_shared<DatasetArgs>();
  AddDatasetOptions(cmd, opt.get());
  cmd->callback([opt] {
    if (opt->load.format == "rosbag" || (opt->load.format == "auto" && std::filesystem::path(opt->dir).extension() == ".bag")) {
      // The topic table needs no rig; the dataset summary follows when there is one.
      std::cout << "topics:\n";
      for (const BagTopic& t : ListBagTopics(opt->dir)) {
        const double span = t.last_time - t.first_time;
        std::cout << "  " << t.topic << "  " << t.type << "  " << t.count << " messages";
        if (t.count > 1 && span > 0) {
          std::ostringstream rate;
          rate << std::fixed << std::setprecision(1) << (t.count - 1) / span;
          std::cout << "  " << rate.str() << " Hz";
        }
        std::cout << "\n";
      }
      const std::string rig = opt->load.rosbag.rig_path.empty()
                                  ? (std::filesystem::path(opt->dir).parent_path() / "rig.yaml").string()
                                  : opt->load.rosbag.rig_path;
      if (!std::filesystem::exists(rig)) {
        std::cout << "(no rig.yaml: pass --rig to load the frames)\n";
        return;
      }
    }
    const Dataset d = LoadFromArgs(opt.get());
    double path = 0;  // of the first camera
    const CameraFrame* last = nullptr;
    for (const CameraFrame& f : d.camera_frames) {
      if (f.camera != 0) continue;
      if (last != nullptr) path += TranslationDifference(f.world_from_cam, last->world_from_cam);
      last = &f;
    }
    size_t lidar_keyframes = 0;
    for (const LidarFrame& f : d.lidar_frames) lidar_keyframes += f.keyframe ? 1 : 0;
    std::cout << "format: " << d.format << "\n";
    for (const RigCamera& c : d.rig.cameras) {
      size_t images = 0;
      for (const CameraFrame& f : d.camera_frames) images += &d.rig.cameras[f.camera] == &c ? 1 : 0;
      std::cout << "camera" << (c.name.empty() ? std::string() : " " + c.name) << ": " << CameraModelName(c.camera.model_id)
                << " " << c.camera.width << "x" << c.camera.height << ", " << images << " images\n";
    }
    std::cout << "camera frames: " << d.camera_frames.size() << " (path " << path << " m, "
              << d.camera_frames.back().timestamp - d.camera_frames.front().timestamp << " s)\n"
              << "lidar frames: " << d.lidar_frames.size() << " (" << lidar_keyframes << " nearest to a camera frame)\n"
              << "ground truth: " << (d.ground_truth ? "yes" : "no") << "\n";
    for (const std::string& w : d.warnings) std::cout << "warning: " << w << "\n";
  });
}

void AddEval(CLI::App* app) {
  auto* cmd = app->add_subcommand("eval",
                                  "Colourise the LiDAR map from camera poses, render it into every image and report "
                                  "PSNR/SSIM/coverage (and pose/exposure errors with ground truth)");
  struct Options {
    DatasetArgs data;
    std::string model, exposures, lidar_poses, camera_poses, out, dump;
    bool overwrite = false;
    EvaluationOptions eval;
  };
  auto opt = std::make_shared<Options>();
  AddDatasetOptions(cmd, &opt->data);
  cmd->add_option("--model", opt->model, "COLMAP sparse model whose poses (matched by image name) are judged");
  cmd->add_option("--exposures", opt->exposures, "'name eps' file of relative exposures (default: model's, else 1)");
  cmd->add_option("--lidar-poses", opt->lidar_poses, "TUM world_from_lidar poses placing the scans (default: dataset's)");
  cmd->add_option("--camera-poses", opt->camera_poses, "TUM world_from_cam poses to judge (camera-clock timestamps)");
  cmd->add_option("--out", opt->out, "output folder for report.json (replaced atomically)")->required();
  AddOverwriteFlag(cmd, &opt->overwrite);
  cmd->add_option("--dump", opt->dump, "folder for comparison PNGs, psnr_per_frame.svg and map_rgb.ply");
  cmd->add_option("--voxel-size", opt->eval.map.voxel_size, "radiance map voxel size (m)")->capture_default_str();
  cmd->add_option("--max-splat", opt->eval.render.max_splat_half_size, "largest splat half-size (pixels), --render splat")
      ->capture_default_str();
  cmd->add_option_function<std::string>(
         "--render",
         [opt](const std::string& name) {
           if (!RenderModeFromName(name, &opt->eval.render.mode)) {
             throw CLI::ValidationError("--render", "expected points or splat, got '" + name + "'");
           }
         },
         "points: one pixel per map point (default); splat: voxel-sized squares")
      ->default_str("points");
  cmd->add_option("--min-range", opt->eval.map.min_range, "LiDAR points nearer the scanner are not coloured (m)")
      ->capture_default_str();
  cmd->add_option("--max-range", opt->eval.map.max_range, "nor farther ones (m; 0: no limit)")->capture_default_str();
  cmd->add_flag("--held-out", opt->eval.held_out,
                "colour the map from every other shot and render it into the rest, and the other way round "
                "(scores how poses agree with their neighbours, not how each fits its own image)");
  cmd->callback([opt] {
    const Dataset dataset = LoadFromArgs(&opt->data);
    AtomicDirectory out(opt->out, {"eval", opt->overwrite,
                                   InputsOf(dataset, {opt->model, opt->exposures, opt->lidar_poses, opt->camera_poses})});
    EvaluationInput input = InputFromDataset(dataset);
    if (!opt->model.empty()) ApplyModel(ReadModel(opt->model), opt->model, &input);
    if (!opt->exposures.empty()) ApplyExposures(ReadExposuresFile(opt->exposures), opt->exposures, &input);
    if (!opt->lidar_poses.empty()) ApplyLidarPoses(opt->lidar_poses, &input);
    if (!opt->camera_poses.empty()) ApplyCameraPoses(opt->camera_poses, &input);
    opt->eval.render.voxel_size = opt->eval.map.voxel_size;
    opt->eval.dump_dir = opt->dump;
    // A dump folder inside OUT is written into the folder being built, so that the swap keeps it.
    if (!opt->dump.empty()) {
      const std::filesystem::path dump_in_out =
          std::filesystem::absolute(opt->dump).lexically_normal().lexically_relative(
              std::filesystem::absolute(opt->out).lexically_normal());
      if (!dump_in_out.empty() && *dump_in_out.begin() != "..") {
        opt->eval.dump_dir = out.path() + "/" + dump_in_out.string();
      }
    }
    const EvaluationResult result = Evaluate(input, opt->eval);
    WriteEvaluationReport(out.path() + "/report.json", result);
    out.Commit();
    std::printf("eval: %zu images, PSNR %.3f dB, SSIM %.4f, coverage %.3f, %zu map points -> %s/report.json\n",
                result.images.size(), result.psnr, result.ssim, result.coverage, result.map_points, opt->out.c_str());
    if (result.pose_errors) {
      std::printf("eval: camera error (aligned) median %.4f m / %.4f deg\n", result.pose_errors->translation_aligned.median,
                  result.pose_errors->rotation_aligned_deg.median);
    }
  });
}

void AddLidarBA(CLI::App* app) {
  auto* cmd = app->add_subcommand("lidar-ba",
                                  "Stage 1 alone: LiDAR bundle adjustment (BALM2-style), camera poses moved by eq. 1, "
                                  "plane points");
  struct Options {
    DatasetArgs data;
    std::string out;
    bool overwrite = false;
    LidarStageOptions stage;
  };
  auto opt = std::make_shared<Options>();
  AddDatasetOptions(cmd, &opt->data);
  cmd->add_option("--out", opt->out, "output folder (replaced atomically)")->required();
  AddOverwriteFlag(cmd, &opt->overwrite);
  cmd->add_option("--root-voxel", opt->stage.ba.voxels.root_voxel_size, "root voxel size (m) of the final iterations")
      ->capture_default_str();
  cmd->add_option("--dense-max-scans", opt->stage.ba.dense_max_scans,
                  "up to this many free scans dense normal equations, past it sparse (lidar.dense_max_scans)")
      ->capture_default_str();
  cmd->callback([opt] {
    const Dataset dataset = LoadFromArgs(&opt->data);
    AtomicDirectory out(opt->out, {"lidar-ba", opt->overwrite, InputsOf(dataset)});
    std::vector<double>& sizes = opt->stage.ba.root_voxel_sizes;
    for (double& s : sizes) s = std::max(s, opt->stage.ba.voxels.root_voxel_size);
    const LidarStageResult r = RunLidarStage(dataset, opt->stage);
    WritePoseFiles(out.path(), dataset, r.world_from_lidar, r.world_from_cam);
    WritePlanePointsPly(out.path() + "/plane_points.ply", r.plane_points);
    WriteLidarStageReport(out.path() + "/report.json", dataset, r);
    out.Commit();
    std::printf("lidar-ba: %zu plane voxels, thickness %.4f -> %.4f m, %zu plane points -> %s\n", r.ba.plane_voxels,
                r.ba.initial_thickness, r.ba.final_thickness, r.plane_points.size(), opt->out.c_str());
    for (const std::string& w : r.warnings) std::printf("warning: %s\n", w.c_str());
  });
}

}  // namespace

int RunCommandLine(int argc, char** argv) {
  // A SIGTERM or Ctrl-C removes the outputs being built instead of leaving them half-written.
  InstallTerminationCleanup();
  CLI::App app{
      "lvba: LiDAR-Visual Bundle Adjustment (Li et al. 2024). Turns LiDAR scans, images and rough "
      "poses into refined camera poses, exposures, a COLMAP model and a coloured map."};
  app.set_version_flag("--version", LVBA_VERSION);  // CMake's project(VERSION)
  app.require_subcommand(0, 1);
  AddConvertModel(&app);
  AddSimulate(&app);
  AddInspect(&app);
  AddEval(&app);
  AddLidarBA(&app);
  // A command that succeeded with a caveat sets it (kExitDegraded).
  int exit_code = 0;
  AddRun(&app, &exit_code);
  AddDemo(&app, &exit_code);
  AddChunkPlan(&app);
  AddMergeChunks(&app, &exit_code);
  AddHierarchyNode(&app);
  AddDefaultConfig(&app);
  AddExportColmapPcd(&app);
  AddImportColmapPcd(&app);
  AddModelFromPoses(&app);
  AddAlignModel(&app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const OutputFolderError& e) {
    std::cerr << "lvba: error: " << e.what() << "\n";
    return 2;
  } catch (const Error& e) {
    std::cerr << "lvba: error: " << e.what() << "\n";
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    // The standard library's file errors name their paths: a user's problem, not ours.
    std::cerr << "lvba: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "lvba: internal error: " << e.what() << "\n";
    return 1;
  }
  if (app.get_subcommands().empty()) std::cout << app.help();
  return exit_code;
}

}  // namespace lvba
