#include "cli/run_commands.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <omp.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/dataset_args.h"
#include "cli/output_args.h"
#include "pipeline/chunk_hierarchy.h"
#include "pipeline/chunked_run.h"
#include "pipeline/pipeline.h"
#include "pipeline/run_config.h"
#include "simulator/simulator.h"
#include "util/atomic_directory.h"
#include "util/error.h"
#include "util/progress.h"

namespace lvba {

namespace {

// Switches shared by run, demo and merge-chunks, applied over the config file.
struct RunSwitches {
  std::string config;
  bool no_global_points = false, no_exposure = false, skip_lidar_ba = false, skip_visual_ba = false,
       no_map_alignment = false, no_eval = false, no_trainer_outputs = false;
  int threads = 0;
  bool quiet = false;
};

// The on/off switches in one table, so that `lvba run --chunk` forwards to each chunk's run
// exactly the ones that change the result (not --no-eval: the merge evaluates once; nor
// --no-trainer-outputs: the merge writes those).
struct FlagSwitch {
  const char* name;
  bool RunSwitches::*value;
  const char* help;
  bool forward_to_chunks;
};
const FlagSwitch kFlagSwitches[] = {
    {"--no-global-points", &RunSwitches::no_global_points, "no global scene points (the paper's w/o GSP ablation)", true},
    {"--no-exposure", &RunSwitches::no_exposure, "no relative exposure times, all eps = 1 (w/o RET ablation)", true},
    {"--skip-lidar-ba", &RunSwitches::skip_lidar_ba, "keep the input LiDAR poses", true},
    {"--skip-visual-ba", &RunSwitches::skip_visual_ba, "stop after the LiDAR stage", true},
    {"--no-map-alignment", &RunSwitches::no_map_alignment,
     "no alignment of each image to the coloured LiDAR map after the visual BA (the patch BA's poses)", true},
    {"--no-eval", &RunSwitches::no_eval, "skip the before/after colorize-and-render evaluation", false},
    // Chunks get it always: the merge writes these once for the whole recording.
    {"--no-trainer-outputs", &RunSwitches::no_trainer_outputs,
     "no images/, depths/, transforms.json or sparse_pc.ply (the 3DGS / nerfstudio outputs)", false},
};

void AddRunSwitches(CLI::App* cmd, RunSwitches* s) {
  cmd->add_option("--config", s->config, "YAML config (see `lvba default-config` for every key and default)");
  for (const FlagSwitch& f : kFlagSwitches) cmd->add_flag(f.name, s->*f.value, f.help);
  cmd->add_option("--threads", s->threads, "worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
  cmd->add_flag("--quiet", s->quiet, "no progress or log lines on stderr (OUT/lvba.log still has them)");
}

// The switches again as arguments, for the `lvba run` of each chunk (threads are set per job).
std::vector<std::string> ChildArgs(const RunSwitches& s, const DatasetArgs& data) {
  std::vector<std::string> args;
  if (!s.config.empty()) args.insert(args.end(), {"--config", std::filesystem::absolute(s.config).string()});
  for (const FlagSwitch& f : kFlagSwitches) {
    if (f.forward_to_chunks && s.*f.value) args.push_back(f.name);
  }
  if (!data.load.initial_poses.empty()) {
    args.insert(args.end(), {"--initial-poses", std::filesystem::absolute(data.load.initial_poses).string()});
  }
  if (!data.perturb_cameras.empty()) args.insert(args.end(), {"--perturb-cameras", data.perturb_cameras});
  if (data.load.kitti_cameras != DatasetLoadOptions().kitti_cameras) {
    std::string cameras;
    for (int c : data.load.kitti_cameras) cameras += (cameras.empty() ? "" : ",") + std::to_string(c);
    args.insert(args.end(), {"--cameras", cameras});
  }
  const std::vector<std::string> rosbag = RosbagArgs(data.load.rosbag);
  args.insert(args.end(), rosbag.begin(), rosbag.end());
  return args;
}

// The recording of a chunk plan, loaded as its chunks were planned (every planned frame, no
// keyframe selection), for the merge and the hierarchy's nodes.
Dataset LoadPlannedDataset(const std::string& plan_dir, const ChunkPlan& plan, const std::string& initial_poses,
                           const RosbagOptions& rosbag) {
  DatasetLoadOptions load;
  load.format = plan.format;
  load.initial_poses = initial_poses;
  load.rosbag = rosbag;
  load.image_list = plan_dir + "/all.images";
  load.select_keyframes = false;
  return LoadDataset(plan.dataset, load);
}

RunOptions OptionsFrom(const RunSwitches& s) {
  RunOptions o;
  if (!s.config.empty()) ApplyConfigFile(s.config, &o);
  if (s.no_global_points) o.visual.global_points = false;
  if (s.no_exposure) o.visual.estimate_exposure = false;
  if (s.skip_lidar_ba) o.lidar.skip_ba = true;
  if (s.skip_visual_ba) o.skip_visual_ba = true;
  if (s.no_map_alignment) o.alignment.enabled = false;
  if (s.no_eval) o.evaluate = false;
  if (s.no_trainer_outputs) {
    o.trainer.images = o.trainer.depths = o.trainer.transforms_json = false;
    o.trainer.init_points = 0;
  }
  if (s.threads > 0) omp_set_num_threads(s.threads);
  Progress::SetQuiet(s.quiet);
  const std::string problem = o.Check();
  if (!problem.empty()) throw OptionError(problem);
  return o;
}

// The rows of the run's summary table. An enum, not a string key: a switch over it covers every
// row (the compiler says which is missing), so no cell can be left unformatted.
enum class TableRow { kPsnr, kSsim, kCoverage, kCameraCm, kCameraAlignedCm, kCameraDeg, kExposurePercent };

std::string Fixed(double value, int digits) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.*f", digits, value);
  return text;
}

std::string Cell(const std::optional<EvaluationResult>& r, TableRow row) {
  if (!r) return "-";
  const auto& pose = r->pose_errors;
  switch (row) {
    case TableRow::kPsnr:
      return Fixed(r->psnr, 2);
    case TableRow::kSsim:
      return Fixed(r->ssim, 4);
    case TableRow::kCoverage:
      return Fixed(r->coverage, 3);
    case TableRow::kCameraCm:
      return pose ? Fixed(100 * pose->translation_raw.median, 2) : "-";
    case TableRow::kCameraAlignedCm:
      return pose ? Fixed(100 * pose->translation_aligned.median, 2) : "-";
    case TableRow::kCameraDeg:
      return pose ? Fixed(pose->rotation_raw_deg.median, 3) : "-";
    case TableRow::kExposurePercent:
      return r->exposure_errors ? Fixed(100 * r->exposure_errors->median, 2) : "-";
  }
  return "-";
}

void PrintTable(const RunResult& r) {
  std::printf("\n%-34s %12s %15s %15s %12s\n", "", "input", "after LiDAR BA", "after patch BA", "final");
  const struct {
    const char* label;
    TableRow row;
  } rows[] = {{"PSNR (dB)", TableRow::kPsnr},
              {"SSIM", TableRow::kSsim},
              {"coverage", TableRow::kCoverage},
              {"camera error, median (cm)", TableRow::kCameraCm},
              {"  after rigid alignment (cm)", TableRow::kCameraAlignedCm},
              {"camera error, median (deg)", TableRow::kCameraDeg},
              {"exposure error, median (%)", TableRow::kExposurePercent}};
  for (const auto& row : rows) {
    std::printf("%-34s %12s %15s %15s %12s\n", row.label, Cell(r.initial, row.row).c_str(),
                Cell(r.after_lidar_ba, row.row).c_str(), Cell(r.before_map_alignment, row.row).c_str(),
                Cell(r.final, row.row).c_str());
  }
  std::printf("\n");
}

void PrintWhere(const std::string& out) {
  std::printf("outputs in %s:\n"
              "  sparse/0/        COLMAP model (.bin + .txt): refined poses, scene points with tracks\n"
              "  database.db      COLMAP database (cameras, images with input priors, keypoints, matches)\n"
              "  project.ini      colmap gui --project_path %s/project.ini\n"
              "  map_rgb.ply      coloured map (exposure-compensated), with plane normals\n"
              "  poses/           TUM camera_poses.txt and lidar_poses.txt; exposures.txt\n"
              "  report.json      metrics before/after, counts, timings; lvba.log the run's log\n",
              out.c_str(), out.c_str());
}

// A run whose stages found nothing to optimise still wrote every output (with the input poses), as
// does a chunked run with a bad chunk; it exits with its own code so that scripts can tell it from
// a refined result and from a failure.
void ReportDegraded(const RunResult& r, int* exit_code) {
  if (r.degraded.empty()) return;
  for (const std::string& reason : r.degraded) std::fprintf(stderr, "lvba: degraded: %s\n", reason.c_str());
  std::fprintf(stderr, "lvba: outputs written, but degraded as above (exit code %d)\n", kExitDegraded);
  *exit_code = kExitDegraded;
}

void PrintRunSummary(const RunResult& r, const std::string& out, int* exit_code) {
  PrintTable(r);
  PrintWhere(out);
  ReportDegraded(r, exit_code);
}

}  // namespace

void AddRun(CLI::App* app, int* exit_code) {
  auto* cmd = app->add_subcommand(
      "run", "The whole pipeline: LiDAR BA -> camera pose update (eq. 1) -> photometric visual BA -> COLMAP model, "
             "database, coloured map, poses, exposures, report.json");
  struct Options {
    DatasetArgs data;
    RunSwitches switches;
    std::string out;
    bool overwrite = false;
    ChunkedRunOptions chunked;
    int chunk = 0;
  };
  auto opt = std::make_shared<Options>();
  AddDatasetOptions(cmd, &opt->data);
  AddRunSwitches(cmd, &opt->switches);
  cmd->add_option("--out", opt->out, "output folder (replaced atomically on success)")->required();
  AddOverwriteFlag(cmd, &opt->overwrite);
  cmd->add_option("--chunk", opt->chunk,
                  "long recordings: solve overlapping chunks of this many shots (camera frames; a rig's whole shots) as "
                  "separate processes, then merge (0: one problem)")
      ->capture_default_str();
  cmd->add_option("--overlap", opt->chunked.plan.overlap_frames, "frames shared by consecutive chunks")
      ->capture_default_str();
  cmd->add_option("--jobs", opt->chunked.jobs, "chunk processes at a time (threads are shared out among them)")
      ->capture_default_str();
  cmd->add_flag("--restart", opt->chunked.restart,
                "with --chunk: run every chunk again, even those a killed run into OUT finished (OUT.chunks/)");
  cmd->callback([opt, exit_code] {
    const RunOptions options = OptionsFrom(opt->switches);
    Dataset dataset = LoadFromArgs(&opt->data);
    if (!opt->switches.config.empty()) dataset.outside_files.push_back(opt->switches.config);
    const nlohmann::json inputs = {{"dataset", std::filesystem::absolute(opt->data.dir).string()},
                                   {"format", dataset.format},
                                   {"frames", opt->data.frames},
                                   {"images", opt->data.load.image_list},
                                   {"chunk", opt->chunk},
                                   {"config", opt->switches.config}};
    RunResult r;
    if (opt->chunk > 0) {
      ChunkedRunOptions chunked = opt->chunked;
      chunked.plan.chunk_frames = opt->chunk;
      chunked.child_args = ChildArgs(opt->switches, opt->data);
      chunked.threads_per_job = std::max(1, omp_get_max_threads() / std::max(1, chunked.jobs));
      r = RunChunkedPipeline(dataset, options, chunked, opt->out, inputs.dump(), opt->overwrite);
    } else {
      r = RunPipeline(dataset, options, opt->out, inputs.dump(), opt->overwrite);
    }
    PrintRunSummary(r, opt->out, exit_code);
  });
}

void AddDemo(CLI::App* app, int* exit_code) {
  auto* cmd = app->add_subcommand(
      "demo", "Simulate a street recording with rough poses and varying exposure (no data needed), run the whole "
              "pipeline on it and print the before/after table");
  struct Options {
    RunSwitches switches;
    std::string out = "demo_out";
    bool overwrite = false;
    SimulatorOptions sim;
  };
  auto opt = std::make_shared<Options>();
  SimulatorOptions& s = opt->sim;
  // A front-end-like start: drifting LiDAR poses, camera poses off by centimetres and tenths of a
  // degree, exposure varying by +-30 %. Small enough to finish in a few minutes on 2 cores.
  s.frames = 24;
  s.width = 480, s.height = 360;
  s.pose_noise_m = 0.05, s.pose_noise_deg = 0.5;
  s.lidar_drift_m = 0.01, s.lidar_drift_deg = 0.05;
  s.exposure_min = 0.7, s.exposure_max = 1.3;
  AddRunSwitches(cmd, &opt->switches);
  cmd->add_option("--out", opt->out, "output folder; the simulated recording goes to OUT/dataset, the run to OUT/run")
      ->capture_default_str();
  AddOverwriteFlag(cmd, &opt->overwrite);
  cmd->add_option("--frames", s.frames, "simulated frames")->capture_default_str();
  cmd->add_option("--seed", s.seed, "simulator seed")->capture_default_str();
  cmd->callback([opt, exit_code] {
    const RunOptions options = OptionsFrom(opt->switches);
    const std::string dataset_dir = opt->out + "/dataset";
    // OUT holds two atomic outputs of their own (the recording and the run), so it is checked
    // and marked here, once, rather than swapped.
    std::vector<std::string> inputs;
    if (!opt->switches.config.empty()) inputs.push_back(opt->switches.config);
    CheckOutputFolder(opt->out, {"demo", opt->overwrite, inputs});
    std::filesystem::create_directories(opt->out);
    WriteOutputMarker(opt->out, "demo");
    Simulate(opt->sim, dataset_dir, opt->overwrite);
    DatasetLoadOptions load;
    load.select_keyframes = false;
    Dataset dataset = LoadDataset(dataset_dir, load);
    dataset.outside_files = inputs;
    const nlohmann::json description = {{"dataset", std::filesystem::absolute(dataset_dir).string()},
                                        {"format", dataset.format},
                                        {"simulated", true},
                                        {"config", opt->switches.config}};
    const RunResult r = RunPipeline(dataset, options, opt->out + "/run", description.dump(), opt->overwrite);
    std::printf("demo: %zu simulated frames (%dx%d), ground truth in %s/gt\n", dataset.camera_frames.size(),
                opt->sim.width, opt->sim.height, dataset_dir.c_str());
    PrintRunSummary(r, opt->out + "/run", exit_code);
  });
}

void AddChunkPlan(CLI::App* app) {
  auto* cmd = app->add_subcommand(
      "chunk-plan", "Split a long recording into overlapping chunks: OUT/chunk_NNN.images for one `lvba run --images` "
                    "job each (GNU parallel, Slurm), then `lvba merge-chunks`");
  struct Options {
    DatasetArgs data;
    ChunkPlanOptions plan;
    std::string out;
    bool overwrite = false;
  };
  auto opt = std::make_shared<Options>();
  AddDatasetOptions(cmd, &opt->data);
  cmd->add_option("--chunk", opt->plan.chunk_frames, "shots per chunk (camera frames; a rig's whole shots)")
      ->capture_default_str();
  cmd->add_option("--overlap", opt->plan.overlap_frames, "frames shared by consecutive chunks")->capture_default_str();
  cmd->add_option("--out", opt->out, "plan folder (replaced atomically; the chunk runs go inside it)")->required();
  AddOverwriteFlag(cmd, &opt->overwrite);
  cmd->callback([opt] {
    opt->data.load.validate_images = false;  // the chunk jobs check their own images
    const Dataset dataset = LoadFromArgs(&opt->data);
    AtomicDirectory out(opt->out, {"chunk-plan", opt->overwrite, InputsOf(dataset)});
    const ChunkPlan plan = PlanChunks(dataset, opt->plan);
    WriteChunkPlan(out.path(), plan);
    out.Commit();
    std::printf("chunk-plan: %zu chunks over %zu camera frames -> %s/chunk_*.images\n", plan.chunks.size(),
                dataset.camera_frames.size(), opt->out.c_str());
    std::printf("each: lvba run --dataset %s --format %s --images %s/chunk_NNN.images --no-keyframes --out "
                "%s/run_NNN\nthen: lvba merge-chunks --plan %s --out OUT\n",
                plan.dataset.c_str(), plan.format.c_str(), opt->out.c_str(), opt->out.c_str(), opt->out.c_str());
  });
}

void AddMergeChunks(CLI::App* app, int* exit_code) {
  auto* cmd = app->add_subcommand(
      "merge-chunks", "Merge the chunk runs of a `lvba chunk-plan` into the outputs of one run (poses, exposures, "
                      "model, database, coloured map, report)");
  struct Options {
    RunSwitches switches;
    std::string plan, out, initial_poses;
    RosbagOptions rosbag;
    std::vector<std::string> runs;
    bool overwrite = false;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("--plan", opt->plan, "plan folder (plan.json)")->required();
  cmd->add_option("--runs", opt->runs, "run output of each chunk, in order (default: PLAN/run_NNN)");
  cmd->add_option("--initial-poses", opt->initial_poses, "kitti_odometry, rosbag: as given to the chunk runs");
  AddRosbagOptions(cmd, &opt->rosbag);
  cmd->add_option("--out", opt->out, "output folder (replaced atomically on success)")->required();
  AddOverwriteFlag(cmd, &opt->overwrite);
  AddRunSwitches(cmd, &opt->switches);
  cmd->callback([opt, exit_code] {
    const RunOptions options = OptionsFrom(opt->switches);
    const ChunkPlan plan = ReadChunkPlan(opt->plan);
    Dataset dataset = LoadPlannedDataset(opt->plan, plan, opt->initial_poses, opt->rosbag);
    if (!opt->switches.config.empty()) dataset.outside_files.push_back(opt->switches.config);
    std::vector<std::string> runs = opt->runs;
    if (runs.empty()) {
      for (size_t k = 0; k < plan.chunks.size(); ++k) runs.push_back(ChunkRunDir(opt->plan, k));
    }
    const nlohmann::json inputs = {{"dataset", plan.dataset}, {"format", plan.format}, {"plan", opt->plan},
                                   {"config", opt->switches.config}};
    const RunResult r = MergeChunkRuns(dataset, options, opt->plan, runs, opt->out, inputs.dump(), opt->overwrite);
    PrintRunSummary(r, opt->out, exit_code);
  });
}

void AddHierarchyNode(CLI::App* app) {
  auto* cmd = app->add_subcommand(
      "hierarchy-node", "One node of a chunk plan's hierarchical LiDAR BA, after its chunk runs, level by level (GNU "
                        "parallel, Slurm); the dataset options and switches are the chunk runs' own, --images the plan's "
                        "all.images");
  struct Options {
    DatasetArgs data;
    RunSwitches switches;
    std::string plan;
    size_t level = 0, node = 0;
    bool levels = false;
  };
  auto opt = std::make_shared<Options>();
  AddDatasetOptions(cmd, &opt->data);
  AddRunSwitches(cmd, &opt->switches);
  cmd->add_option("--plan", opt->plan, "plan folder (plan.json, the chunk runs run_NNN/)")->required();
  cmd->add_option("--level", opt->level, "level, from 1 (the chunks' keyframes) to the top");
  cmd->add_option("--node", opt->node, "node of the level, from 0");
  cmd->add_flag("--levels", opt->levels, "print the node count of each level, bottom first, one a line, and nothing else");
  cmd->callback([opt] {
    const RunOptions options = OptionsFrom(opt->switches);
    const ChunkPlan plan = ReadChunkPlan(opt->plan);
    if (opt->levels) {
      if (!options.hierarchy.enabled || options.lidar.skip_ba) return;  // the merge chains the chunks
      const HierarchyLevels levels = PlanHierarchy(HierarchyKeyframes(plan, options.hierarchy), options.hierarchy);
      for (const auto& level : levels) std::printf("%zu\n", level.size());
      return;
    }
    opt->data.load.validate_images = false;  // the node reads scans only; the chunk runs checked the images
    const Dataset dataset = LoadFromArgs(&opt->data);
    std::vector<std::string> runs;
    for (size_t k = 0; k < plan.chunks.size(); ++k) runs.push_back(ChunkRunDir(opt->plan, k));
    RunHierarchyNode(HierarchyInputsOf(dataset, plan, opt->plan, runs, options), opt->level, opt->node);
  });
}

void AddDefaultConfig(CLI::App* app) {
  auto* cmd = app->add_subcommand("default-config",
                                  "Print every `lvba run` config key with its default and meaning (a valid YAML config)");
  cmd->callback([] { std::cout << ConfigToYaml(RunOptions()); });
}

}  // namespace lvba
