#pragma once
// `lvba run --chunk N --overlap M --jobs J`: a long recording as overlapping chunks (chunk_plan.h),
// each an ordinary `lvba run` child process on the original dataset (`--images` list), at most J
// at a time, then one merge (chunk_merge.h) into the usual outputs for the whole recording.
// Memory is bounded by the chunk size: a child holds one chunk; the parent holds poses, the
// merged scene points and, for the outputs and the evaluation, the voxel map.
//
// OUT/chunks/ keeps the plan, each chunk's complete run output (run_NNN/) and log (run_NNN.log).
// While the run is under way they live in OUT.chunks/ beside OUT, each finished chunk marked by
// run_NNN.done (written last: the chunk's key, a hash of the dataset's listing, the chunk's frames
// and every option its run gets). A run that is killed leaves them there, and the next
// `lvba run --chunk` into the same OUT keeps every chunk whose marker matches its key and runs
// only the rest; once the merged OUT is committed, OUT.chunks/ moves into OUT/chunks/.
// Between the chunks and the merge, the hierarchical LiDAR BA (chunk_hierarchy.h) puts every
// chunk in one gauge: its nodes run level by level as `lvba hierarchy-node` jobs, J at a time,
// in OUT.chunks/hierarchy/, each kept on a resume when its inputs are unchanged.
// The same steps run on other engines: `lvba chunk-plan`, one `lvba run --images` per chunk, one
// `lvba hierarchy-node` per node and level (GNU parallel, a Slurm array per step:
// scripts/chunks_parallel.sh, scripts/slurm/), `lvba merge-chunks` (which runs any node not yet run).

#include <string>
#include <vector>

#include "dataset/dataset.h"
#include "pipeline/chunk_hierarchy.h"
#include "pipeline/chunk_plan.h"
#include "pipeline/pipeline.h"

namespace lvba {

struct ChunkedRunOptions {
  ChunkPlanOptions plan;
  int jobs = 1;  // chunk processes at a time
  // Extra `lvba run` arguments for every chunk (config, ablation switches, --initial-poses ...).
  std::vector<std::string> child_args;
  int threads_per_job = 1;
  // Run every chunk again even when OUT.chunks/ (beside OUT) holds its complete output from a
  // killed run of the same dataset and options (--restart).
  bool restart = false;
  std::string Check() const;
};

// `overwrite` (--overwrite) lets out_dir replace a folder lvba did not write; it may never replace
// what the dataset reads (util/output_folder.h).
RunResult RunChunkedPipeline(const Dataset& dataset, const RunOptions& options, const ChunkedRunOptions& chunked,
                             const std::string& out_dir, const std::string& inputs_json = "{}", bool overwrite = false);

// The merge step alone (`lvba merge-chunks`): `plan_dir` holds plan.json, `run_dirs[k]` chunk k's
// run output. Writes the outputs of a run into `out_dir` (atomically); it may never replace the plan
// or a run folder.
RunResult MergeChunkRuns(const Dataset& dataset, const RunOptions& options, const std::string& plan_dir,
                         const std::vector<std::string>& run_dirs, const std::string& out_dir,
                         const std::string& inputs_json = "{}", bool overwrite = false);

// The inputs of the hierarchy's node jobs (chunk_hierarchy.h) of a plan in `plan_dir`, the same
// in the parent and in each `lvba hierarchy-node` job.
HierarchyInputs HierarchyInputsOf(const Dataset& dataset, const ChunkPlan& plan, const std::string& plan_dir,
                                  const std::vector<std::string>& run_dirs, const RunOptions& options);

// Adds chunk `chunk`'s counts, degraded reasons and warnings (its run_dir/report.json) to `result`.
// A missing report adds nothing; one that is not JSON, or has a field of the wrong type, throws
// FormatError naming it.
void AddChunkReport(const std::string& run_dir, size_t chunk, RunResult* result);

}  // namespace lvba
