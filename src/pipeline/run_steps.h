#pragma once
// Steps shared by the single run (pipeline.h) and the chunked run (chunked_run.h): timing a stage
// into the report, and the colorize-and-render evaluation of a set of poses.

#include <chrono>
#include <string>
#include <vector>

#include "dataset/dataset.h"
#include "evaluation/evaluator.h"
#include "util/run_log.h"

namespace lvba {

struct StageTiming {
  std::string stage;
  double seconds = 0;
  double peak_rss_mib = 0;  // of the process at the stage's end
};

// Logs "STAGE: start" now and, when it goes out of scope, the time and peak memory; appends them
// to `timings`.
class StageClock {
 public:
  StageClock(std::string stage, std::vector<StageTiming>* timings, RunLog* log);
  ~StageClock();
  StageClock(const StageClock&) = delete;
  StageClock& operator=(const StageClock&) = delete;

 private:
  std::string stage_;
  std::vector<StageTiming>* timings_;
  RunLog* log_;
  std::chrono::steady_clock::time_point start_;
};

// Evaluates the dataset's images against the map coloured with these poses and exposures; logs
// one line under `label`.
EvaluationResult EvaluatePoses(const Dataset& d, const std::vector<Rigid3d>& world_from_lidar,
                               const std::vector<Rigid3d>& world_from_cam, const std::vector<double>& exposures,
                               const EvaluationOptions& options, const std::string& label, RunLog* log);

}  // namespace lvba
