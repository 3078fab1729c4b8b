// Long recordings as overlapping chunks: the plan, the merge rules (the hierarchy's placement or
// the overlap chain, ownership, exposure re-anchoring), `lvba run --chunk`, and the same jobs run by
// GNU parallel (scripts/chunks_parallel.sh) and as Slurm array tasks (scripts/slurm/, run by hand
// with SLURM_ARRAY_TASK_ID), which must all give the same result.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "colmap_io/model_io.h"
#include "geometry/timed_pose.h"
#include "lidar/point_cloud_formats.h"
#include "pipeline/chunk_hierarchy.h"
#include "pipeline/chunk_plan.h"
#include "support/run_command.h"
#include "support/temp_dir.h"
#include "util/error.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;
const std::string kLvba = LVBA_BINARY;
const std::string kSource = LVBA_SOURCE_DIR;

std::string Slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

Dataset FramesNamed(size_t n) {
  Dataset d;
  d.root = "/data/rec";
  d.format = "folder";
  for (size_t i = 0; i < n; ++i) {
    CameraFrame f;
    f.name = std::to_string(1000 + i) + ".png";
    d.camera_frames.push_back(f);
  }
  return d;
}

TEST(ChunkPlan, ChunksOverlapCoverEveryFrameAndFoldAShortTail) {
  ChunkPlanOptions o;
  o.chunk_frames = 10, o.overlap_frames = 4;
  const ChunkPlan plan = PlanChunks(FramesNamed(20), o);
  ASSERT_EQ(plan.chunks.size(), 3u);
  EXPECT_EQ(plan.chunks[0].first, 0u);
  EXPECT_EQ(plan.chunks[0].last, 10u);
  EXPECT_EQ(plan.chunks[1].first, 6u);
  EXPECT_EQ(plan.chunks[1].last, 16u);
  EXPECT_EQ(plan.chunks[2].first, 12u);
  EXPECT_EQ(plan.chunks[2].last, 20u);
  EXPECT_EQ(plan.chunks[1].images.front(), "1006.png");
  // 23 frames: a fourth chunk [18, 23) would be mostly overlap; it joins the third.
  const ChunkPlan folded = PlanChunks(FramesNamed(23), o);
  ASSERT_EQ(folded.chunks.size(), 3u);
  EXPECT_EQ(folded.chunks[2].first, 12u);
  EXPECT_EQ(folded.chunks[2].last, 23u);
  // 25 frames: [18, 25) has enough frames of its own.
  EXPECT_EQ(PlanChunks(FramesNamed(25), o).chunks.size(), 4u);
  // Owners: the first half of each overlap stays with the earlier chunk.
  const std::vector<size_t> owner = FrameOwners(plan);
  ASSERT_EQ(owner.size(), 20u);
  EXPECT_EQ(owner[7], 0u);
  EXPECT_EQ(owner[8], 1u);
  EXPECT_EQ(owner[13], 1u);
  EXPECT_EQ(owner[14], 2u);
  // A recording shorter than a chunk is one chunk.
  EXPECT_EQ(PlanChunks(FramesNamed(6), o).chunks.size(), 1u);
  o.overlap_frames = 10;
  EXPECT_THROW(PlanChunks(FramesNamed(20), o), OptionError);
}

