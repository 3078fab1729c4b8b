#include "pipeline/chunked_run.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "pipeline/chunk_hierarchy.h"
#include "pipeline/chunk_merge.h"
#include "pipeline/run_config.h"
#include "pipeline/run_html_report.h"
#include "pipeline/run_report.h"
#include "util/atomic_directory.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/hash.h"
#include "util/output_folder.h"
#include "util/peak_memory.h"
#include "util/process_pool.h"
#include "util/progress.h"
#include "util/run_log.h"

namespace lvba {

namespace fs = std::filesystem;

namespace {

std::string LastLines(const std::string& path, size_t count) {
  std::ifstream file(path);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(file, line)) lines.push_back(line);
  std::string text;
  for (size_t i = lines.size() > count ? lines.size() - count : 0; i < lines.size(); ++i) text += "\n  " + lines[i];
  return text;
}

// What a chunk's result depends on besides its options: every frame of the dataset (files with
// their size and time, poses) and the rig. A changed input invalidates every kept chunk.
std::string DatasetListing(const Dataset& d) {
  std::ostringstream s;
  s << std::setprecision(17) << d.root << " " << d.format << "\n";
  const auto pose = [&](const Rigid3d& r) {
    s << " " << r.rotation.w() << " " << r.rotation.x() << " " << r.rotation.y() << " " << r.rotation.z() << " "
      << r.translation.transpose();
  };
  for (const RigCamera& c : d.rig.cameras) {
    s << c.name << " " << c.camera.width << " " << c.camera.height;
    for (double p : c.camera.params) s << " " << p;
    pose(c.lidar_from_cam);
    s << " " << c.time_offset << "\n";
  }
  const auto file = [&](const std::string& path) {
    std::error_code ec;
    s << " " << path << " " << fs::file_size(path, ec) << " " << fs::last_write_time(path, ec).time_since_epoch().count();
  };
  for (const CameraFrame& f : d.camera_frames) {
    s << f.name << " " << f.timestamp;
    file(f.image_path);
    pose(f.world_from_cam);
    s << "\n";
  }
  for (const LidarFrame& f : d.lidar_frames) {
    s << f.timestamp << " " << f.keyframe;
    file(f.scan_path);
    pose(f.world_from_lidar);
    s << "\n";
  }
  return s.str();
}

// The key a finished chunk is marked with: the listing, its frames, its run's arguments (with
// --threads: results are deterministic per thread count), the lvba executable (its size and time:
// a rebuilt lvba may solve differently) and the content of every file the arguments name (a config).
std::string ChunkKey(const std::string& listing, const Dataset& d, const Chunk& chunk, const std::vector<std::string>& argv,
                     const std::vector<std::string>& child_args) {
  std::ostringstream s;
  std::error_code ec;
  s << "lvba " << argv[0] << " " << fs::file_size(argv[0], ec) << " "
    << fs::last_write_time(argv[0], ec).time_since_epoch().count() << "\n"
    << listing << "frames";
  for (size_t i = chunk.first; i < chunk.last; ++i) s << " " << d.camera_frames[i].name;
  s << "\nargs";
  for (size_t i = 1; i < argv.size(); ++i) s << " " << argv[i];
  for (const std::string& a : child_args) {
    if (fs::is_regular_file(a, ec)) {
      std::ifstream f(a, std::ios::binary);
      s << "\nfile " << a << "\n" << f.rdbuf();
    }
  }
  return Fnv1a64Hex(s.str());
}

bool ChunkIsDone(const std::string& run_dir, const std::string& key) {
  std::ifstream f(run_dir + ".done");
  std::string line;
  return f && std::getline(f, line) && line == key && fs::is_regular_file(run_dir + "/report.json");
}

void MarkChunkDone(const std::string& run_dir, const std::string& key) {
  AtomicFile file(run_dir + ".done", false);
  file.stream() << key << "\n";
  file.Commit();
}

// What the hierarchy gave the merge: each chunk's correction (none: the overlap chain), and its
// nodes, for report.json.
struct HierarchyRun {
  std::vector<ChunkPlacement> corrections;
  size_t levels = 0, nodes_run = 0, nodes_kept = 0;
};

// Merge, evaluate, write the outputs of the whole recording into `out` and commit it.
// `chunks_dir`, when given, becomes OUT/chunks just before the commit.
void MergeAndWrite(const Dataset& d, const RunOptions& options, const ChunkPlan& plan,
                   const std::vector<std::string>& run_dirs, AtomicDirectory* out, const std::string& out_dir,
                   const HierarchyRun& hierarchy, const std::string& inputs_json, RunLog* log, RunResult* result,
                   const std::string& chunks_dir = "", size_t chunks_kept = 0) {
  MergedChunks merged;
  {
    StageClock clock("merge chunks", &result->timings, log);
    merged = MergeChunks(d, plan, run_dirs, hierarchy.corrections);
  }
  for (size_t k = 0; k < merged.chunks.size(); ++k) {
    char line[200];
    std::snprintf(line, sizeof(line), "chunk %zu: overlap disagreement %.4f m / %.4f deg after alignment, exposure x%.4f",
                  k, merged.chunks[k].overlap_translation_m, merged.chunks[k].overlap_rotation_deg,
                  merged.chunks[k].exposure_scale);
    log->Info(line);
    if (k > 0) {
      result->chunk_overlaps.push_back(
          {plan.chunks[k].first, merged.chunks[k].overlap_translation_m, merged.chunks[k].overlap_rotation_deg});
    }
  }
  // A bad chunk is merged (the outputs stay complete) but never silently: the run is degraded.
  result->chunk_overlap_limits = options.chunk_overlap;
  for (const std::string& bad : ChunksPastOverlapLimits(plan, merged, options.chunk_overlap)) {
    log->Warn(bad);
    result->degraded.push_back(bad);
  }
  result->world_from_cam = merged.world_from_cam;
  result->world_from_lidar = merged.world_from_lidar;
  result->exposures = merged.exposures;
  if (options.evaluate) {
    std::vector<Rigid3d> input_lidar, input_cam;
    for (const LidarFrame& f : d.lidar_frames) input_lidar.push_back(f.world_from_lidar);
    for (const CameraFrame& f : d.camera_frames) input_cam.push_back(f.world_from_cam);
    {
      StageClock clock("evaluate input poses", &result->timings, log);
      result->initial = EvaluatePoses(d, input_lidar, input_cam, std::vector<double>(input_cam.size(), 1.0),
                                      options.evaluation, "input", log);
    }
    StageClock clock("evaluate final poses", &result->timings, log);
    result->final = EvaluatePoses(d, result->world_from_lidar, result->world_from_cam, result->exposures,
                                  options.evaluation, "final", log);
  }
  {
    StageClock clock("write outputs", &result->timings, log);
    RunProducts products;
    products.dataset = &d;
    products.world_from_lidar = result->world_from_lidar;
    products.world_from_cam = result->world_from_cam;
    products.exposures = result->exposures;
    products.scene = &merged.scene;
    products.map = options.evaluation.map;
    products.map_window_shots = options.evaluation.window_shots;
    products.write_pcd = options.write_pcd;
    products.colour_points3D = options.colour_points3D;
    products.trainer = options.trainer;
    result->counts = WriteRunOutputs(products, out->path(), out_dir);
  }
  result->peak_rss_mib = PeakResidentMiB();
  nlohmann::json report = nlohmann::json::parse(RunReportJson(*result, options, inputs_json));
  nlohmann::json chunks = nlohmann::json::array();
  for (size_t k = 0; k < plan.chunks.size(); ++k) {
    const ChunkMergeInfo& m = merged.chunks[k];
    chunks.push_back({{"first_frame", plan.chunks[k].first},
                      {"last_frame", plan.chunks[k].last},
                      {"alignment_translation_m", m.merged_from_chunk.translation.norm()},
                      {"alignment_rotation_deg",
                       RotationDifferenceDeg(m.merged_from_chunk.rotation, Eigen::Quaterniond::Identity())},
                      {"overlap_translation_m", m.overlap_translation_m},
                      {"overlap_rotation_deg", m.overlap_rotation_deg},
                      {"overlap_past_limit", k > 0 && !options.chunk_overlap.Within(m.overlap_translation_m,
                                                                                    m.overlap_rotation_deg)},
                      {"exposure_scale", m.exposure_scale},
                      {"points3D", m.points3D}});
  }
  report["chunks"] = chunks;
  report["chunk_overlap_limits"] = {{"max_overlap_m", options.chunk_overlap.max_translation_m},
                                    {"max_overlap_deg", options.chunk_overlap.max_rotation_deg}};
  report["chunks_kept"] = chunks_kept;  // finished chunks of a killed run that were not run again
  report["chunk_alignment"] = hierarchy.corrections.empty() ? "overlap chain" : "hierarchical LiDAR BA";
  report["hierarchy"] = {{"levels", hierarchy.levels}, {"nodes_run", hierarchy.nodes_run}, {"nodes_kept", hierarchy.nodes_kept}};
  if (merged.extrinsic) {
    nlohmann::json per_chunk = nlohmann::json::array();
    for (const Rigid3d& dk : merged.extrinsic->chunk_correction) {
      per_chunk.push_back(RotationDifferenceDeg(dk.rotation, Eigen::Quaterniond::Identity()));
    }
    report["recording_extrinsic_correction"] = {
        {"rotation_deg", RotationDifferenceDeg(merged.extrinsic->mean_correction.rotation, Eigen::Quaterniond::Identity())},
        {"translation_m", merged.extrinsic->mean_correction.translation.norm()},
        {"chunk_rotation_deg", per_chunk}};
  }
  {
    AtomicFile file(out->path() + "/report.json", false);
    file.stream() << report.dump(2) << "\n";
    file.Commit();
  }
  WriteHtmlReport(out->path() + "/report.html", *result, d.root + " (" + d.format + ", " +
                  std::to_string(plan.chunks.size()) + " chunks)", {});
  log->WriteTo(out->path() + "/lvba.log");
  // OUT is committed before the chunk runs move into it: were they moved first, a failed or killed
  // commit would remove them with the temporary folder, and a resume would start from nothing.
  // A kill between the two renames leaves a complete OUT and the chunks beside it, still resumable.
  out->Commit();
  if (!chunks_dir.empty()) {
    std::error_code ec;
    fs::rename(chunks_dir, out_dir + "/chunks", ec);
    if (ec) {
      log->Warn(chunks_dir + ": the chunk runs stay here, they could not move into " + out_dir + " (" + ec.message() + ")");
    }
  }
}

// The counts, degraded reasons and warnings of one chunk's report.json, added to `result`.
void AddChunkCounts(const nlohmann::json& j, size_t k, RunResult* result) {
  const nlohmann::json& c = j.value("counts", nlohmann::json::object());
  result->plane_voxels += c.value("plane_voxels", size_t(0));
  result->plane_points += c.value("plane_points", size_t(0));
  // The fraction of the smallest chunk: the one closest to "unstructured".
  const double fraction = c.value("plane_point_fraction", 0.0);
  result->plane_point_fraction = k == 0 ? fraction : std::min(result->plane_point_fraction, fraction);
  result->local_points += c.value("scene_points", size_t(0));
  result->global_points += c.value("global_scene_points", size_t(0));
  result->residual_blocks += c.value("residual_blocks", size_t(0));
  result->lidar_lm_iterations += c.value("lidar_lm_iterations", 0);
  result->visual_lm_iterations += c.value("visual_lm_iterations", 0);
  for (const auto& reason : j.value("degraded", nlohmann::json::array())) {
    result->degraded.push_back("chunk " + std::to_string(k) + ": " + reason.get<std::string>());
  }
  for (const auto& w : j.value("warnings", nlohmann::json::array())) {
    result->warnings.push_back("chunk " + std::to_string(k) + ": " + w.get<std::string>());
  }
}

bool HierarchyApplies(const RunOptions& options, const ChunkPlan& plan) {
  return options.hierarchy.enabled && !options.lidar.skip_ba && plan.chunks.size() > 1;
}

// Level by level, the nodes not kept from an earlier run, as `lvba hierarchy-node` jobs (at most
// `jobs` at a time); then the chunks' corrections. A failed node throws, naming it and its log.
HierarchyRun RunHierarchyJobs(const HierarchyInputs& in, const ChunkedRunOptions& chunked, const std::string& plan_dir,
                              RunLog* log, RunResult* result) {
  StageClock clock("hierarchy jobs", &result->timings, log);
  const HierarchyLevels levels = PlanHierarchy(HierarchyKeyframes(*in.plan, in.hierarchy), in.hierarchy);
  HierarchyRun run;
  run.levels = levels.size();
  std::error_code ec;
  fs::create_directories(in.dir, ec);
  if (ec) throw IoError(in.dir + ": cannot create the hierarchy's folder (" + ec.message() + ")");
  for (size_t level = 1; level <= levels.size(); ++level) {
    std::vector<ChildCommand> commands;
    std::vector<size_t> nodes;
    for (size_t i = 0; i < levels[level - 1].size(); ++i) {
      if (HierarchyNodeIsDone(in, level, i)) {
        ++run.nodes_kept;
        continue;
      }
      ChildCommand c;
      // The dataset as the chunks load it (their arguments), every planned frame.
      c.argv = {SelfExecutable(), "hierarchy-node", "--plan", plan_dir, "--level", std::to_string(level), "--node",
                std::to_string(i), "--dataset", in.plan->dataset, "--format", in.plan->format, "--images",
                plan_dir + "/all.images", "--no-keyframes", "--quiet", "--threads", std::to_string(chunked.threads_per_job)};
      c.argv.insert(c.argv.end(), chunked.child_args.begin(), chunked.child_args.end());
      char log_name[64];
      std::snprintf(log_name, sizeof(log_name), "/level_%zu_node_%03zu.log", level, i);
      c.log_path = in.dir + log_name;
      commands.push_back(std::move(c));
      nodes.push_back(i);
    }
    log->Info("hierarchy: level " + std::to_string(level) + " of " + std::to_string(levels.size()) + ", " +
              std::to_string(levels[level - 1].size()) + " nodes, " + std::to_string(commands.size()) + " to run");
    run.nodes_run += commands.size();
    Progress progress("hierarchy: level " + std::to_string(level) + " nodes", commands.size());
    const std::vector<int> codes = RunProcesses(
        commands, chunked.jobs, [](size_t, int, void* p) { static_cast<Progress*>(p)->Tick(); }, &progress);
    for (size_t j = 0; j < codes.size(); ++j) {
      if (codes[j] != 0) {
        throw Error("hierarchy node " + std::to_string(nodes[j]) + " of level " + std::to_string(level) +
                    " failed with exit code " + std::to_string(codes[j]) + "; its log ends:" +
                    LastLines(commands[j].log_path, 3));
      }
    }
  }
  run.corrections = ChunkPlacements(in);
  return run;
}

// The same in this process (`lvba merge-chunks` after engines that ran only the chunks).
HierarchyRun RunMissingHierarchyNodes(const HierarchyInputs& in, RunLog* log, RunResult* result) {
  StageClock clock("hierarchy", &result->timings, log);
  const HierarchyLevels levels = PlanHierarchy(HierarchyKeyframes(*in.plan, in.hierarchy), in.hierarchy);
  HierarchyRun run;
  run.levels = levels.size();
  for (size_t level = 1; level <= levels.size(); ++level) {
    for (size_t i = 0; i < levels[level - 1].size(); ++i) {
      if (HierarchyNodeIsDone(in, level, i)) {
        ++run.nodes_kept;
      } else {
        RunHierarchyNode(in, level, i);
        ++run.nodes_run;
      }
    }
  }
  run.corrections = ChunkPlacements(in);
  return run;
}

}  // namespace

