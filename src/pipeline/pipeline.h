#pragma once
// `lvba run`: LiDAR BA -> camera pose update (eq. 1) -> visual BA (coarse to fine) -> outputs
// (run_outputs.h) -> colorize-and-render evaluation of the input, after-LiDAR-BA and final poses
// -> report.json, report.html (+ report_files/) and lvba.log. Everything is built in a temporary
// sibling of the output folder and swapped in at the end, so a failed run leaves an earlier good
// output untouched.

#include <optional>
#include <string>
#include <vector>

#include "dataset/dataset.h"
#include "dataset/frame_cache.h"
#include "evaluation/evaluator.h"
#include "pipeline/run_options.h"
#include "pipeline/run_outputs.h"
#include "pipeline/run_steps.h"
#include "visual/visual_ba.h"

namespace lvba {

struct RunResult {
  // The three evaluations (absent when evaluation is off, or the stage was skipped).
  std::optional<EvaluationResult> initial, after_lidar_ba, final;
  // The patch BA's poses before the map alignment moved them (when it ran): each stage's part.
  std::optional<EvaluationResult> before_map_alignment;
  std::vector<Rigid3d> world_from_cam, world_from_lidar;  // final
  std::vector<double> exposures;
  std::optional<MapAlignmentResult> alignment;  // when it ran
  ExportCounts counts;
  size_t plane_voxels = 0, plane_points = 0, local_points = 0, global_points = 0, residual_blocks = 0;
  double plane_point_fraction = 0;
  int lidar_lm_iterations = 0, visual_lm_iterations = 0;
  // The visual BA's measured photometric sigma at full resolution and its parts (photometric_noise.h).
  double photometric_sigma = 0, photometric_spread = 0, photometric_redundancy = 0;
  std::vector<uint32_t> flagged_frames;
  // LiDAR BA guards: false when it kept the input poses; scans held at their input pose.
  bool lidar_ba_optimised = false;
  std::vector<int> lidar_fixed_scans;
  // The visual BA's shared prior correction D (cam_from_cam'); lidar_from_cam' = lidar_from_cam * D^-1.
  Rigid3d extrinsic_correction, refined_lidar_from_cam;
  // D as solved, its covariance and how much of it was kept, when D was estimated; and the final
  // evaluation with D taken out of every camera (world_from_cam * D), to show what D is worth to
  // the map.
  std::optional<CorrectionEvidence> extrinsic_correction_evidence;
  std::optional<EvaluationResult> final_without_correction;
  // A rigid rig's other cameras (visual.rig_rigid): each one's rig correction E relative to the
  // first camera through their calibration (visual_ba.h) and the lidar_from_cam it refines to.
  struct RigCorrection {
    std::string camera;
    Rigid3d correction, refined_lidar_from_cam;
    std::optional<CorrectionEvidence> evidence;  // the patch BA's last solve
  };
  std::vector<RigCorrection> rig_corrections;
  // A chunked run or merge: each later chunk's disagreement with the one before in their overlap
  // (after the alignment), plotted along the drive in report.html, and the limits it was held to.
  struct ChunkOverlap {
    size_t first_frame = 0;
    double translation_m = 0, rotation_deg = 0;
  };
  std::vector<ChunkOverlap> chunk_overlaps;
  ChunkOverlapLimits chunk_overlap_limits;
  std::vector<StageTiming> timings;
  double peak_rss_mib = 0;
  FrameCache::Stats frame_reads;  // files read from disk, reads the cache saved, what it held at the end
  std::vector<std::string> warnings;
  // Stages that found nothing to optimise (no planes, no texture) and kept their input poses. The
  // outputs are complete but not refined: `lvba run` exits with kExitDegraded.
  std::vector<std::string> degraded;
};

// `lvba run`'s exit code when the run completed but `RunResult::degraded` is not empty.
constexpr int kExitDegraded = 3;

// `inputs` is a free-form description (dataset path, format, config) copied into report.json.
// `overwrite` (--overwrite) lets out_dir replace a folder lvba did not write; it may never replace
// what the dataset reads (util/output_folder.h).
RunResult RunPipeline(const Dataset& dataset, const RunOptions& options, const std::string& out_dir,
                      const std::string& inputs_json = "{}", bool overwrite = false);

}  // namespace lvba
