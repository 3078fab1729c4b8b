// The direct normal-equation LM (visual/direct_solver.h) against Ceres: the same optimum on a
// generic least-squares problem, on pose priors, and on a photometric BA of a simulated street.

#include <gtest/gtest.h>

#include <ceres/ceres.h>

#include <array>
#include <cmath>
#include <memory>
#include <random>

#include "geometry/rigid3.h"
#include "pipeline/lidar_stage.h"
#include "pipeline/visual_stage.h"
#include "support/visual_street.h"
#include "visual/direct_solver.h"
#include "visual/photometric_cost.h"
#include "visual/pose_manifold.h"
#include "visual/pose_prior.h"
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
  ASSERT_TRUE(direct.ba.correction_evidence && ceres_result.ba.correction_evidence);
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(direct.ba.correction_evidence->covariance(k, k), ceres_result.ba.correction_evidence->covariance(k, k),
                0.02 * ceres_result.ba.correction_evidence->covariance(k, k)) << k;
  }
  // Both moved the cameras: the test compares two solves, not two starts.
  EXPECT_GT(TranslationDifference(direct.world_from_cam[5], dataset.camera_frames[5].world_from_cam), 1e-3);
}

}  // namespace
}  // namespace lvba

namespace lvba {
namespace {

// A rig shot: the follower's pose is E * F * the leader's (MakeRigTieCost), F the calibrated
// relative pose, E the follower camera's rig correction. Priors on both that F cannot satisfy at
// once: with E held both solvers meet at the same compromise and the follower stays at F * leader
// to the tie's sigma; with E free it takes up the disagreement and both priors are met.
TEST(DirectSolver, RigTieHoldsTheFollowerAndItsCorrectionTakesUpTheRest) {
  const Rigid3d f(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0.1).normalized())),
                  Eigen::Vector3d(0.5, -0.1, 0.05));
  const Rigid3d leader_prior(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(1, 2, 3));
  // The follower's prior disagrees with F * leader_prior by 2 cm and 0.3 deg.
  const Rigid3d disagreement(Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * M_PI / 180, Eigen::Vector3d::UnitX())),
                             Eigen::Vector3d(0.02, 0, 0));
  const Rigid3d follower_prior = disagreement * f * leader_prior;
  const Rigid3d start(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY())) * leader_prior.rotation,
                      leader_prior.translation + Eigen::Vector3d(0.3, -0.2, 0.1));
  const double tie_rad = 1e-6, tie_m = 1e-5;
  struct Solved {
    Rigid3d leader, follower, e;
  };
  auto solve = [&](bool direct_solver, bool free_e) {
    std::array<double, 7> leader, follower, correction, e;
    PoseToBlock(start, leader.data());
    PoseToBlock(f * start, follower.data());
    PoseToBlock(Rigid3d(), correction.data());
    PoseToBlock(Rigid3d(), e.data());
    std::vector<std::pair<ceres::CostFunction*, std::vector<double*>>> costs = {
        {MakeCorrectedPosePriorCost(leader_prior, 0.01, 0.01), {leader.data(), correction.data()}},
        {MakeCorrectedPosePriorCost(follower_prior, 0.01, 0.01), {follower.data(), correction.data()}},
        {MakeRigTieCost(f, tie_rad, tie_m), {follower.data(), leader.data(), e.data()}},
        {MakeCorrectionPriorCost(1.0, 1.0), {e.data()}}};
    if (direct_solver) {
      DirectProblem problem;
      for (double* b : {leader.data(), follower.data(), correction.data(), e.data()}) problem.AddParameterBlock(b, true);
      problem.SetParameterBlockConstant(correction.data());
      if (!free_e) problem.SetParameterBlockConstant(e.data());
      for (auto& [cost, blocks] : costs) problem.AddResidualBlock(cost, nullptr, blocks);
      DirectSolverOptions options;
      options.function_tolerance = 1e-15;
      options.max_iterations = 100;
      problem.Solve(options);
    } else {
      CamFromWorldManifold manifold;
      ceres::Problem::Options po;
      po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      ceres::Problem problem(po);
      for (double* b : {leader.data(), follower.data(), correction.data(), e.data()}) {
        problem.AddParameterBlock(b, 7, &manifold);
      }
      problem.SetParameterBlockConstant(correction.data());
      if (!free_e) problem.SetParameterBlockConstant(e.data());
      for (auto& [cost, blocks] : costs) problem.AddResidualBlock(cost, nullptr, blocks);
      ceres::Solver::Options so;
      so.function_tolerance = so.gradient_tolerance = so.parameter_tolerance = 1e-15;
      so.max_num_iterations = 100;
      ceres::Solver::Summary summary;
      ceres::Solve(so, &problem, &summary);
    }
    return Solved{BlockToPose(leader.data()), BlockToPose(follower.data()), BlockToPose(e.data())};
  };
  const Solved direct = solve(true, false), ceres_solved = solve(false, false);
  EXPECT_LT(TranslationDifference(direct.leader, ceres_solved.leader), 1e-6);
  EXPECT_LT(RotationDifferenceDeg(direct.leader.rotation, ceres_solved.leader.rotation), 1e-5);
  // Rigid to far below a millimetre and a thousandth of a degree...
  EXPECT_LT(TranslationDifference(direct.follower, f * direct.leader), 1e-4);
  EXPECT_LT(RotationDifferenceDeg(direct.follower.rotation, (f * direct.leader).rotation), 1e-3);
  // ... so a compromise: neither prior is met.
  EXPECT_GT(TranslationDifference(direct.leader, leader_prior), 0.001);
  EXPECT_GT(TranslationDifference(direct.follower, follower_prior), 0.001);
  // E free: it becomes the disagreement, and each image sits on its prior.
  const Solved calibrated = solve(true, true);
  EXPECT_LT(TranslationDifference(calibrated.leader, leader_prior), 1e-4);
  EXPECT_LT(TranslationDifference(calibrated.follower, follower_prior), 1e-4);
  EXPECT_LT(TranslationDifference(calibrated.follower, calibrated.e * f * calibrated.leader), 1e-4);
  EXPECT_LT(RotationDifferenceDeg(calibrated.e.rotation, disagreement.rotation), 0.01);
}

