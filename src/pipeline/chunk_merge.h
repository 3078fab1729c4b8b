#pragma once
// Merging the runs of a chunk plan (chunk_plan.h) into one result for the whole recording.
//
// Rules (docs/long_recordings.md):
//   - Gauge: chunk 0 stays in the input world frame (its LiDAR BA holds its first scan). Every
//     later chunk is moved onto the merged result by one rigid transform: by default the
//     hierarchical LiDAR BA's correction (chunk_hierarchy.h), else (chunks.hierarchy: false) the
//     chain: the average over the overlap frames of merged_world_from_cam *
//     (chunk_world_from_cam)^-1, chunk k tied to chunk k-1 only.
//   - Cameras: placed by the hierarchy, every chunk's cameras are put on the recording's one
//     extrinsic correction (chunk_extrinsic.h) before anything else.
//   - Ownership: a frame's pose (and exposure) comes from the chunk that owns it (FrameOwners: the
//     first half of an overlap belongs to the earlier chunk). A LiDAR frame belongs to the owner of
//     the camera frame nearest in time.
//   - Exposures: each chunk fixes its own first frame at 1; chunk k is rescaled by the median over
//     the overlap of merged_eps / chunk_eps, so the sequence has one scale with frame 0 at 1.
//   - Scene points: those whose reference frame a chunk owns, moved by its transform; every
//     observation is re-projected with the merged pose of its frame.
// The disagreement that is left in the overlaps (after alignment) is reported per chunk; a chunk
// past ChunkOverlapLimits is named and the run is degraded (exit 3), its outputs still written.

#include <optional>
#include <string>
#include <vector>

#include "dataset/dataset.h"
#include "geometry/rigid3.h"
#include "pipeline/chunk_extrinsic.h"
#include "pipeline/chunk_plan.h"
#include "scene/reconstruction.h"

namespace lvba {

// How one chunk is moved onto the merged result: rigid pieces by time, piece s from
// start_times[s] on (start_times[0] is ignored: the first piece also covers what comes before).
// The chain gives one piece; the hierarchy one per keyframe of the chunk (chunk_hierarchy.h).
struct ChunkPlacement {
  std::vector<double> start_times = {0.0};
  std::vector<Rigid3d> merged_from_chunk = {Rigid3d()};
  const Rigid3d& At(double time) const;
};

struct ChunkMergeInfo {
  ChunkPlacement placement;         // the alignment applied
  Rigid3d merged_from_chunk;        // its first piece (report.json)
  double exposure_scale = 1;        // applied to the chunk's exposures
  double overlap_translation_m = 0;  // median camera-centre disagreement in the overlap, after alignment
  double overlap_rotation_deg = 0;
  size_t points3D = 0;               // scene points taken from this chunk
};

// How far two neighbouring chunks may still disagree in their overlap frames (median over the
// overlap) before the later one counts as bad. Placed by the hierarchy, agreeing chunks measured
// 5-55 mm / 0.08-0.13 deg on the simulated 1,000-frame drive (the cameras of two independent
// placements: the visual stages' ends of chunk); broken ones 13.6 cm / 0.26 deg and more (a chunk
// whose scans slid, bench/long_chunks.sh on the old simulator).
struct ChunkOverlapLimits {
  double max_translation_m = 0.08;
  double max_rotation_deg = 0.25;
  // NaN (a chunk whose poses are not finite) is past any limit.
  bool Within(double translation_m, double rotation_deg) const {
    return translation_m <= max_translation_m && rotation_deg <= max_rotation_deg;
  }
  std::string Check() const;
};

struct MergedChunks {
  std::vector<Rigid3d> world_from_cam;    // per camera frame of the dataset
  std::vector<Rigid3d> world_from_lidar;  // per LiDAR frame of the dataset
  std::vector<double> exposures;
  Reconstruction scene;                   // image id = camera frame index (as RunProducts::scene)
  std::vector<ChunkMergeInfo> chunks;
  std::optional<RecordingExtrinsic> extrinsic;  // placed by the hierarchy: the one D (chunk_extrinsic.h)
};

// `dataset`: the whole recording as planned (its camera frames are the plan's, in order);
// `run_dirs[k]`: the `lvba run` output of chunk k (sparse/0, poses/lidar_poses.txt).
// `placements`, when given (one per chunk, chunk_hierarchy.h), place the chunks instead of the
// overlap chain; the overlaps' disagreement is then that of two independent placements, the check
// of the hierarchy.
MergedChunks MergeChunks(const Dataset& dataset, const ChunkPlan& plan, const std::vector<std::string>& run_dirs,
                         const std::vector<ChunkPlacement>& placements = {});

// The rigid transform A with A * chunk[i] ~ merged[i] over pairs of poses (world_from_sensor):
// rotations averaged as quaternions, then the translation that best matches the centres.
Rigid3d AverageAlignment(const std::vector<Rigid3d>& merged, const std::vector<Rigid3d>& chunk);

// One sentence per chunk whose overlap with the chunk before it is past `limits`: the chunk, its
// frames, the disagreement and the frames to look at (the overlap and the chunk's own).
std::vector<std::string> ChunksPastOverlapLimits(const ChunkPlan& plan, const MergedChunks& merged,
                                                 const ChunkOverlapLimits& limits);

}  // namespace lvba