// A rig: chunks count shots and hold all of their images, and an overlap's owner boundary never
// falls inside a shot.
TEST(ChunkPlan, ARigsChunksHoldWholeShots) {
  Dataset d = FramesNamed(20);  // 10 shots of 2 images
  d.rig.cameras.resize(2);
  for (size_t i = 0; i < d.camera_frames.size(); ++i) {
    d.camera_frames[i].shot = static_cast<uint32_t>(i / 2);
    d.camera_frames[i].camera = static_cast<uint32_t>(i % 2);
  }
  ChunkPlanOptions o;
  o.chunk_frames = 5, o.overlap_frames = 3;  // shots [0, 5), [2, 7), [4, 9), [6, 10)
  const ChunkPlan plan = PlanChunks(d, o);
  ASSERT_EQ(plan.chunks.size(), 4u);
  EXPECT_EQ(plan.chunks[1].first, 4u);
  EXPECT_EQ(plan.chunks[1].last, 14u);
  EXPECT_EQ(plan.chunks[3].first, 12u);
  EXPECT_EQ(plan.chunks[3].last, 20u);
  std::vector<uint32_t> shots;
  for (const CameraFrame& f : d.camera_frames) shots.push_back(f.shot);
  const std::vector<size_t> owner = FrameOwners(plan, shots);
  for (size_t i = 0; i < owner.size(); i += 2) EXPECT_EQ(owner[i], owner[i + 1]) << "shot " << i / 2;
  EXPECT_EQ(owner[6], 0u);  // the middle of overlap [4, 10) is frame 7, inside shot 3: it stays
  EXPECT_EQ(owner[8], 1u);
  // A shot whose images are not contiguous in time cannot be chunked.
  std::swap(d.camera_frames[3].shot, d.camera_frames[5].shot);
  EXPECT_THROW(PlanChunks(d, o), FormatError);
}

TEST(ChunkPlan, WrittenPlanReadsBackAndBadPlansNameTheFile) {
  testing::TempDir dir;
  ChunkPlanOptions o;
  o.chunk_frames = 8, o.overlap_frames = 3;
  const ChunkPlan plan = PlanChunks(FramesNamed(17), o);
  WriteChunkPlan(dir / "plan", plan);
  const ChunkPlan back = ReadChunkPlan(dir / "plan");
  ASSERT_EQ(back.chunks.size(), plan.chunks.size());
  for (size_t k = 0; k < plan.chunks.size(); ++k) EXPECT_EQ(back.chunks[k].images, plan.chunks[k].images);
  EXPECT_EQ(back.dataset, "/data/rec");
  // all.images lists every frame once.
  const std::string all = Slurp(dir / "plan/all.images");
  EXPECT_EQ(std::count(all.begin(), all.end(), '\n'), 18);  // a comment and 17 names
  EXPECT_NE(all.find("\n1016.png\n"), std::string::npos);
  std::ofstream(ChunkImagesPath(dir / "plan", 1), std::ios::app) << "extra.png\n";
  try {
    ReadChunkPlan(dir / "plan");
    ADD_FAILURE() << "a chunk list longer than the plan was accepted";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("chunk_001.images:"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadChunkPlan(dir / "nowhere"), IoError);
}

TEST(ChunkHierarchy, LevelsShrinkByTheWindowToOneTop) {
  HierarchyOptions o;  // window 10, top 20
  EXPECT_TRUE(PlanHierarchy(1, o).empty());
  HierarchyLevels l = PlanHierarchy(11, o);  // a 1,000-frame drive in chunks of 100: one top
  ASSERT_EQ(l.size(), 1u);
  EXPECT_EQ(l[0], (std::vector<std::pair<size_t, size_t>>{{0, 11}}));
  l = PlanHierarchy(111, o);  // 10,000 frames: 11 windows (the last folded into the one before), then the top
  ASSERT_EQ(l.size(), 2u);
  ASSERT_EQ(l[0].size(), 11u);
  EXPECT_EQ(l[0].front(), (std::pair<size_t, size_t>{0, 10}));
  EXPECT_EQ(l[0].back(), (std::pair<size_t, size_t>{100, 111}));
  EXPECT_EQ(l[1], (std::vector<std::pair<size_t, size_t>>{{0, 11}}));
  o.window = 4, o.max_top = 3;
  l = PlanHierarchy(50, o);  // 50 -> 13 -> 3 -> 1
  ASSERT_EQ(l.size(), 3u);
  EXPECT_EQ(l[0].size(), 13u);
  EXPECT_EQ(l[0].back(), (std::pair<size_t, size_t>{48, 50}));  // 2 of 4 is half a window: kept
  EXPECT_EQ(l[1].size(), 3u);
  EXPECT_EQ(l[1].back(), (std::pair<size_t, size_t>{8, 13}));  // 1 of 4 is less than half: folded
  // Every level covers the one below once, in order.
  for (size_t level = 0; level < l.size(); ++level) {
    const size_t below = level == 0 ? 50 : l[level - 1].size();
    EXPECT_EQ(l[level].front().first, 0u);
    EXPECT_EQ(l[level].back().second, below);
    for (size_t i = 1; i < l[level].size(); ++i) EXPECT_EQ(l[level][i].first, l[level][i - 1].second);
  }
  EXPECT_EQ(l[2].size(), 1u);
  o.window = 1;
  EXPECT_NE(o.Check(), "");
}

// One simulated 20-frame recording, run in three chunks of 10 with 4 shared frames.
class ChunkedRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    const auto sim = testing::RunCommand(kLvba + " simulate --out " + Sim() +
                                         " --frames 20 --width 240 --height 180 --pose-noise 0.05,0.5 --seed 3");
    ASSERT_EQ(sim.exit_code, 0) << sim.output;
  }
  static void TearDownTestSuite() {
    delete chunked_;
    chunked_ = nullptr;
    delete dir_;
  }
  // ctest runs every test in a process of its own, so the chunked run is made on first use:
  // the test that needs only the recording does not pay for it.
  static const testing::CommandResult& Chunked() {
    if (chunked_ == nullptr) {
      chunked_ = new testing::CommandResult(testing::RunCommand(
          kLvba + " run --dataset " + Sim() + " --no-keyframes --quiet --threads 2 --chunk 10 --overlap 4 --jobs 2 --out " +
          (*dir_ / "chunked")));
    }
    return *chunked_;
  }
  static std::string Sim() { return *dir_ / "sim"; }
  static nlohmann::json Report(const std::string& run) { return nlohmann::json::parse(Slurp(*dir_ / run + "/report.json")); }
  static testing::TempDir* dir_;
  static testing::CommandResult* chunked_;
};
testing::TempDir* ChunkedRun::dir_ = nullptr;
testing::CommandResult* ChunkedRun::chunked_ = nullptr;

