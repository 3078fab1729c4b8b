#pragma once
// Everything `lvba run` can be told, in one struct: the options of each stage with their defaults.
// A YAML config (run_config.h) overrides any of them by key; the CLI switches override the config.

#include <string>

#include "evaluation/evaluator.h"
#include "pipeline/chunk_hierarchy.h"
#include "pipeline/chunk_merge.h"
#include "pipeline/lidar_stage.h"
#include "pipeline/trainer_outputs.h"
#include "visual/map_alignment.h"
#include "visual/visual_ba_options.h"

namespace lvba {

struct RunOptions {
  LidarStageOptions lidar;
  VisualBAOptions visual;
  MapAlignmentOptions alignment;  // after the visual BA (skipped with it)
  EvaluationOptions evaluation;
  ChunkOverlapLimits chunk_overlap;  // a chunked run or merge: past it a chunk is bad (exit 3)
  HierarchyOptions hierarchy;        // a chunked run or merge: one gauge over the chunks
  bool skip_visual_ba = false;  // LiDAR BA and eq. (1) only
  bool evaluate = true;         // colorize-and-render PSNR/SSIM before and after each stage
  bool write_pcd = false;       // also map_rgb.pcd beside map_rgb.ply
  bool colour_points3D = true;  // points3D RGB from the images (run_outputs.h)
  TrainerOutputOptions trainer;  // images/, depths/, transforms.json, sparse_pc.ply
  // Decoded images and scans kept for the stages that read them again (dataset/frame_cache.h):
  // 159 MiB for the KITTI sample's 51 frames; past the budget files are read each time.
  int frame_cache_mib = 512;
  std::string Check() const;
};

}  // namespace lvba