void AddChunkReport(const std::string& run_dir, size_t k, RunResult* result) {
  const std::string path = run_dir + "/report.json";
  std::ifstream file(path);
  if (!file) return;
  const nlohmann::json j = nlohmann::json::parse(file, nullptr, false);
  if (j.is_discarded()) throw FormatError(path + ": not valid JSON (the chunk's report was damaged after its run)");
  try {
    AddChunkCounts(j, k, result);
  } catch (const nlohmann::json::exception& e) {
    // A field of the wrong type: the report was edited or damaged after its run.
    throw FormatError(path + ": " + e.what());
  }
}

// A node's key holds only the options a node reads (the LiDAR stage's and the hierarchy's), so a
// parent and its node jobs, whose other switches differ (--no-eval, ...), compute the same key.
HierarchyInputs HierarchyInputsOf(const Dataset& d, const ChunkPlan& plan, const std::string& plan_dir,
                                  const std::vector<std::string>& run_dirs, const RunOptions& options) {
  HierarchyInputs in;
  in.dataset = &d;
  in.plan = &plan;
  in.run_dirs = run_dirs;
  in.dir = HierarchyDir(plan_dir);
  in.lidar = options.lidar;
  in.lidar.skip_ba = false;
  in.hierarchy = options.hierarchy;
  RunOptions keyed;
  keyed.lidar = in.lidar;
  keyed.hierarchy = in.hierarchy;
  in.options_text = ConfigToYaml(keyed);
  return in;
}

