#include "pipeline/run_html_report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "util/atomic_file.h"

namespace lvba {

namespace {

std::string Escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

std::string Number(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

// One SVG line chart: a polyline per series over its index (`x_label`: what the index counts).
std::string LineChart(const std::string& y_label, const std::vector<std::pair<std::string, std::vector<double>>>& series,
                      const std::string& x_label = "frame") {
  const double w = 760, h = 240, m = 45;
  double lo = 1e300, hi = -1e300;
  size_t n = 0;
  for (const auto& [name, v] : series) {
    n = std::max(n, v.size());
    for (double x : v) {
      if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
    }
  }
  if (!(lo <= hi)) lo = 0, hi = 1;
  const double pad = std::max(1e-3, 0.05 * (hi - lo));
  lo -= pad, hi += pad;
  const char* colours[] = {"#888888", "#1f77b4", "#2ca02c", "#d62728"};
  std::ostringstream s;
  s << "<svg width=\"" << w << "\" height=\"" << h << "\" font-family=\"sans-serif\" "
    << "font-size=\"11\"><rect width=\"100%\" height=\"100%\" fill=\"white\"/>"
    << "<line x1=\"" << m << "\" y1=\"" << h - m << "\" x2=\"" << w - 10 << "\" y2=\"" << h - m << "\" stroke=\"black\"/>"
    << "<line x1=\"" << m << "\" y1=\"10\" x2=\"" << m << "\" y2=\"" << h - m << "\" stroke=\"black\"/>"
    << "<text x=\"5\" y=\"20\">" << Number(hi, 2) << "</text><text x=\"5\" y=\"" << h - m << "\">" << Number(lo, 2)
    << "</text><text x=\"" << w / 2 << "\" y=\"" << h - 12 << "\" text-anchor=\"middle\">" << Escape(x_label) << " (" << n
    << ")</text><text x=\"" << m + 5 << "\" y=\"22\">" << Escape(y_label) << "</text>";
  for (size_t k = 0; k < series.size(); ++k) {
    const std::vector<double>& v = series[k].second;
    if (v.empty()) continue;  // a stage that did not run
    s << "<polyline fill=\"none\" stroke-width=\"1.5\" stroke=\"" << colours[k % 4] << "\" points=\"";
    for (size_t i = 0; i < v.size(); ++i) {
      if (!std::isfinite(v[i])) continue;
      const double x = m + (w - m - 10) * (n > 1 ? double(i) / (n - 1) : 0.5);
      const double y = (h - m) - (h - m - 10) * (v[i] - lo) / (hi - lo);
      s << x << "," << y << " ";
    }
    s << "\"/><text x=\"" << w - 150 << "\" y=\"" << 20 + 14 * k << "\" fill=\"" << colours[k % 4] << "\">"
      << Escape(series[k].first) << "</text>";
  }
  s << "</svg>";
  return s.str();
}

std::vector<double> PsnrPerImage(const std::optional<EvaluationResult>& r) {
  std::vector<double> v;
  if (r) {
    for (const ImageEvaluation& e : r->images) v.push_back(e.psnr);
  }
  return v;
}

// A chunked run's overlaps along the drive: a chunk past the limit is where the merged map has a
// seam. Empty for a run without chunks.
std::string ChunkOverlapSection(const RunResult& r) {
  if (r.chunk_overlaps.empty()) return "";
  std::ostringstream s;
  std::vector<double> mm, limit;
  s << "<h2>Chunk overlaps</h2><p>Each chunk's disagreement with the chunk before it in their shared frames, after "
       "the alignment (median). Past the limit the run is degraded.</p>\n"
    << "<table><tr><th>chunk</th><th>first frame</th><th>translation (mm)</th><th>rotation (deg)</th><th></th></tr>\n";
  for (size_t k = 0; k < r.chunk_overlaps.size(); ++k) {
    const RunResult::ChunkOverlap& o = r.chunk_overlaps[k];
    mm.push_back(1000 * o.translation_m);
    limit.push_back(1000 * r.chunk_overlap_limits.max_translation_m);
    s << "<tr><td>" << k + 1 << "</td><td>" << o.first_frame << "</td><td>" << Number(1000 * o.translation_m, 2)
      << "</td><td>" << Number(o.rotation_deg, 4) << "</td><td>"
      << (r.chunk_overlap_limits.Within(o.translation_m, o.rotation_deg) ? "" : "past the limit") << "</td></tr>\n";
  }
  s << "</table>\n" << LineChart("overlap disagreement (mm)", {{"limit", limit}, {"chunks", mm}}, "chunk") << "\n";
  return s.str();
}

}  // namespace

void WriteHtmlReport(const std::string& path, const RunResult& r, const std::string& title,
                     const std::vector<std::string>& panels) {
  std::ostringstream s;
  s << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>lvba: " << Escape(title) << "</title>"
    << "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}"
       "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:4px 10px;text-align:right}"
       "th:first-child,td:first-child{text-align:left}img{width:100%;image-rendering:pixelated}"
       "h2{margin-top:1.6em}</style></head><body>\n"
    << "<h1>lvba run</h1><p>" << Escape(title) << "</p>\n";
  const std::optional<EvaluationResult>* evals[] = {&r.initial, &r.after_lidar_ba, &r.before_map_alignment, &r.final};
  auto row = [&](const std::string& label, auto value) {
    s << "<tr><td>" << label << "</td>";
    for (const auto* e : evals) s << "<td>" << (*e ? value(**e) : std::string("-")) << "</td>";
    s << "</tr>\n";
  };
  s << "<h2>Before and after</h2><table><tr><th></th><th>input</th><th>after LiDAR BA</th><th>after patch BA</th>"
       "<th>final</th></tr>\n";
  row("PSNR (dB)", [](const EvaluationResult& e) { return Number(e.psnr, 2); });
  row("SSIM", [](const EvaluationResult& e) { return Number(e.ssim, 4); });
  row("coverage", [](const EvaluationResult& e) { return Number(e.coverage, 3); });
  row("images", [](const EvaluationResult& e) { return std::to_string(e.images.size()); });
  for (size_t c = 0; r.final && c < r.final->cameras.size(); ++c) {
    row("PSNR (dB), camera " + Escape(r.final->cameras[c].name), [c](const EvaluationResult& e) {
      return c < e.cameras.size() ? Number(e.cameras[c].psnr, 2) : std::string("-");
    });
  }
  if (r.final && r.final->pose_errors) {
    row("camera error raw, median (cm)", [](const EvaluationResult& e) {
      return e.pose_errors ? Number(100 * e.pose_errors->translation_raw.median, 2) : std::string("-");
    });
    row("camera error aligned, median (cm)", [](const EvaluationResult& e) {
      return e.pose_errors ? Number(100 * e.pose_errors->translation_aligned.median, 2) : std::string("-");
    });
    row("camera error, median (deg)", [](const EvaluationResult& e) {
      return e.pose_errors ? Number(e.pose_errors->rotation_raw_deg.median, 3) : std::string("-");
    });
  }
  if (r.final && r.final->exposure_errors) {
    row("exposure error, median (%)", [](const EvaluationResult& e) {
      return e.exposure_errors ? Number(100 * e.exposure_errors->median, 2) : std::string("-");
    });
  }
  s << "</table>\n<h2>PSNR per frame</h2>\n"
    << LineChart("PSNR (dB)", {{"input", PsnrPerImage(r.initial)},
                               {"after LiDAR BA", PsnrPerImage(r.after_lidar_ba)},
                               {"after patch BA", PsnrPerImage(r.before_map_alignment)},
                               {"final", PsnrPerImage(r.final)}})
    << "\n<h2>Relative exposure time</h2>\n"
    << LineChart("eps (first frame 1)", {{"estimated", r.exposures}}) << "\n";
  s << ChunkOverlapSection(r);
  if (!panels.empty()) {
    s << "<h2>Rendered map | raw image | error x4</h2><p>Magenta: no map point. Top of each pair: input poses; "
         "bottom: final poses and exposures.</p>\n";
    for (const std::string& name : panels) {
      const std::string stem = std::filesystem::path(name).stem().string();
      s << "<h3>" << Escape(name) << "</h3><img src=\"report_files/initial/" << stem << "_compare.png\" alt=\"input\">"
        << "<img src=\"report_files/final/" << stem << "_compare.png\" alt=\"final\">\n";
    }
  }
  s << "<h2>Counts</h2><table>"
    << "<tr><td>plane voxels / plane points</td><td>" << r.plane_voxels << " / " << r.plane_points << "</td></tr>"
    << "<tr><td>scene points (global)</td><td>" << r.local_points << " (" << r.global_points << ")</td></tr>"
    << "<tr><td>photometric residual blocks</td><td>" << r.residual_blocks << "</td></tr>"
    << "<tr><td>points3D / observations</td><td>" << r.counts.points3D << " / " << r.counts.observations << "</td></tr>"
    << "<tr><td>frames kept at their input pose</td><td>" << r.flagged_frames.size() << "</td></tr>"
    << "<tr><td>peak memory (MiB)</td><td>" << Number(r.peak_rss_mib, 0) << "</td></tr></table>\n"
    << "<h2>Timings</h2><table>";
  for (const StageTiming& t : r.timings) s << "<tr><td>" << Escape(t.stage) << "</td><td>" << Number(t.seconds, 1) << " s</td></tr>";
  s << "</table>\n";
  if (!r.degraded.empty()) {
    s << "<h2>Degraded</h2><ul>";
    for (const std::string& d : r.degraded) s << "<li>" << Escape(d) << "</li>";
    s << "</ul>\n";
  }
  if (!r.warnings.empty()) {
    s << "<h2>Warnings</h2><ul>";
    for (const std::string& w : r.warnings) s << "<li>" << Escape(w) << "</li>";
    s << "</ul>\n";
  }
  s << "</body></html>\n";
  AtomicFile file(path, false);
  file.stream() << s.str();
  file.Commit();
}

}  // namespace lvba
