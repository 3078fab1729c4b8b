#include "visual/tied_pose_cost.h"

#include <algorithm>
#include <array>
#include <stdexcept>

#include <Eigen/Core>

#include "visual/photometric_cost.h"

namespace lvba {

namespace {

// d(values of F * x) / d(values of x), 7 numbers qx qy qz qw tx ty tz.
Eigen::Matrix<double, 7, 7, Eigen::RowMajor> TieJacobian(const Rigid3d& f) {
  const Eigen::Quaterniond& q = f.rotation;
  // Left multiplication by q in (x, y, z, w) order.
  Eigen::Matrix4d left;
  left << q.w(), -q.z(), q.y(), q.x(),  //
      q.z(), q.w(), -q.x(), q.y(),      //
      -q.y(), q.x(), q.w(), q.z(),      //
      -q.x(), -q.y(), -q.z(), q.w();
  Eigen::Matrix<double, 7, 7, Eigen::RowMajor> m = Eigen::Matrix<double, 7, 7, Eigen::RowMajor>::Zero();
  m.block<4, 4>(0, 0) = left;
  m.block<3, 3>(4, 4) = q.toRotationMatrix();
  return m;
}

}  // namespace

TiedPoseCost::TiedPoseCost(ceres::CostFunction* inner, const std::vector<int>& outer_of,
                           const std::vector<std::optional<Rigid3d>>& ties)
    : inner_(inner), outer_of_(outer_of), ties_(ties) {
  const std::vector<int32_t>& inner_sizes = inner_->parameter_block_sizes();
  if (ties_.size() != inner_sizes.size() || outer_of_.size() != inner_sizes.size()) {
    throw std::invalid_argument("TiedPoseCost: one outer block and one tie per inner block");
  }
  const int outer = outer_of_.empty() ? 0 : *std::max_element(outer_of_.begin(), outer_of_.end()) + 1;
  std::vector<int32_t> sizes(outer, 0);
  for (size_t k = 0; k < inner_sizes.size(); ++k) {
    if (ties_[k] && inner_sizes[k] != 7) throw std::invalid_argument("TiedPoseCost: only poses are tied");
    int32_t& size = sizes.at(outer_of_[k]);
    if (size != 0 && size != inner_sizes[k]) throw std::invalid_argument("TiedPoseCost: blocks of one outer block differ in size");
    size = inner_sizes[k];
  }
  set_num_residuals(inner_->num_residuals());
  *mutable_parameter_block_sizes() = sizes;
}

bool TiedPoseCost::Evaluate(const double* const* parameters, double* residuals, double** jacobians) const {
  const size_t n = ties_.size();
  std::vector<std::array<double, 7>> tied(n);
  std::vector<const double*> values(n);
  for (size_t k = 0; k < n; ++k) {
    values[k] = parameters[outer_of_[k]];
    if (!ties_[k]) continue;
    PoseToBlock(*ties_[k] * BlockToPose(values[k]), tied[k].data());
    values[k] = tied[k].data();
  }
  if (jacobians == nullptr) return inner_->Evaluate(values.data(), residuals, nullptr);
  const int m = num_residuals();
  const std::vector<int32_t>& inner_sizes = inner_->parameter_block_sizes();
  std::vector<std::vector<double>> inner_jacobians(n);
  std::vector<double*> inner_pointers(n, nullptr);
  for (size_t k = 0; k < n; ++k) {
    if (jacobians[outer_of_[k]] == nullptr) continue;
    inner_jacobians[k].resize(size_t(m) * inner_sizes[k]);
    inner_pointers[k] = inner_jacobians[k].data();
  }
  if (!inner_->Evaluate(values.data(), residuals, inner_pointers.data())) return false;
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const std::vector<int32_t>& outer_sizes = parameter_block_sizes();
  for (size_t j = 0; j < outer_sizes.size(); ++j) {
    if (jacobians[j] != nullptr) Eigen::Map<RowMajor>(jacobians[j], m, outer_sizes[j]).setZero();
  }
  for (size_t k = 0; k < n; ++k) {
    double* out = jacobians[outer_of_[k]];
    if (out == nullptr) continue;
    const Eigen::Map<const RowMajor> inner(inner_jacobians[k].data(), m, inner_sizes[k]);
    Eigen::Map<RowMajor> sum(out, m, inner_sizes[k]);
    if (ties_[k]) {
      sum += inner * TieJacobian(*ties_[k]);
    } else {
      sum += inner;
    }
  }
  return true;
}

}  // namespace lvba