std::string ChunkedRunOptions::Check() const {
  const std::string p = plan.Check();
  if (!p.empty()) return p;
  if (jobs < 1) return "--jobs must be at least 1";
  if (threads_per_job < 1) return "threads per chunk job must be at least 1";
  return "";
}

RunResult RunChunkedPipeline(const Dataset& d, const RunOptions& options, const ChunkedRunOptions& chunked,
                             const std::string& out_dir, const std::string& inputs_json, bool overwrite) {
  for (const std::string& problem : {options.Check(), chunked.Check()}) {
    if (!problem.empty()) throw OptionError(problem);
  }
  AtomicDirectory out(out_dir, {"run", overwrite, DatasetInputPaths(d)});
  RunLog log(Progress::IsQuiet());
  RunResult result;
  const ChunkPlan plan = PlanChunks(d, chunked.plan);
  // The chunk runs outlive a killed run beside OUT (chunked_run.h), in a folder only lvba writes.
  fs::path out_path = fs::path(out_dir).lexically_normal();
  if (out_path.filename().empty()) out_path = out_path.parent_path();  // "OUT/" names OUT too
  const std::string chunks_dir = out_path.string() + ".chunks";
  CheckOutputFolder(chunks_dir, {"run-chunks", overwrite, DatasetInputPaths(d)});
  std::error_code ec;
  if (chunked.restart) fs::remove_all(chunks_dir, ec);
  fs::create_directories(chunks_dir, ec);
  if (ec) throw IoError(chunks_dir + ": cannot create the chunk runs' folder (" + ec.message() + ")");
  WriteOutputMarker(chunks_dir, "run-chunks");
  WriteChunkPlan(chunks_dir, plan);
  log.Info("chunks: " + std::to_string(plan.chunks.size()) + " of up to " + std::to_string(chunked.plan.chunk_frames) +
           " frames (overlap " + std::to_string(plan.overlap_frames) + ") over " +
           std::to_string(d.camera_frames.size()) + " camera frames, " + std::to_string(chunked.jobs) + " at a time");
  for (const std::string& w : d.warnings) log.Warn(w), result.warnings.push_back(w);

  const std::string self = SelfExecutable();
  const std::string listing = DatasetListing(d);
  std::vector<ChildCommand> commands;
  std::vector<std::string> run_dirs, keys;
  std::vector<size_t> to_run;  // chunk indices, in order
  size_t kept = 0;
  for (size_t k = 0; k < plan.chunks.size(); ++k) {
    run_dirs.push_back(ChunkRunDir(chunks_dir, k));
    ChildCommand c;
    c.argv = {self, "run", "--dataset", plan.dataset, "--format", plan.format, "--images", ChunkImagesPath(chunks_dir, k),
              "--no-keyframes", "--no-eval", "--no-trainer-outputs", "--quiet", "--threads",
              std::to_string(chunked.threads_per_job),
              "--out", run_dirs.back()};
    c.argv.insert(c.argv.end(), chunked.child_args.begin(), chunked.child_args.end());
    c.log_path = run_dirs.back() + ".log";
    keys.push_back(ChunkKey(listing, d, plan.chunks[k], c.argv, chunked.child_args));
    if (ChunkIsDone(run_dirs.back(), keys.back())) {
      ++kept;
      continue;
    }
    fs::remove(run_dirs.back() + ".done", ec);
    to_run.push_back(k);
    commands.push_back(std::move(c));
  }
  if (kept > 0) {
    log.Info("chunks: " + std::to_string(kept) + " of " + std::to_string(plan.chunks.size()) + " kept from " + chunks_dir +
             " (complete, same dataset and options); running the other " + std::to_string(to_run.size()));
  }
  std::vector<int> codes;
  {
    StageClock clock("chunk jobs", &result.timings, &log);
    Progress progress("chunks: runs", commands.size());
    struct Done {
      Progress* progress;
      const std::vector<size_t>* to_run;
      const std::vector<std::string>* run_dirs;
      const std::vector<std::string>* keys;
    } done{&progress, &to_run, &run_dirs, &keys};
    // Each chunk's marker is written as soon as it finishes, so a kill keeps it.
    codes = RunProcesses(
        commands, chunked.jobs,
        [](size_t i, int code, void* p) {
          const Done& d = *static_cast<Done*>(p);
          const size_t k = (*d.to_run)[i];
          if (code == 0 || code == kExitDegraded) MarkChunkDone((*d.run_dirs)[k], (*d.keys)[k]);
          d.progress->Tick();  // after the marker: a chunk shown done is one a resume keeps
        },
        &done);
  }
  for (size_t i = 0; i < codes.size(); ++i) {
    const size_t k = to_run[i];
    if (codes[i] != 0 && codes[i] != kExitDegraded) {
      throw Error("chunk " + std::to_string(k) + " (frames " + std::to_string(plan.chunks[k].first) + ".." +
                  std::to_string(plan.chunks[k].last - 1) + ") failed with exit code " + std::to_string(codes[i]) +
                  "; its log ends:" + LastLines(commands[i].log_path, 3));
    }
  }
  for (size_t k = 0; k < plan.chunks.size(); ++k) {
    AddChunkReport(run_dirs[k], k, &result);
    // The chunk's project.ini names the temporary folder it was written in: open the merged one.
    fs::remove(run_dirs[k] + "/project.ini", ec);
  }
  HierarchyRun hierarchy;
  if (HierarchyApplies(options, plan)) {
    hierarchy = RunHierarchyJobs(HierarchyInputsOf(d, plan, chunks_dir, run_dirs, options), chunked, chunks_dir, &log, &result);
  }
  MergeAndWrite(d, options, plan, run_dirs, &out, out_dir, hierarchy, inputs_json, &log, &result, chunks_dir, kept);
  return result;
}

