#pragma once
// One Jacobian check for every cost the tests differentiate (in the manner of Basalt's
// test_jacobian): the analytic m x n Jacobian against central differences of f along each of
// the n increment directions, f taking the increment (a tangent-space delta, or a plain
// offset) to the m residuals. Column k passes when |analytic_k - numeric_k| <= tolerance *
// (1 + |numeric_k|); the failure names the worst column and both values.

#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include <Eigen/Core>

namespace lvba::testing {

template <typename F>
::testing::AssertionResult JacobianMatchesNumeric(const Eigen::MatrixXd& analytic, const F& f, double h = 1e-6,
                                                  double tolerance = 1e-5) {
  const Eigen::Index n = analytic.cols();
  double worst_ratio = 0;
  Eigen::Index worst = -1;
  Eigen::VectorXd worst_numeric;
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::VectorXd delta = Eigen::VectorXd::Zero(n);
    delta[k] = h;
    const Eigen::VectorXd plus = f(delta);
    delta[k] = -h;
    const Eigen::VectorXd numeric = (plus - f(delta)) / (2 * h);
    if (numeric.size() != analytic.rows()) {
      return ::testing::AssertionFailure() << "f returns " << numeric.size() << " values, the Jacobian has "
                                           << analytic.rows() << " rows";
    }
    const double ratio = (analytic.col(k) - numeric).norm() / (tolerance * (1 + numeric.norm()));
    if (ratio > worst_ratio) worst_ratio = ratio, worst = k, worst_numeric = numeric;
  }
  if (worst_ratio <= 1) return ::testing::AssertionSuccess();
  std::ostringstream s;
  s << "column " << worst << ": analytic [" << analytic.col(worst).transpose().head(std::min<Eigen::Index>(6, analytic.rows()))
    << " ...] numeric [" << worst_numeric.transpose().head(std::min<Eigen::Index>(6, worst_numeric.size()))
    << " ...], " << worst_ratio << " times the tolerance";
  return ::testing::AssertionFailure() << s.str();
}

}  // namespace lvba::testing
