#include "pipeline/chunk_extrinsic.h"

#include <algorithm>
#include <fstream>
#include <utility>

#include <nlohmann/json.hpp>

#include "util/error.h"

namespace lvba {
namespace {

// D of one chunk's run: refined = lidar_from_cam * D^-1.
Rigid3d ChunkCorrection(const std::string& run_dir, const Rigid3d& lidar_from_cam) {
  const std::string path = run_dir + "/report.json";
  std::ifstream file(path);
  if (!file) return Rigid3d();
  const nlohmann::json j = nlohmann::json::parse(file, nullptr, false);
  if (j.is_discarded()) throw FormatError(path + ": not valid JSON (the chunk's report was damaged after its run)");
  if (!j.contains("extrinsic_correction")) return Rigid3d();
  try {
    const std::vector<double> rows = j.at("extrinsic_correction").at("refined_lidar_from_cam_row_major");
    if (rows.size() != 16) throw FormatError(path + ": extrinsic_correction.refined_lidar_from_cam_row_major: expected 16 numbers");
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) m(r, c) = rows[4 * r + c];
    }
    return Rigid3d::FromMatrix4d(m).Inverse() * lidar_from_cam;
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(path + ": extrinsic_correction: " + e.what());
  }
}

// Per component, the value below which half the weight lies (the lower one on a tie).
Eigen::Matrix<double, 6, 1> WeightedMedianPerComponent(const std::vector<std::pair<Eigen::Matrix<double, 6, 1>, size_t>>& samples) {
  Eigen::Matrix<double, 6, 1> median = Eigen::Matrix<double, 6, 1>::Zero();
  size_t total = 0;
  for (const auto& s : samples) total += s.second;
  for (int c = 0; c < 6; ++c) {
    std::vector<std::pair<double, size_t>> values;
    for (const auto& s : samples) values.push_back({s.first(c), s.second});
    std::sort(values.begin(), values.end());
    size_t below = 0;
    for (const auto& [value, weight] : values) {
      below += weight;
      if (2 * below >= total) {
        median(c) = value;
        break;
      }
    }
  }
  return median;
}

}  // namespace

RecordingExtrinsic MeanChunkExtrinsic(const Dataset& d, const ChunkPlan& plan, const std::vector<std::string>& run_dirs) {
  RecordingExtrinsic r;
  const Rigid3d lidar_from_cam = d.rig.cameras.at(0).lidar_from_cam;
  // Per chunk: D as a rotation vector and a translation, weighted by the chunk's frames.
  std::vector<std::pair<Eigen::Matrix<double, 6, 1>, size_t>> samples;
  for (size_t k = 0; k < plan.chunks.size(); ++k) {
    const Rigid3d dk = ChunkCorrection(run_dirs[k], lidar_from_cam);
    r.chunk_correction.push_back(dk);
    const Eigen::AngleAxisd a(dk.rotation);
    Eigen::Matrix<double, 6, 1> v;
    v << a.angle() * a.axis(), dk.translation;
    samples.push_back({v, plan.chunks[k].last - plan.chunks[k].first});
  }
  Eigen::Matrix<double, 6, 1> median = WeightedMedianPerComponent(samples);
  const double angle = median.head<3>().norm();
  r.mean_correction.rotation = angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, median.head<3>() / angle))
                                         : Eigen::Quaterniond::Identity();
  r.mean_correction.translation = median.tail<3>();
  for (const Rigid3d& dk : r.chunk_correction) r.camera_fix.push_back(dk * r.mean_correction.Inverse());
  return r;
}

}  // namespace lvba
