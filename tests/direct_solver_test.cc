// The direct normal-equation LM (visual/direct_solver.h) against Ceres: the same optimum on a
// generic least-squares problem, on pose priors, and on a photometric BA of a simulated street.

#include <gtest/gtest.h>

#include <ceres/ceres.h>

#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <random>

#include "geometry/rigid3.h"
#include "pipeline/lidar_stage.h"
#include "pipeline/visual_stage.h"
#include "support/visual_street.h"
#include "visual/direct_solver.h"
#include "visual/photometric_cost.h"
#include "visual/pose_manifold.h"
#include "visual/pose_prior.h"
#include "visual/tied_pose_cost.h"
#include "support/jacobian_check.h"

namespace lvba {
namespace {

struct ExponentialResidual {
  ExponentialResidual(double x, double y) : x(x), y(y) {}
  template <typename T>
  bool operator()(const T* m, const T* c, T* r) const {
    r[0] = y - exp(m[0] * x + c[0]);
    return true;
  }
  double x, y;
};

TEST(DirectSolver, FitsACurveToTheSameOptimumAsCeresWithARobustLoss) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.05);
  std::vector<std::pair<double, double>> data;
  for (int k = 0; k < 60; ++k) {
    const double x = k / 20.0;
    data.push_back({x, std::exp(0.3 * x + 0.1) + noise(rng) + (k % 17 == 0 ? 3.0 : 0.0)});  // a few outliers
  }
  double m_direct = 0, c_direct = 0, m_ceres = 0, c_ceres = 0;
  DirectProblem direct;
  ceres::Problem problem;
  direct.AddParameterBlock(&m_direct, false);
  direct.AddParameterBlock(&c_direct, false);
  for (const auto& [x, y] : data) {
    using Cost = ceres::AutoDiffCostFunction<ExponentialResidual, 1, 1, 1>;
    direct.AddResidualBlock(new Cost(new ExponentialResidual(x, y)), new ceres::HuberLoss(0.1), {&m_direct, &c_direct});
    problem.AddResidualBlock(new Cost(new ExponentialResidual(x, y)), new ceres::HuberLoss(0.1), &m_ceres, &c_ceres);
  }
  DirectSolverOptions options;
  options.max_iterations = 100;
  options.function_tolerance = 1e-14;
  const DirectSolverSummary summary = direct.Solve(options);
  ceres::Solver::Options ceres_options;
  ceres_options.function_tolerance = 1e-14;
  ceres_options.max_num_iterations = 100;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(ceres_options, &problem, &ceres_summary);
  EXPECT_NEAR(m_direct, m_ceres, 1e-6);
  EXPECT_NEAR(c_direct, c_ceres, 1e-6);
  EXPECT_NEAR(m_direct, 0.3, 0.03);  // and it is the right curve, outliers down-weighted
  EXPECT_NEAR(summary.final_cost, ceres_summary.final_cost, 1e-9 * (1 + ceres_summary.final_cost));
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  // Marginal variances: the inverse Gauss-Newton Hessian with the Huber weights, as Ceres'
  // covariance estimator computes it (Huber's rho'' is 0, so its corrected Jacobian is the same).
  ceres::Covariance::Options covariance_options;
  ceres::Covariance covariance(covariance_options);
  ASSERT_TRUE(covariance.Compute(std::vector<std::pair<const double*, const double*>>{{&m_ceres, &m_ceres}, {&c_ceres, &c_ceres}},
                                 &problem));
  for (auto [direct_value, ceres_value] : {std::pair<double*, double*>{&m_direct, &m_ceres}, {&c_direct, &c_ceres}}) {
    double expected = 0;
    covariance.GetCovarianceBlock(ceres_value, ceres_value, &expected);
    const Eigen::MatrixXd got = direct.TangentCovariance(direct_value);
    ASSERT_EQ(got.rows(), 1);
    EXPECT_GT(expected, 0);
    EXPECT_NEAR(got(0, 0), expected, 1e-6 * expected);
  }
}

TEST(DirectSolver, PosePriorsOnTheManifoldPullEveryPoseOntoItsPriorAndHoldConstants) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 1);
  std::vector<Rigid3d> priors;
  std::vector<std::array<double, 7>> poses(4);
  std::array<double, 7> correction;
  PoseToBlock(Rigid3d(), correction.data());
  DirectProblem problem;
  for (int i = 0; i < 4; ++i) {
    const Rigid3d prior(Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * n(rng), Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized())),
                        Eigen::Vector3d(n(rng), n(rng), n(rng)));
    priors.push_back(prior);
    // Start 0.3 rad and 0.5 m off.
    const Rigid3d start = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())), Eigen::Vector3d(0.5, 0, 0)) * prior;
    PoseToBlock(start, poses[i].data());
    problem.AddParameterBlock(poses[i].data(), true);
  }
  problem.AddParameterBlock(correction.data(), true);
  problem.SetParameterBlockConstant(correction.data());
  problem.SetParameterBlockConstant(poses[3].data());
  for (int i = 0; i < 4; ++i) {
    problem.AddResidualBlock(MakeCorrectedPosePriorCost(priors[i], 0.01, 0.01), nullptr, {poses[i].data(), correction.data()});
  }
  const std::array<double, 7> held = poses[3];
  problem.Solve(DirectSolverOptions());
  for (int i = 0; i < 3; ++i) {
    const Rigid3d solved = BlockToPose(poses[i].data());
    EXPECT_LT(TranslationDifference(solved.Inverse(), priors[i].Inverse()), 1e-8) << i;
    EXPECT_LT(RotationDifferenceDeg(solved.rotation, priors[i].rotation), 1e-6) << i;
  }
  EXPECT_EQ(poses[3], held);
}