RunResult MergeChunkRuns(const Dataset& d, const RunOptions& options, const std::string& plan_dir,
                         const std::vector<std::string>& run_dirs, const std::string& out_dir,
                         const std::string& inputs_json, bool overwrite) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw OptionError(problem);
  const ChunkPlan plan = ReadChunkPlan(plan_dir);
  if (run_dirs.size() != plan.chunks.size()) {
    throw OptionError(plan_dir + "/plan.json has " + std::to_string(plan.chunks.size()) + " chunks but " +
                      std::to_string(run_dirs.size()) + " run folders were given");
  }
  std::vector<std::string> inputs = DatasetInputPaths(d);
  inputs.push_back(plan_dir);
  inputs.insert(inputs.end(), run_dirs.begin(), run_dirs.end());
  AtomicDirectory out(out_dir, {"merge-chunks", overwrite, inputs});
  RunLog log(Progress::IsQuiet());
  RunResult result;
  for (size_t k = 0; k < run_dirs.size(); ++k) AddChunkReport(run_dirs[k], k, &result);
  HierarchyRun hierarchy;
  if (HierarchyApplies(options, plan)) {
    hierarchy = RunMissingHierarchyNodes(HierarchyInputsOf(d, plan, plan_dir, run_dirs, options), &log, &result);
  }
  MergeAndWrite(d, options, plan, run_dirs, &out, out_dir, hierarchy, inputs_json, &log, &result);
  return result;
}

}  // namespace lvba
