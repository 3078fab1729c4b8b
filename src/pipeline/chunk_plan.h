#pragma once
// Splitting a long recording into overlapping chunks.
// A chunk is a run of consecutive camera frames (after keyframe selection) of the whole dataset;
// consecutive chunks share `overlap` frames, which the merge (chunk_merge.h) uses to tie them
// together. Each chunk is an independent job with files in and files out: its image list
// (`chunk_NNN.images`, for `lvba run --images`) next to plan.json.
//
//   frames 0..K-1, chunk N, overlap M: chunk k covers [k (N - M), k (N - M) + N), clipped at K;
//   a last chunk shorter than M + (N - M) / 2 is folded into the one before, so that no chunk is
//   mostly overlap. A rig of several cameras counts shots instead of frames: a chunk holds every
//   image of its shots, so no shot is split.

#include <cstdint>
#include <string>
#include <vector>

#include "dataset/dataset.h"

namespace lvba {

struct ChunkPlanOptions {
  // Shots per chunk and shared by consecutive chunks: camera frames with one camera; a rig's
  // chunks hold whole shots (all its cameras' images of them).
  int chunk_frames = 100;
  int overlap_frames = 10;
  std::string Check() const;
};

struct Chunk {
  size_t first = 0, last = 0;       // camera frame indices of the whole dataset, [first, last)
  std::vector<std::string> images;  // their names
};

struct ChunkPlan {
  std::string dataset, format;  // as given to the planner (for the chunk jobs and the merge)
  int overlap_frames = 0;
  std::vector<Chunk> chunks;
};

ChunkPlan PlanChunks(const Dataset& dataset, const ChunkPlanOptions& options);

// DIR/plan.json, DIR/chunk_NNN.images and DIR/all.images (every planned frame once), atomically.
void WriteChunkPlan(const std::string& dir, const ChunkPlan& plan);
ChunkPlan ReadChunkPlan(const std::string& dir);
std::string ChunkImagesPath(const std::string& dir, size_t chunk);
// Where chunk k's run output goes by convention: DIR/run_NNN.
std::string ChunkRunDir(const std::string& dir, size_t chunk);

// The frame owned by each chunk in the merge: in an overlap, the first half belongs to the
// earlier chunk and the second half to the later one, so that every frame's pose comes from the
// chunk where it has neighbours on both sides; a rig's shot (`shots`: per camera frame, empty for
// one camera) has one owner. Result: chunk index per camera frame.
std::vector<size_t> FrameOwners(const ChunkPlan& plan, const std::vector<uint32_t>& shots = {});

}  // namespace lvba