TEST_F(ChunkedRun, MergedResultIsRefinedWithOneExposureScale) {
  ASSERT_EQ(Chunked().exit_code, 0) << Chunked().output;
  const nlohmann::json r = Report("chunked");
  EXPECT_EQ(r["status"], "ok");
  ASSERT_EQ(r["chunks"].size(), 3u);
  for (size_t k = 1; k < 3; ++k) {
    // The chunks agree in their overlaps once aligned (a wrong alignment leaves centimetres).
    EXPECT_LT(r["chunks"][k]["overlap_translation_m"].get<double>(), 0.01) << k;
    EXPECT_LT(r["chunks"][k]["overlap_rotation_deg"].get<double>(), 0.1) << k;
  }
  // Each chunk fixes its first frame's exposure at 1; the simulated exposures vary by +-20 %, so
  // the later chunks need rescaling, and after it the whole sequence matches the ground truth.
  EXPECT_GT(std::abs(r["chunks"][2]["exposure_scale"].get<double>() - 1.0), 0.05);
  const nlohmann::json& final = r["evaluations"]["final"];
  EXPECT_LT(final["exposure_errors"]["median"].get<double>(), 0.02);
  EXPECT_LT(final["pose_errors"]["translation_m"]["aligned"]["median"].get<double>(), 0.01);
  EXPECT_GT(r["metrics"]["final"]["psnr"].get<double>(), r["metrics"]["initial"]["psnr"].get<double>() + 2.0);
  // One model for the whole recording, with the scene points of every chunk.
  const Reconstruction model = ReadModel(*dir_ / "chunked/sparse/0");
  EXPECT_EQ(model.Images().size(), 20u);
  size_t points = 0;
  for (const auto& c : r["chunks"]) points += c["points3D"].get<size_t>();
  EXPECT_EQ(model.Points3D().size(), points);
  EXPECT_TRUE(model.Validate().empty()) << model.Validate();
  // The trainer outputs are written once, for the merged recording, not by every chunk.
  EXPECT_TRUE(fs::is_directory(*dir_ / "chunked/depths"));
  EXPECT_EQ(std::distance(fs::directory_iterator(*dir_ / "chunked/depths"), fs::directory_iterator()), 20);
  for (const auto& entry : fs::recursive_directory_iterator(*dir_ / "chunked")) {
    if (entry.path().filename() == "depths") {
      EXPECT_EQ(entry.path().parent_path(), fs::path(*dir_ / "chunked")) << entry.path();
    }
  }
  if (testing::ColmapAvailable()) {
    const auto a = testing::RunCommand("colmap model_analyzer --path " + (*dir_ / "chunked/sparse/0"));
    ASSERT_EQ(a.exit_code, 0) << a.output;
    EXPECT_EQ(testing::ColmapAnalyzerValue(a.output, "Registered images"), 20);
    EXPECT_EQ(testing::ColmapAnalyzerValue(a.output, "Points"), static_cast<double>(points));
  }
}

