#include "pipeline/run_steps.h"

#include <cstdio>

#include "util/peak_memory.h"

namespace lvba {

StageClock::StageClock(std::string stage, std::vector<StageTiming>* timings, RunLog* log)
    : stage_(std::move(stage)), timings_(timings), log_(log), start_(std::chrono::steady_clock::now()) {
  log_->Info(stage_ + ": start");
}

StageClock::~StageClock() {
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  timings_->push_back({stage_, s, PeakResidentMiB()});
  char line[160];
  std::snprintf(line, sizeof(line), "%s: done in %.1f s (peak memory %.0f MiB)", stage_.c_str(), s, PeakResidentMiB());
  log_->Info(line);
}

EvaluationResult EvaluatePoses(const Dataset& d, const std::vector<Rigid3d>& world_from_lidar,
                               const std::vector<Rigid3d>& world_from_cam, const std::vector<double>& exposures,
                               const EvaluationOptions& options, const std::string& label, RunLog* log) {
  EvaluationInput input = InputFromDataset(d);
  for (size_t i = 0; i < d.camera_frames.size(); ++i) {
    input.evaluated[i] = d.camera_frames[i].shot % static_cast<uint32_t>(options.every_nth_shot) == 0;
  }
  input.world_from_lidar = world_from_lidar;
  input.world_from_cam = world_from_cam;
  input.exposures = exposures;
  EvaluationOptions o = options;
  o.render.voxel_size = o.map.voxel_size;
  EvaluationResult r = Evaluate(input, o);
  char line[200];
  std::snprintf(line, sizeof(line), "eval %s: PSNR %.3f dB, SSIM %.4f, coverage %.3f over %zu images", label.c_str(),
                r.psnr, r.ssim, r.coverage, r.images.size());
  log->Info(line);
  return r;
}

}  // namespace lvba
