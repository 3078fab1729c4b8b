#pragma once
// Levenberg-Marquardt on normal equations accumulated directly, as direct photometric systems
// (DSO, Basalt) solve theirs: with the scene points fixed by the LiDAR map the unknowns are 7 per
// image (a pose and an exposure), so each residual block's 14 x 14 Hessian contribution and its
// gradient are summed straight into the block of their image pair and no Jacobian is ever stored.
// The reduced system (7N + 6 unknowns, block-banded) is solved by sparse Cholesky.
//
// The interface mirrors ceres::Problem, so the adjuster builds either the same way:
//   - parameter blocks: a pose (7 numbers, CamFromWorldManifold's left perturbation) or a scalar;
//   - PhotometricCost blocks take the fast path (PhotometricCost::NormalEquations); any other
//     ceres::CostFunction (the pose priors) is evaluated with its ambient Jacobian, mapped to the
//     tangent space by the manifold's PlusJacobian;
//   - the cost is Ceres' 1/2 sum rho(|r|^2); a robust loss enters as the weight rho'(|r|^2)
//     (iteratively reweighted), which has the same stationary points as Ceres' corrected form.
// The step control is Ceres' LM: damping diag(J^T J) / radius, radius grown by the gain ratio and
// shrunk by a doubling factor on rejection; a step whose evaluation fails (an exposure out of
// range) is rejected. Sums over blocks run in parallel per image pair in a fixed order, so the
// result is the same for any thread count.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

namespace lvba {

struct DirectSolverOptions {
  int max_iterations = 40;
  // Stop when a step decreases the cost by less than this fraction of it.
  double function_tolerance = 1e-7;
  // Stop when the largest gradient entry or the step (relative to the parameters) is this small.
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  double initial_radius = 1e4;
  std::string Check() const;
};

struct DirectSolverSummary {
  double initial_cost = 0, final_cost = 0;
  int iterations = 0, successful_steps = 0;
};

class DirectProblem {
 public:
  DirectProblem();
  ~DirectProblem();
  DirectProblem(const DirectProblem&) = delete;
  DirectProblem& operator=(const DirectProblem&) = delete;

  // `pose`: 7 numbers on CamFromWorldManifold; otherwise a scalar. Adding a block twice is a no-op.
  void AddParameterBlock(double* values, bool pose);
  bool HasParameterBlock(const double* values) const;
  void SetParameterBlockConstant(const double* values);
  // Takes ownership of `cost` and `loss` (may be null). Every block must have been added.
  size_t AddResidualBlock(ceres::CostFunction* cost, ceres::LossFunction* loss, const std::vector<double*>& blocks);
  void RemoveResidualBlock(size_t id);
  // 1/2 rho(|r|^2) of one residual block at the current values.
  double ResidualBlockCost(size_t id) const;

  DirectSolverSummary Solve(const DirectSolverOptions& options);

  // The marginal covariance of one free block in its tangent space (6 x 6 for a pose, 1 x 1 for a
  // scalar) at the current values: that block of the inverse Gauss-Newton Hessian, with the
  // robust weights of the last linearisation. Residuals must be whitened for this to be a
  // covariance. Call after Solve(); empty when the block is constant or the Hessian is singular.
  Eigen::MatrixXd TangentCovariance(const double* values);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lvba
