#pragma once
// One gauge for a chunked recording: a hierarchical LiDAR BA over its chunks (after hku-mars/HBA).
//
// Level 0 are the chunks' own LiDAR BAs (their runs). Each chunk becomes a few keyframes: its
// frames in pieces of about `keyframe_frames`, each piece's scans at the chunk's adjusted poses in
// the piece's first LiDAR frame, downsampled. A node of level
// l >= 1 is one LiDAR BA (lidar/lidar_ba.h, the same planes and cost as a chunk's) over a window
// of consecutive keyframes of level l-1, its first keyframe held; once adjusted, the window is a
// keyframe of level l (its members' clouds in its first member's frame). A level of at most
// `max_top` keyframes is solved as one node, the top, whose first keyframe (chunk 0's first
// frame) is the recording's gauge. Then every chunk is re-anchored from the top down: a node's
// correction (its adjusted pose times its initial pose's inverse) moves its members, down to the
// keyframes, each piece moved rigidly, so the relative poses inside a piece are its chunk's BA's.
//
// Initial keyframe poses: the chunks chained through the LiDAR frames they share (the same
// alignment as the merge's chain, chunk_merge.h), so a node whose BA a guard holds leaves the chain
// as it was. Keyframes of neighbouring chunks share their overlap's scans, and a scan sees tens of
// metres, so windows tie through their planes, not only through the overlap frames; a drive that
// returns to a place ties the two passes where their keyframes meet in one node (the top, at the
// latest).
//
// Each node is a job (`lvba hierarchy-node`), run level by level through the same runners as the
// chunks. Its files, in DIR/hierarchy/ beside the chunk runs:
//   level_L_node_NNN.poses  TUM, "time" = member index: each member's adjusted world pose
//   level_L_node_NNN.bin    the node's keyframe cloud (KITTI .bin layout) in its first member's frame
//   level_L_node_NNN.done   the key of its inputs, written last: a node whose key matches is kept

#include <string>
#include <utility>
#include <vector>

#include "dataset/dataset.h"
#include "geometry/rigid3.h"
#include "pipeline/chunk_merge.h"
#include "pipeline/chunk_plan.h"
#include "pipeline/lidar_stage.h"

namespace lvba {

struct HierarchyOptions {
  bool enabled = true;   // false: chunks are tied by the overlap chain alone
  int window = 10;       // keyframes per node below the top (HBA's window)
  int max_top = 20;      // a level of at most this many keyframes is one node, the top
  // The keyframe clouds' voxel-grid cell (m). A keyframe holds a chunk's whole stretch of street,
  // so it is coarser than a scan's (lidar.downsample) to keep a node's BA within memory; planes
  // of a metre still hold 25 points at 0.2 m.
  double keyframe_cell = 0.2;
  // The bottom keyframes: each chunk in pieces of about this many camera frames (at least one
  // piece a chunk), each with the chunk's LiDAR frames of its time, each moved rigidly. One piece
  // per chunk of 100 is the default: on the 1,000-frame drive pieces of 25 left the seams as
  // they were (2-5.5 cm) and the cameras further from the truth (3.1 cm against 2.1).
  int keyframe_frames = 100;
  std::string Check() const;
};

// levels[l - 1][i] = [first, last): the members (nodes of level l - 1; level 0 = the keyframes,
// the chunks' pieces) of node i of level l. Empty for a single keyframe; the last level has one node, the top. A window
// shorter than half of `window` at a level's end is folded into the one before.
using HierarchyLevels = std::vector<std::vector<std::pair<size_t, size_t>>>;
HierarchyLevels PlanHierarchy(size_t keyframes, const HierarchyOptions& options);
// The bottom keyframes of a plan: its chunks' pieces, known from the plan alone (for a Slurm
// submission before any chunk ran).
size_t HierarchyKeyframes(const ChunkPlan& plan, const HierarchyOptions& options);

// What a node job reads: the recording as planned, its chunk runs, and the options.
struct HierarchyInputs {
  const Dataset* dataset = nullptr;
  const ChunkPlan* plan = nullptr;
  std::vector<std::string> run_dirs;  // per chunk: its `lvba run` output
  std::string dir;                    // the hierarchy's files (DIR/hierarchy)
  LidarStageOptions lidar;            // scan filtering and the BA of every node
  HierarchyOptions hierarchy;
  std::string options_text;           // every option of the run, in the key (a changed one reruns)
};

std::string HierarchyDir(const std::string& plan_dir);
// The key of node `node` of level `level`: its inputs' files (the members' poses and keys, the
// chunk runs' LiDAR poses up to its last chunk: the chain), the options, the executable.
std::string HierarchyNodeKey(const HierarchyInputs& in, size_t level, size_t node);
bool HierarchyNodeIsDone(const HierarchyInputs& in, size_t level, size_t node);

// Runs node `node` of level `level` (its members' files must exist) and writes its files, the
// .done marker last. Throws FormatError / IoError naming a missing or damaged input.
void RunHierarchyNode(const HierarchyInputs& in, size_t level, size_t node);

// Per chunk, the correction of each of its keyframes (pieces), by time: merged pose = the piece's
// correction * the chunk's own pose. Reads every node's .poses (all must be done).
std::vector<ChunkPlacement> ChunkPlacements(const HierarchyInputs& in);

}  // namespace lvba