// One photometric solve (one level, one outer iteration) of a simulated street, with each solver.
TEST(DirectSolver, PhotometricBundleAdjustmentReachesCeresOptimum) {
  const testing::VisualStreet street(4, 0.03, 0.3, 10);
  const Dataset& dataset = street.dataset;
  const LidarStageResult& lidar = street.lidar;
  VisualBAOptions options;
  options.pyramid_levels = 2;
  options.outer_iterations = 1;
  options.max_lm_iterations = 200;
  options.function_tolerance = 1e-13;
  options.solver = VisualSolverType::kCeres;
  const VisualStageResult ceres_result = RunVisualStage(dataset, lidar, options);
  options.solver = VisualSolverType::kDirect;
  const VisualStageResult direct = RunVisualStage(dataset, lidar, options);
  ASSERT_EQ(direct.world_from_cam.size(), ceres_result.world_from_cam.size());
  EXPECT_EQ(direct.ba.residual_blocks, ceres_result.ba.residual_blocks);
  for (size_t i = 0; i < direct.world_from_cam.size(); ++i) {
    EXPECT_LT(TranslationDifference(direct.world_from_cam[i], ceres_result.world_from_cam[i]), 1e-4) << i;
    EXPECT_LT(RotationDifferenceDeg(direct.world_from_cam[i].rotation, ceres_result.world_from_cam[i].rotation), 1e-3) << i;
    EXPECT_NEAR(direct.exposures[i], ceres_result.exposures[i], 1e-4) << i;
  }
  // With the measured photometric sigma the pose priors weigh more and the two solvers end 2e-5
  // apart in relative cost (the direct one lower); the poses above are what must agree.
  EXPECT_NEAR(direct.ba.final_cost, ceres_result.ba.final_cost, 1e-4 * ceres_result.ba.final_cost);
  // D's covariance agrees too (Ceres' estimator against the direct solver's inverse Hessian).
  ASSERT_TRUE(direct.ba.correction_covariance && ceres_result.ba.correction_covariance);
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR((*direct.ba.correction_covariance)(k, k), (*ceres_result.ba.correction_covariance)(k, k),
                0.02 * (*ceres_result.ba.correction_covariance)(k, k)) << k;
  }
  // Both moved the cameras: the test compares two solves, not two starts.
  EXPECT_GT(TranslationDifference(direct.world_from_cam[5], dataset.camera_frames[5].world_from_cam), 1e-3);
}

}  // namespace
}  // namespace lvba

namespace lvba {
namespace {

// A rig shot: the follower's pose is F * the leader's. Both solvers carry it (the direct one as a
// tied block through the adjoint, Ceres through TiedPoseCost's ambient chain rule); priors on
// both that F cannot satisfy at once meet at the same compromise, and the follower stays F * leader.
TEST(DirectSolver, TiedPosesFollowTheirLeaderAndMatchCeres) {
  const Rigid3d f(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0.1).normalized())),
                  Eigen::Vector3d(0.5, -0.1, 0.05));
  const Rigid3d leader_prior(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(1, 2, 3));
  // The follower's prior disagrees with F * leader_prior by 2 cm and 0.3 deg.
  const Rigid3d disagreement(Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * M_PI / 180, Eigen::Vector3d::UnitX())),
                             Eigen::Vector3d(0.02, 0, 0));
  const Rigid3d follower_prior = disagreement * f * leader_prior;
  const Rigid3d start(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY())) * leader_prior.rotation,
                      leader_prior.translation + Eigen::Vector3d(0.3, -0.2, 0.1));

  std::array<double, 7> leader_d, follower_d, correction_d, leader_c, correction_c;
  PoseToBlock(start, leader_d.data());
  PoseToBlock(Rigid3d(), follower_d.data());  // any start: the tie sets it
  PoseToBlock(Rigid3d(), correction_d.data());
  leader_c = leader_d, correction_c = correction_d;
  DirectProblem direct;
  direct.AddParameterBlock(leader_d.data(), true);
  direct.AddParameterBlock(follower_d.data(), true);
  direct.AddParameterBlock(correction_d.data(), true);
  direct.SetParameterBlockConstant(correction_d.data());
  direct.TiePoseBlock(follower_d.data(), leader_d.data(), f.rotation, f.translation);
  direct.AddResidualBlock(MakeCorrectedPosePriorCost(leader_prior, 0.01, 0.01), nullptr, {leader_d.data(), correction_d.data()});
  direct.AddResidualBlock(MakeCorrectedPosePriorCost(follower_prior, 0.01, 0.01), nullptr, {follower_d.data(), correction_d.data()});
  DirectSolverOptions options;
  options.function_tolerance = 1e-14;
  direct.Solve(options);

  CamFromWorldManifold manifold;
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(po);
  ceres_problem.AddParameterBlock(leader_c.data(), 7, &manifold);
  ceres_problem.AddParameterBlock(correction_c.data(), 7, &manifold);
  ceres_problem.SetParameterBlockConstant(correction_c.data());
  ceres_problem.AddResidualBlock(MakeCorrectedPosePriorCost(leader_prior, 0.01, 0.01), nullptr, leader_c.data(), correction_c.data());
  ceres_problem.AddResidualBlock(new TiedPoseCost(MakeCorrectedPosePriorCost(follower_prior, 0.01, 0.01), {0, 1}, {f, std::nullopt}),
                                 nullptr, leader_c.data(), correction_c.data());
  ceres::Solver::Options so;
  so.function_tolerance = 1e-14;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &ceres_problem, &summary);

  const Rigid3d leader = BlockToPose(leader_d.data());
  EXPECT_LT(TranslationDifference(leader, BlockToPose(leader_c.data())), 1e-6);
  EXPECT_LT(RotationDifferenceDeg(leader.rotation, BlockToPose(leader_c.data()).rotation), 1e-5);
  EXPECT_LT(TranslationDifference(BlockToPose(follower_d.data()), f * leader), 1e-12);
  EXPECT_LT(RotationDifferenceDeg(BlockToPose(follower_d.data()).rotation, (f * leader).rotation), 1e-9);
  // A compromise: neither prior is met.
  EXPECT_GT(TranslationDifference(leader, leader_prior), 0.001);
  EXPECT_GT(TranslationDifference(f * leader, follower_prior), 0.001);
}

