#include <gtest/gtest.h>

#include <ceres/cost_function.h>

#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "visual/photometric_cost.h"  // PoseToBlock
#include "visual/pose_prior.h"

namespace lvba {
namespace {

Rigid3d Pose(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized())), t);
}

// cam_from_world whose camera centre is `offset` (world) away from the centre of `pose`.
Rigid3d MovedCentre(const Rigid3d& pose, const Eigen::Vector3d& offset) {
  Rigid3d moved = pose;
  moved.translation -= pose.rotation * offset;
  return moved;
}

// The common-offset prior sees the (saturated) mean of the per-frame centre deviations from
// D * P_i, and nothing of deviations that cancel: the cameras as a whole follow D, each may move
// about that, and one frame far off does not buy a common shift of the others.
TEST(CommonOffsetPrior, ResidualIsTheMeanCentreDeviationFromTheCorrectedPriors) {
  const Rigid3d d = Pose(0.03, Eigen::Vector3d(1, 2, -1), Eigen::Vector3d(0.02, -0.01, 0.03));
  std::vector<Rigid3d> priors;
  for (int i = 0; i < 4; ++i) priors.push_back(Pose(0.1 * i, Eigen::Vector3d(0, 1, 0.2), Eigen::Vector3d(i, 0.5, -0.2 * i)));
  const std::vector<Eigen::Vector3d> offsets = {
      {0.03, 0.0, 0.01}, {-0.01, 0.02, 0.0}, {0.0, -0.01, 0.05}, {0.02, 0.03, -0.02}};
  const double sigma = 0.004, saturation = 0.04;
  std::unique_ptr<ceres::CostFunction> cost(MakeCommonOffsetPriorCost(priors, sigma, saturation));
  ASSERT_EQ(cost->num_residuals(), 3);
  ASSERT_EQ(cost->parameter_block_sizes().size(), priors.size() + 1);

  auto residual = [&](const std::vector<Eigen::Vector3d>& moved_by) {
    std::vector<std::array<double, 7>> blocks(priors.size() + 1);
    std::vector<const double*> parameters;
    for (size_t i = 0; i < priors.size(); ++i) {
      PoseToBlock(MovedCentre(d * priors[i], moved_by[i]), blocks[i].data());
      parameters.push_back(blocks[i].data());
    }
    PoseToBlock(d, blocks.back().data());
    parameters.push_back(blocks.back().data());
    Eigen::Vector3d r;
    EXPECT_TRUE(cost->Evaluate(parameters.data(), r.data(), nullptr));
    return r;
  };
  // Each deviation enters as s tanh(o / s): the mean for deviations well below s.
  Eigen::Vector3d expected = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& o : offsets) {
    for (int k = 0; k < 3; ++k) expected[k] += saturation * std::tanh(o[k] / saturation) / (offsets.size() * sigma);
  }
  EXPECT_LT((residual(offsets) - expected).norm(), 1e-9);
  // Deviations that cancel leave it at zero.
  const std::vector<Eigen::Vector3d> cancelling = {{0.01, -0.02, 0.005}, {-0.01, 0.02, -0.005}, {0.003, 0, 0}, {-0.003, 0, 0}};
  EXPECT_LT(residual(cancelling).norm(), 1e-9);
  // One frame far off cannot cancel a common shift of the others: it counts at most s.
  std::vector<Eigen::Vector3d> absorbing(4, Eigen::Vector3d(0.02, 0, 0));
  absorbing[3] = Eigen::Vector3d(-0.06 * 3, 0, 0);
  EXPECT_GT(residual(absorbing).x(), (3 * saturation * std::tanh(0.5) - saturation) / (4 * sigma) - 1e-9);
}

// The rig tie is zero exactly where follower = E * F * leader, and its residual is the follower's
// rotation and centre offset from there over the sigmas.
TEST(RigTie, ZeroOnTheCorrectedRelativePoseAndWhitenedOffIt) {
  const Rigid3d f(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.1, 1, 0).normalized())), Eigen::Vector3d(-0.5, 0, 0.1));
  const Rigid3d e(Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX())), Eigen::Vector3d(0.002, 0, 0));
  const Rigid3d leader(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(3, -1, 2));
  const double sigma_rad = 1e-3, sigma_m = 1e-3;
  std::unique_ptr<ceres::CostFunction> cost(MakeRigTieCost(f, sigma_rad, sigma_m));
  auto residual = [&](const Rigid3d& follower) {
    std::array<double, 7> x, l, c;
    PoseToBlock(follower, x.data()), PoseToBlock(leader, l.data()), PoseToBlock(e, c.data());
    const double* parameters[3] = {x.data(), l.data(), c.data()};
    Eigen::Matrix<double, 6, 1> r;
    EXPECT_TRUE(cost->Evaluate(parameters, r.data(), nullptr));
    return r;
  };
  const Rigid3d tied = e * f * leader;
  EXPECT_LT(residual(tied).norm(), 1e-9);
  EXPECT_GT(residual(f * leader).norm(), 1.0);  // E left out: 0.01 rad and 2 mm off
  const Rigid3d moved = MovedCentre(tied, Eigen::Vector3d(0.003, 0, 0));
  const Eigen::Matrix<double, 6, 1> r = residual(moved);
  EXPECT_LT(r.head<3>().norm(), 1e-9);
  EXPECT_NEAR(r.tail<3>().norm(), 3.0, 1e-9);
}

}  // namespace
}  // namespace lvba
