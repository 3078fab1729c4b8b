#include "pipeline/run_options.h"

namespace lvba {

std::string RunOptions::Check() const {
  if (frame_cache_mib < 0) return "input.frame_cache_mib must be >= 0";
  std::string problem = lidar.Check();
  if (!problem.empty()) return "lidar: " + problem;
  problem = visual.Check();
  if (!problem.empty()) return "visual: " + problem;
  problem = alignment.Check();
  if (!problem.empty()) return problem;
  problem = evaluation.Check();
  if (!problem.empty()) return "evaluation: " + problem;
  problem = chunk_overlap.Check();
  if (!problem.empty()) return problem;
  problem = hierarchy.Check();
  if (!problem.empty()) return problem;
  return trainer.Check();
}

}  // namespace lvba
