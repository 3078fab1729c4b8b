#pragma once
// OUT/report.html: the run for a human, readable offline (no scripts, no network): the before/after
// table, PSNR per frame of each evaluation, the exposure curve (SVG inline), rendered-vs-raw
// panels of a few frames before and after (PNG files beside it, in report_files/), counts,
// timings and warnings.

#include <string>
#include <vector>

#include "pipeline/pipeline.h"

namespace lvba {

// `panels`: image names whose report_files/{initial,final}/<stem>_compare.png exist.
void WriteHtmlReport(const std::string& path, const RunResult& result, const std::string& title,
                     const std::vector<std::string>& panels);

}  // namespace lvba