TEST_F(ChunkedRun, GnuParallelAndSlurmTasksGiveTheSameResult) {
  ASSERT_EQ(Chunked().exit_code, 0) << Chunked().output;
  const std::string expected = Slurp(*dir_ / "chunked/poses/camera_poses.txt");
  const std::string env = "LVBA_BIN=" + kLvba + " ";
  if (testing::RunCommand("command -v parallel").exit_code == 0) {
    const auto p = testing::RunCommand(env + "bash " + kSource + "/scripts/chunks_parallel.sh " + Sim() + " " +
                                       (*dir_ / "par") + " 10 4 2 --no-keyframes");
    ASSERT_EQ(p.exit_code, 0) << p.output;
    EXPECT_EQ(Slurp(*dir_ / "par/merged/poses/camera_poses.txt"), expected);
    EXPECT_EQ(Slurp(*dir_ / "par/merged/exposures.txt"), Slurp(*dir_ / "chunked/exposures.txt"));
  }
  // The Slurm job scripts are plain bash: each array task by hand, then the merge job.
  const std::string plan = *dir_ / "slurm/plan";
  ASSERT_EQ(testing::RunCommand(kLvba + " chunk-plan --no-keyframes --dataset " + Sim() + " --chunk 10 --overlap 4 --out " + plan)
                .exit_code,
            0);
  for (int task = 0; task < 3; ++task) {
    const auto t = testing::RunCommand(env + "SLURM_ARRAY_TASK_ID=" + std::to_string(task) +
                                       " SLURM_CPUS_PER_TASK=1 bash " + kSource + "/scripts/slurm/chunk_job.sbatch " + plan);
    ASSERT_EQ(t.exit_code, 0) << t.output;
  }
  // Three chunks are one level of one node, the top: its array of one task.
  const auto levels = testing::RunCommand(kLvba + " hierarchy-node --levels --plan " + plan + " --dataset " + Sim());
  ASSERT_EQ(levels.exit_code, 0) << levels.output;
  EXPECT_EQ(levels.output, "1\n");
  const auto h = testing::RunCommand(env + "SLURM_ARRAY_TASK_ID=0 SLURM_CPUS_PER_TASK=1 bash " + kSource +
                                     "/scripts/slurm/hierarchy_job.sbatch " + plan + " 1");
  ASSERT_EQ(h.exit_code, 0) << h.output;
  EXPECT_TRUE(fs::exists(plan + "/hierarchy/level_1_node_000.done"));
  const auto m = testing::RunCommand(env + "SLURM_CPUS_PER_TASK=2 bash " + kSource + "/scripts/slurm/merge_job.sbatch " +
                                     plan + " " + (*dir_ / "slurm/merged"));
  ASSERT_EQ(m.exit_code, 0) << m.output;
  EXPECT_EQ(Slurp(*dir_ / "slurm/merged/poses/camera_poses.txt"), expected);
  EXPECT_EQ(Report("slurm/merged")["hierarchy"]["nodes_kept"], 1);  // the task's node, not run again
}

