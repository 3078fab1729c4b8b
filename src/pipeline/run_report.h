#pragma once
// report.json of `lvba run`. Stable keys that scripts read:
//   "metrics": {"initial": S, "after_lidar_ba": S, "final": S}   S = the `lvba eval` summary
//   "counts": {...}, "timings_s": {stage: seconds}, "peak_rss_mib", "warnings": [...]
// plus "pose_errors" / "exposure_errors" per evaluation when the dataset has ground truth.

#include <string>

#include "pipeline/pipeline.h"

namespace lvba {

std::string RunReportJson(const RunResult& result, const RunOptions& options, const std::string& inputs_json);

}  // namespace lvba