TEST(TiedPoseCost, JacobianIsTheFollowersThroughTheTie) {
  const Rigid3d f(Eigen::Quaterniond(Eigen::AngleAxisd(-0.7, Eigen::Vector3d(1, 0.3, -0.2).normalized())),
                  Eigen::Vector3d(-0.2, 0.4, 1.1));
  const Rigid3d prior(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY())), Eigen::Vector3d(0.3, 0.1, -2));
  const TiedPoseCost cost(MakeCorrectedPosePriorCost(prior, 0.01, 0.02), {0, 1}, {f, std::nullopt});
  std::array<double, 7> x, d;
  PoseToBlock(Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX())), Eigen::Vector3d(1, -1, 0.5)), x.data());
  PoseToBlock(Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ())), Eigen::Vector3d::Zero()), d.data());
  Eigen::Matrix<double, 6, 7, Eigen::RowMajor> ambient;
  Eigen::VectorXd r(6);
  double* jacobians[2] = {ambient.data(), nullptr};
  const double* parameters[2] = {x.data(), d.data()};
  ASSERT_TRUE(cost.Evaluate(parameters, r.data(), jacobians));
  // The values: those of the follower's own cost.
  std::array<double, 7> follower;
  PoseToBlock(f * BlockToPose(x.data()), follower.data());
  std::unique_ptr<ceres::CostFunction> plain(MakeCorrectedPosePriorCost(prior, 0.01, 0.02));
  Eigen::VectorXd expected(6);
  const double* follower_parameters[2] = {follower.data(), d.data()};
  ASSERT_TRUE(plain->Evaluate(follower_parameters, expected.data(), nullptr));
  EXPECT_LT((r - expected).norm(), 1e-12);
  Eigen::Matrix<double, 7, 6, Eigen::RowMajor> plus;
  CamFromWorldManifold().PlusJacobian(x.data(), plus.data());
  EXPECT_TRUE(testing::JacobianMatchesNumeric(ambient * plus, [&](const Eigen::VectorXd& delta) {
    std::array<double, 7> moved;
    CamFromWorldManifold().Plus(x.data(), delta.data(), moved.data());
    const double* p[2] = {moved.data(), d.data()};
    Eigen::VectorXd out(6);
    cost.Evaluate(p, out.data(), nullptr);
    return out;
  }));
  // Two inner blocks from one outer block (a patch between two cameras of one shot): their
  // Jacobians add up.
  const TiedPoseCost shared(MakeCorrectedPosePriorCost(prior, 0.01, 0.02), {0, 0}, {f, std::nullopt});
  const double* one[1] = {x.data()};
  double* one_jacobian[1] = {ambient.data()};
  ASSERT_TRUE(shared.Evaluate(one, r.data(), one_jacobian));
  EXPECT_TRUE(testing::JacobianMatchesNumeric(ambient * plus, [&](const Eigen::VectorXd& delta) {
    std::array<double, 7> moved;
    CamFromWorldManifold().Plus(x.data(), delta.data(), moved.data());
    const double* p[1] = {moved.data()};
    Eigen::VectorXd out(6);
    shared.Evaluate(p, out.data(), nullptr);
    return out;
  }));
}

}  // namespace
}  // namespace lvba