// The merge evaluated and its map written in windows of 8 shots (evaluation.window_shots): the
// same images scored, the map whole (each voxel once: about as many as the one map) and readable,
// the trainers' cloud still there, the protocol saying so.
TEST_F(ChunkedRun, AMergeInWindowsWritesTheWholeMapOnce) {
  ASSERT_EQ(Chunked().exit_code, 0) << Chunked().output;
  testing::TempDir dir;
  const std::string plan = dir / "plan";
  fs::copy(*dir_ / "chunked/chunks", plan, fs::copy_options::recursive);
  std::ofstream(dir / "windows.yaml") << "evaluation:\n  window_shots: 8\n";
  const auto merged = testing::RunCommand(kLvba + " merge-chunks --plan " + plan + " --quiet --threads 2 --config " +
                                          dir / "windows.yaml --out " + dir / "out");
  ASSERT_EQ(merged.exit_code, 0) << merged.output;
  const nlohmann::json r = nlohmann::json::parse(Slurp(dir / "out/report.json"));
  EXPECT_EQ(r["evaluations"]["final"]["protocol"]["window_shots"], 8);
  EXPECT_EQ(r["evaluations"]["final"]["summary"]["n_images"], 20);
  EXPECT_EQ(Slurp(dir / "out/poses/camera_poses.txt"), Slurp(*dir_ / "chunked/poses/camera_poses.txt"));
  const size_t whole = ReadPly(*dir_ / "chunked/map_rgb.ply").points.size();
  const size_t windowed = ReadPly(dir / "out/map_rgb.ply").points.size();
  EXPECT_EQ(r["counts"]["map_points"].get<size_t>(), windowed);
  EXPECT_GT(windowed, 0.97 * whole);
  EXPECT_LT(windowed, 1.03 * whole);
  EXPECT_GT(ReadPly(dir / "out/sparse_pc.ply").points.size(), 0u);
  for (const auto& e : fs::directory_iterator(dir / "out")) {
    EXPECT_EQ(e.path().filename().string().find(".body"), std::string::npos) << e.path();
  }
}

// The hierarchy places the chunks by their LiDAR: one level here (three chunks), two with a
// window of two. Either is as close to the truth as the chain of overlaps; a node whose marker is
// gone runs again and only it; a damaged keyframe is named.
TEST_F(ChunkedRun, TheHierarchyPlacesEveryChunkAndResumesByNode) {
  ASSERT_EQ(Chunked().exit_code, 0) << Chunked().output;
  const nlohmann::json one = Report("chunked");
  EXPECT_EQ(one["chunk_alignment"], "hierarchical LiDAR BA");
  EXPECT_EQ(one["hierarchy"]["levels"], 1);
  EXPECT_EQ(one["hierarchy"]["nodes_run"], 1);
  for (const char* file : {"poses", "bin", "done", "log"}) {
    EXPECT_TRUE(fs::exists(*dir_ / "chunked/chunks/hierarchy/level_1_node_000." + file)) << file;
  }
  testing::TempDir dir;
  const std::string plan = dir / "plan";
  fs::copy(*dir_ / "chunked/chunks", plan, fs::copy_options::recursive);
  std::ofstream(dir / "two.yaml") << "chunks:\n  hierarchy_window: 2\n  hierarchy_top: 2\n";
  std::ofstream(dir / "chain.yaml") << "chunks:\n  hierarchy: false\n";
  const std::string merge = kLvba + " merge-chunks --plan " + plan + " --quiet --threads 2";
  const auto two = testing::RunCommand(merge + " --config " + dir / "two.yaml --out " + dir / "two");
  ASSERT_EQ(two.exit_code, 0) << two.output;
  const auto chain = testing::RunCommand(merge + " --config " + dir / "chain.yaml --out " + dir / "chain");
  ASSERT_EQ(chain.exit_code, 0) << chain.output;
  const nlohmann::json r2 = nlohmann::json::parse(Slurp(dir / "two/report.json"));
  const nlohmann::json rc = nlohmann::json::parse(Slurp(dir / "chain/report.json"));
  EXPECT_EQ(r2["hierarchy"]["levels"], 2);
  EXPECT_EQ(r2["hierarchy"]["nodes_run"], 3);  // windows [0, 2) and [2, 3), then the top
  EXPECT_EQ(rc["chunk_alignment"], "overlap chain");
  const auto camera_error = [](const nlohmann::json& r) {
    return r["evaluations"]["final"]["pose_errors"]["translation_m"]["raw"]["median"].get<double>();
  };
  EXPECT_LT(camera_error(one), 0.01);
  EXPECT_LT(camera_error(r2), 0.01);
  EXPECT_LE(camera_error(one), camera_error(rc) + 0.001);
  EXPECT_LE(camera_error(r2), camera_error(rc) + 0.001);
  for (const nlohmann::json* r : {&one, &r2}) {
    for (size_t k = 1; k < 3; ++k) EXPECT_LT((*r)["chunks"][k]["overlap_translation_m"].get<double>(), 0.01) << k;
  }

  // The top's marker gone: it alone runs again, to the same result.
  fs::remove(plan + "/hierarchy/level_2_node_000.done");
  const auto resumed = testing::RunCommand(merge + " --config " + dir / "two.yaml --out " + dir / "resumed");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  const nlohmann::json rr = nlohmann::json::parse(Slurp(dir / "resumed/report.json"));
  EXPECT_EQ(rr["hierarchy"]["nodes_run"], 1);
  EXPECT_EQ(rr["hierarchy"]["nodes_kept"], 2);
  EXPECT_EQ(Slurp(dir / "resumed/poses/lidar_poses.txt"), Slurp(dir / "two/poses/lidar_poses.txt"));

  // A keyframe cut short, read by the level above: named, nothing written.
  const std::string keyframe = plan + "/hierarchy/level_1_node_001.bin";
  fs::resize_file(keyframe, fs::file_size(keyframe) - 3);
  fs::remove(plan + "/hierarchy/level_2_node_000.done");
  const auto damaged = testing::RunCommand(merge + " --config " + dir / "two.yaml --out " + dir / "damaged");
  EXPECT_EQ(damaged.exit_code, 1) << damaged.output;
  EXPECT_NE(damaged.output.find("level_1_node_001.bin: KITTI .bin size"), std::string::npos) << damaged.output;
  EXPECT_FALSE(fs::exists(dir / "damaged"));
}