// A leader's left perturbation reaches a follower F * leader as LeftPerturbationAdjoint(F) times
// it: to first order in the step, and exactly so for a pure translation step.
TEST(PoseManifold, LeftPerturbationAdjointCarriesTheLeadersStepToItsFollower) {
  const Rigid3d f(Eigen::Quaterniond(Eigen::AngleAxisd(-0.7, Eigen::Vector3d(1, 0.3, -0.2).normalized())),
                  Eigen::Vector3d(-0.2, 0.4, 1.1));
  const Rigid3d leader(Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX())), Eigen::Vector3d(1, -1, 0.5));
  const Eigen::Matrix<double, 6, 6> adjoint = LeftPerturbationAdjoint(f);
  Eigen::Matrix<double, 6, 1> delta;
  delta << 0.3, -0.2, 0.5, 0.7, -0.4, 0.2;
  for (double scale : {1e-3, 1e-4}) {
    const Rigid3d through_leader = f * PerturbCamFromWorld(leader, scale * delta);
    const Rigid3d mapped = PerturbCamFromWorld(f * leader, adjoint * (scale * delta));
    // Second order: the error shrinks a hundredfold per tenfold smaller step.
    EXPECT_LT((through_leader.translation - mapped.translation).norm(), 10 * scale * scale);
    EXPECT_LT(through_leader.rotation.angularDistance(mapped.rotation), 10 * scale * scale);
  }
  Eigen::Matrix<double, 6, 1> shift = Eigen::Matrix<double, 6, 1>::Zero();
  shift.tail<3>() << 0.1, 0.2, -0.3;
  const Rigid3d shifted = f * PerturbCamFromWorld(leader, shift);
  EXPECT_LT((shifted.translation - PerturbCamFromWorld(f * leader, adjoint * shift).translation).norm(), 1e-12);
}

}  // namespace
}  // namespace lvba
