#include "evaluation/pose_metrics.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>

namespace lvba {

ErrorStats ComputeErrorStats(std::vector<double> values) {
  ErrorStats s;
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  s.median = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  for (double v : values) s.mean += v;
  s.mean /= n;
  s.max = values.back();
  return s;
}

Rigid3d AlignCameras(const std::vector<Rigid3d>& estimated, const std::vector<Rigid3d>& truth) {
  assert(estimated.size() == truth.size() && !estimated.empty());
  Eigen::Matrix3Xd src(3, 4 * estimated.size()), dst(3, 4 * truth.size());
  for (size_t i = 0; i < estimated.size(); ++i) {
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d offset = k == 0 ? Eigen::Vector3d(Eigen::Vector3d::Zero()) : Eigen::Vector3d(Eigen::Vector3d::Unit(k - 1));
      src.col(4 * i + k) = estimated[i] * offset;
      dst.col(4 * i + k) = truth[i] * offset;
    }
  }
  const Eigen::Matrix4d m = Eigen::umeyama(src, dst, /*with_scaling=*/false);
  return Rigid3d::FromMatrix4d(m);
}

PoseErrors ComputePoseErrors(const std::vector<Rigid3d>& estimated, const std::vector<Rigid3d>& truth) {
  PoseErrors e;
  const Rigid3d gt_from_est = AlignCameras(estimated, truth);
  std::vector<double> t_aligned, r_aligned;
  for (size_t i = 0; i < estimated.size(); ++i) {
    e.per_image_translation_raw.push_back(TranslationDifference(estimated[i], truth[i]));
    e.per_image_rotation_raw_deg.push_back(RotationDifferenceDeg(estimated[i].rotation, truth[i].rotation));
    const Rigid3d aligned = gt_from_est * estimated[i];
    t_aligned.push_back(TranslationDifference(aligned, truth[i]));
    r_aligned.push_back(RotationDifferenceDeg(aligned.rotation, truth[i].rotation));
  }
  e.translation_raw = ComputeErrorStats(e.per_image_translation_raw);
  e.rotation_raw_deg = ComputeErrorStats(e.per_image_rotation_raw_deg);
  e.translation_aligned = ComputeErrorStats(t_aligned);
  e.rotation_aligned_deg = ComputeErrorStats(r_aligned);
  return e;
}

ErrorStats ComputeExposureErrors(const std::vector<double>& estimated, const std::vector<double>& truth) {
  assert(estimated.size() == truth.size() && !estimated.empty());
  std::vector<double> errors;
  for (size_t i = 0; i < estimated.size(); ++i) {
    const double est = estimated[i] / estimated[0], gt = truth[i] / truth[0];
    errors.push_back(std::abs(est - gt) / gt);
  }
  return ComputeErrorStats(errors);
}

}  // namespace lvba