// A chunked run killed (SIGKILL, the whole process group) once its first chunk is done: the next
// run into the same OUT keeps the finished chunks and gives the uninterrupted run's result; other
// options or a changed input run every chunk again.
TEST_F(ChunkedRun, AKilledRunResumesWithItsFinishedChunks) {
  ASSERT_EQ(Chunked().exit_code, 0) << Chunked().output;
  const std::string expected = Slurp(*dir_ / "chunked/poses/camera_poses.txt");
  const std::string args = " --dataset " + Sim() + " --no-keyframes --quiet --threads 2 --chunk 10 --overlap 4 --jobs 2";
  const std::string out = *dir_ / "killed";
  // In a session of its own, whose id (the shell's pid, exec'd into lvba) names the group to kill.
  const auto started = testing::RunCommand("setsid sh -c 'echo $$ > " + out + ".pgid; exec " + kLvba + " run" + args +
                                           " --out " + out + "' > " + out + ".log 2>&1 < /dev/null &");
  ASSERT_EQ(started.exit_code, 0) << started.output;
  std::string group;
  for (int i = 0; i < 100 && group.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream(out + ".pgid") >> group;
  }
  ASSERT_FALSE(group.empty());
  bool first_done = false;
  for (int i = 0; i < 1200 && !first_done; ++i) {
    first_done = fs::exists(out + ".chunks/run_000.done");
    if (!first_done) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  testing::RunCommand("kill -9 -" + group);  // the whole group: the run and its chunk jobs
  for (int i = 0; i < 100 && testing::RunCommand("kill -0 " + group + " 2> /dev/null").exit_code == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(first_done) << Slurp(out + ".log");
  ASSERT_FALSE(fs::exists(out + "/report.json")) << "the run finished before it was killed";
  for (const char* copy : {"_options", "_inputs"}) fs::copy(out + ".chunks", out + copy + ".chunks", fs::copy_options::recursive);

  const auto resumed = testing::RunCommand(kLvba + " run" + args + " --out " + out);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_GE(Report("killed")["chunks_kept"].get<int>(), 1);
  EXPECT_EQ(Slurp(out + "/poses/camera_poses.txt"), expected);
  EXPECT_FALSE(fs::exists(out + ".chunks"));  // moved into OUT/chunks
  EXPECT_TRUE(fs::exists(out + "/chunks/run_000/report.json"));

  // Other options: nothing is kept.
  const auto other = testing::RunCommand(kLvba + " run" + args + " --no-global-points --out " + out + "_options");
  ASSERT_EQ(other.exit_code, 0) << other.output;
  EXPECT_EQ(Report("killed_options")["chunks_kept"].get<int>(), 0);
  // A changed input (one image rewritten): nothing is kept either.
  const std::string image = Sim() + "/camera/images/000003.png";
  fs::last_write_time(image, fs::last_write_time(image) + std::chrono::seconds(5));
  const auto touched = testing::RunCommand(kLvba + " run" + args + " --out " + out + "_inputs");
  ASSERT_EQ(touched.exit_code, 0) << touched.output;
  EXPECT_EQ(Report("killed_inputs")["chunks_kept"].get<int>(), 0);
  // --restart runs all again on purpose.
  fs::copy(out + "/chunks", out + "_restart.chunks", fs::copy_options::recursive);
  const auto restarted = testing::RunCommand(kLvba + " run" + args + " --restart --out " + out + "_restart");
  ASSERT_EQ(restarted.exit_code, 0) << restarted.output;
  EXPECT_EQ(Report("killed_restart")["chunks_kept"].get<int>(), 0);
}

// A chunk that broke inside (here: its first two overlap frames moved 30 cm, as a chunk whose BA
// slid would) is merged, but named: exit 3, the frames to look at, the seam in report.json. The
// good chunks of the same run stay within the limit; a raised limit accepts the chunk.
TEST_F(ChunkedRun, ABadChunkIsNamedAndTheRunIsDegraded) {
  ASSERT_EQ(Chunked().exit_code, 0) << Chunked().output;
  testing::TempDir dir;
  const std::string plan = dir / "plan";
  fs::copy(*dir_ / "chunked/chunks", plan, fs::copy_options::recursive);
  Reconstruction model = ReadModel(plan + "/run_002/sparse/0");
  for (const char* name : {"000012.png", "000013.png"}) {
    Image& image = model.GetImage(model.FindImageWithName(name)->image_id);
    Rigid3d world_from_cam = image.cam_from_world.Inverse();
    world_from_cam.translation += Eigen::Vector3d(0.3, 0, 0);
    image.cam_from_world = world_from_cam.Inverse();
  }
  fs::remove_all(plan + "/run_002/sparse/0");
  WriteModel(plan + "/run_002/sparse/0", model);

  const auto merged = testing::RunCommand(kLvba + " merge-chunks --plan " + plan + " --quiet --no-eval --out " + dir / "out");
  EXPECT_EQ(merged.exit_code, 3) << merged.output;
  EXPECT_NE(merged.output.find("lvba: degraded: chunk 2 (frames 12..19) disagrees with chunk 1 in their overlap (frames "
                               "12..15)"),
            std::string::npos)
      << merged.output;
  EXPECT_NE(merged.output.find("look at the input poses and scans of frames 12..19"), std::string::npos) << merged.output;
  const nlohmann::json r = nlohmann::json::parse(Slurp(dir / "out/report.json"));
  EXPECT_EQ(r["status"], "degraded");
  EXPECT_FALSE(r["chunks"][1]["overlap_past_limit"].get<bool>());
  EXPECT_TRUE(r["chunks"][2]["overlap_past_limit"].get<bool>());
  EXPECT_GT(r["chunks"][2]["overlap_translation_m"].get<double>(), 0.1);
  EXPECT_NE(Slurp(dir / "out/report.html").find("past the limit"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "out/sparse/0/images.bin"));  // degraded, not failed: the outputs are whole

  std::ofstream(dir / "lenient.yaml") << "chunks:\n  max_overlap_m: 0.5\n";
  const auto lenient = testing::RunCommand(kLvba + " merge-chunks --plan " + plan + " --quiet --no-eval --config " +
                                           dir / "lenient.yaml" + " --out " + dir / "lenient");
  EXPECT_EQ(lenient.exit_code, 0) << lenient.output;
}

TEST_F(ChunkedRun, AFailingChunkIsNamedAndNothingIsWritten) {
  testing::TempDir dir;
  fs::copy(Sim(), dir / "sim", fs::copy_options::recursive);
  // Scan 18 lies only in the last chunk (frames 12..19): the parent does not read scans, the
  // chunk job does and fails.
  const std::string scan = dir / "sim/lidar/scans/000018.bin";
  fs::resize_file(scan, fs::file_size(scan) - 3);
  const auto r = testing::RunCommand(kLvba + " run --dataset " + dir / "sim" +
                                     " --no-keyframes --quiet --no-eval --chunk 10 --overlap 4 --jobs 2 --out " + dir / "out");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("chunk 2 (frames 12..19) failed with exit code 1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("000018.bin: KITTI .bin size"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// The error of the relative pose from the first LiDAR frame to the last against the truth's: on a
// loop that returns to its start, how far apart the two passes are.
std::pair<double, double> RevisitError(const std::string& gt_path, const std::string& est_path) {
  const std::vector<TimedPose> gt = ReadTumFile(gt_path), est = ReadTumFile(est_path);
  EXPECT_EQ(gt.size(), est.size());
  const Rigid3d g = gt.front().world_from_sensor.Inverse() * gt.back().world_from_sensor;
  const Rigid3d e = est.front().world_from_sensor.Inverse() * est.back().world_from_sensor;
  return {TranslationDifference(g, e), RotationDifferenceDeg(g.rotation, e.rotation)};
}

// A handheld livox loop of 200 frames back to its start (2.5 m from it), in five chunks: the
// input's two passes are 20 cm / 0.64 deg apart; the chain of overlaps halves that, the hierarchy
// closes it (its top BA sees the last chunk's planes meet the first's).
TEST(ChunkedLoop, TheHierarchyClosesALoopTheChainLeavesOpen) {
  testing::TempDir dir;
  const auto sim = testing::RunCommand(kLvba + " simulate --out " + dir / "sim" + " --frames 200 --width 240 --height 180 "
                                       "--trajectory loop --lidar livox --pose-noise 0.05,0.5 --lidar-drift 0.01,0.05 --seed 2");
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const auto run = testing::RunCommand(kLvba + " run --dataset " + dir / "sim" + " --no-keyframes --quiet --threads 2 "
                                       "--chunk 50 --overlap 10 --jobs 2 --out " + dir / "hier");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ofstream(dir / "chain.yaml") << "chunks:\n  hierarchy: false\n";
  const auto chain = testing::RunCommand(kLvba + " merge-chunks --plan " + dir / "hier/chunks" + " --quiet --no-eval --config " +
                                         dir / "chain.yaml --out " + dir / "chain");
  ASSERT_EQ(chain.exit_code, 0) << chain.output;
  const std::string gt = dir / "sim/gt/lidar_poses.txt";
  const auto [input_m, input_deg] = RevisitError(gt, dir / "sim/lidar/poses.txt");
  const auto [chain_m, chain_deg] = RevisitError(gt, dir / "chain/poses/lidar_poses.txt");
  const auto [hier_m, hier_deg] = RevisitError(gt, dir / "hier/poses/lidar_poses.txt");
  EXPECT_GT(input_m, 0.1);  // an open loop to close
  EXPECT_LT(hier_m, 0.02);  // the two passes agree within 2 cm
  EXPECT_LT(hier_deg, 0.08);
  EXPECT_LT(hier_m, 0.5 * chain_m) << "chain " << chain_m << " m / " << chain_deg << " deg";
  EXPECT_LT(hier_deg, chain_deg);
}

}  // namespace
}  // namespace lvba
