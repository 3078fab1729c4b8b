#include <gtest/gtest.h>

#include "support/jacobian_check.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <random>

#include "dataset/dataset_loader.h"
#include "geometry/rigid3.h"
#include "lidar/camera_pose_update.h"
#include "lidar/lidar_ba.h"
#include "lidar/plane_cost.h"
#include "lidar/scan_io.h"
#include "lidar/visibility_map.h"
#include "simulator/simulator.h"
#include "support/temp_dir.h"

namespace lvba {
namespace {

// The left perturbation the cost is differentiated for: q <- Exp(phi) q + rho.
Rigid3d Perturb(const Rigid3d& pose, const Eigen::Matrix<double, 6, 1>& d) {
  const Eigen::Quaterniond q = ExpSO3(d.head<3>());
  return Rigid3d(q * pose.rotation, q * pose.translation + d.tail<3>());
}

Rigid3d RandomPose(std::mt19937* rng, double t, double deg) {
  std::normal_distribution<double> n(0, 1);
  const Eigen::Vector3d axis = Eigen::Vector3d(n(*rng), n(*rng), n(*rng)).normalized();
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(deg * M_PI / 180, axis)), t * Eigen::Vector3d(n(*rng), n(*rng), n(*rng)));
}

TEST(PlaneCost, IsTheSumOfSquaredPointToPlaneDistances) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 1);
  PointCluster c;
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 50; ++i) pts.emplace_back(n(rng), n(rng), 0.02 * n(rng)), c.Add(pts.back());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(c.Covariance());
  const Eigen::Vector3d u = eig.eigenvectors().col(0), mu = c.Mean();
  double sum = 0;
  for (const auto& p : pts) sum += std::pow(u.dot(p - mu), 2);
  EXPECT_NEAR(PlaneCost({c}), sum, 1e-12);
  // A cluster transformed in closed form equals the cluster of the transformed points.
  const Rigid3d t = RandomPose(&rng, 3, 40);
  PointCluster direct;
  for (const auto& p : pts) direct.Add(t * p);
  const PointCluster closed = c.Transformed(t);
  EXPECT_LT((closed.s - direct.s).norm(), 1e-10);
  EXPECT_LT((closed.p - direct.p).norm(), 1e-9);
}

TEST(PlaneCost, GradientAndHessianMatchNumericDifferences) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0, 1);
  for (int trial = 0; trial < 5; ++trial) {
    // Three scans seeing a noisy, slightly curved plane from different (random) poses.
    std::vector<PointCluster> local(3);
    std::vector<Rigid3d> poses;
    for (int j = 0; j < 3; ++j) {
      const Rigid3d world_from_scan = RandomPose(&rng, 2.0, 20);
      poses.push_back(world_from_scan);
      for (int i = 0; i < 40; ++i) {
        const Eigen::Vector3d w(2 * n(rng), 2 * n(rng), 0.05 * n(rng) + 0.02 * (i % 3));
        local[j].Add(world_from_scan.Inverse() * w);
      }
    }
    auto world = [&](const std::vector<Rigid3d>& p) {
      std::vector<PointCluster> out;
      for (int j = 0; j < 3; ++j) out.push_back(local[j].Transformed(p[j]));
      return out;
    };
    const PlaneCostDerivatives d = PlaneCostWithDerivatives(world(poses));
    // f(delta) = cost with every scan j perturbed by its slice of delta, as the LM's model uses it.
    auto f = [&](const Eigen::Matrix<double, 18, 1>& delta) {
      std::vector<Rigid3d> p = poses;
      for (int j = 0; j < 3; ++j) p[j] = Perturb(poses[j], delta.segment<6>(6 * j));
      return PlaneCost(world(p));
    };
    // The gradient is the cost's 1 x 18 Jacobian.
    Eigen::MatrixXd gradient(1, 18);
    for (int x = 0; x < 18; ++x) gradient(0, x) = d.gradient[x / 6][x % 6];
    const auto cost_of = [&](const Eigen::VectorXd& delta) {
      return Eigen::VectorXd::Constant(1, f(Eigen::Matrix<double, 18, 1>(delta)));
    };
    EXPECT_TRUE(testing::JacobianMatchesNumeric(gradient, cost_of)) << "trial " << trial;
    const double h2 = 1e-4;
    for (int x = 0; x < 18; ++x) {
      // Second differences along pairs of directions: the Hessian of the second-order model.
      for (int y = 0; y < 18; ++y) {
        Eigen::Matrix<double, 18, 1> a = Eigen::Matrix<double, 18, 1>::Zero(), b = a;
        a[x] = h2;
        b[y] = h2;
        const double numeric_h = (f(a + b) - f(a - b) - f(b - a) + f(-a - b)) / (4 * h2 * h2);
        const double analytic = d.HessianBlock(x / 6, y / 6)(x % 6, y % 6);
        EXPECT_NEAR(analytic, numeric_h, 2e-3 * (1 + std::abs(numeric_h))) << "trial " << trial << " H " << x << "," << y;
      }
    }
  }
}

std::vector<std::vector<Eigen::Vector3d>> LoadScans(const Dataset& d, double max_range) {
  std::vector<std::vector<Eigen::Vector3d>> scans;
  for (const LidarFrame& f : d.lidar_frames) {
    std::vector<Eigen::Vector3d> pts;
    for (const LidarPoint& p : ReadScan(f.scan_path).points) {
      if (p.Position().norm() < max_range) pts.push_back(p.Position());
    }
    scans.push_back(DownsampleVoxelGrid(pts, 0.1));
  }
  return scans;
}

// A simulated street of `frames` (tiny images: only the scans are used), loaded with every frame.
Dataset SimulateStreetScans(const std::string& dir, int frames, double drift_m, double drift_deg, uint32_t seed) {
  SimulatorOptions o;
  o.frames = frames;
  o.width = 64, o.height = 48;
  o.lidar_drift_m = drift_m, o.lidar_drift_deg = drift_deg;
  o.seed = seed;
  Simulate(o, dir);
  DatasetLoadOptions load;
  load.select_keyframes = false;
  load.validate_images = false;
  return LoadDataset(dir, load);
}

TEST(LidarBA, RefusesOptionsThatFailTheirCheckAndMismatchedInputs) {
  const std::vector<std::vector<Eigen::Vector3d>> scans(2, std::vector<Eigen::Vector3d>(10, Eigen::Vector3d::Ones()));
  LidarBAOptions bad;
  bad.max_lm_iterations = 0;
  EXPECT_THROW(RunLidarBA(scans, std::vector<Rigid3d>(2), bad), std::invalid_argument);
  EXPECT_THROW(RunLidarBA(scans, std::vector<Rigid3d>(3), LidarBAOptions()), std::invalid_argument);
}

// A drifting street placed 1 km and 5 km from the world origin (a long drive's later chunks, UTM
// coordinates) is adjusted as well as at the origin. In world coordinates there the clusters'
// covariances cancel large terms and rotations about the origin swamp the normal equations: the
// chunks of a 2,000-frame drive fell apart past frame 700 (350 m) this way.
TEST(LidarBA, AccuracyDoesNotDependOnWhereTheOriginIs) {
  testing::TempDir dir;
  const Dataset d = SimulateStreetScans(dir / "sim", 40, 0.01, 0.05, 5);
  const auto& gt = d.ground_truth->world_from_lidar;
  std::vector<Rigid3d> initial;
  for (const LidarFrame& f : d.lidar_frames) initial.push_back(f.world_from_lidar);
  const auto scans = LoadScans(d, 40);
  // Frame-to-frame error against the truth's relative motion, median over the drive (m).
  auto frame_to_frame = [&](const std::vector<Rigid3d>& poses) {
    std::vector<double> e;
    for (size_t j = 1; j < poses.size(); ++j) {
      e.push_back(TranslationDifference(poses[j - 1].Inverse() * poses[j], gt[j - 1].Inverse() * gt[j]));
    }
    std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
    return e[e.size() / 2];
  };
  const LidarBAResult near = RunLidarBA(scans, initial, LidarBAOptions());
  ASSERT_TRUE(near.optimised);
  const double near_error = frame_to_frame(near.world_from_scan);
  EXPECT_LT(near_error, 0.5 * frame_to_frame(initial));
  for (const Eigen::Vector3d& offset : {Eigen::Vector3d(1000, 0, 0), Eigen::Vector3d(3000, -4000, 30)}) {
    std::vector<Rigid3d> far = initial;
    for (Rigid3d& p : far) p.translation += offset;
    const LidarBAResult r = RunLidarBA(scans, far, LidarBAOptions());
    ASSERT_TRUE(r.optimised);
    EXPECT_LT(frame_to_frame(r.world_from_scan), 1.1 * near_error + 2e-4) << offset.transpose();
    // The same result, shifted: every pose within a millimetre of the one adjusted at the origin.
    double worst = 0;
    for (size_t j = 0; j < far.size(); ++j) {
      worst = std::max(worst, (r.world_from_scan[j].translation - offset - near.world_from_scan[j].translation).norm());
    }
    EXPECT_LT(worst, 1e-3) << offset.transpose();
  }
}

// Past LidarBAOptions::dense_max_scans the normal equations are block-sparse: the same steps up to
// rounding, so the same poses as the dense solve (here forced sparse on a 100-scan street, longer
// than twice the 40 m range, so that the band and its envelope change between outer iterations).
TEST(LidarBA, SparseNormalEquationsGiveTheDenseResult) {
  testing::TempDir dir;
  const Dataset d = SimulateStreetScans(dir / "sim", 100, 0.002, 0.01, 5);
  std::vector<Rigid3d> initial;
  for (const LidarFrame& f : d.lidar_frames) initial.push_back(f.world_from_lidar);
  const auto scans = LoadScans(d, 40);
  const LidarBAResult dense = RunLidarBA(scans, initial, LidarBAOptions());
  LidarBAOptions sparse_options;
  sparse_options.dense_max_scans = 0;
  const LidarBAResult sparse = RunLidarBA(scans, initial, sparse_options);
  ASSERT_TRUE(dense.optimised);
  ASSERT_TRUE(sparse.optimised);
  EXPECT_EQ(sparse.fixed_scans, dense.fixed_scans);
  // Rounding apart, the same steps: the same accepted steps, the same cost.
  EXPECT_EQ(sparse.lm_iterations, dense.lm_iterations);
  EXPECT_NEAR(sparse.final_cost, dense.final_cost, 1e-9 * dense.final_cost);
  double worst_m = 0, worst_deg = 0;
  for (size_t j = 0; j < initial.size(); ++j) {
    worst_m = std::max(worst_m, TranslationDifference(sparse.world_from_scan[j], dense.world_from_scan[j]));
    worst_deg = std::max(worst_deg, RotationDifferenceDeg(sparse.world_from_scan[j].rotation, dense.world_from_scan[j].rotation));
  }
  EXPECT_LT(worst_m, 1e-5);
  EXPECT_LT(worst_deg, 1e-4);
  // And the input was far from it: the comparison is of adjusted poses.
  EXPECT_GT(TranslationDifference(initial.back(), dense.world_from_scan.back()), 0.01);  // measured 2.5 cm
}

TEST(LidarBA, RecoversPerturbedSimulatedPoses) {
  testing::TempDir dir;
  const Dataset d = SimulateStreetScans(dir / "sim", 12, 0, 0, SimulatorOptions().seed);
  const auto& gt = d.ground_truth->world_from_lidar;
  std::mt19937 rng(4);
  std::vector<Rigid3d> initial = gt;
  for (size_t j = 1; j < initial.size(); ++j) initial[j] = initial[j] * RandomPose(&rng, 0.05 / std::sqrt(3.0), 0.5);
  const auto scans = LoadScans(d, 40);
  // The same scans 500 m from the world origin (a long drive): the result must not depend on where
  // the origin is (the degeneracy test once looked at rotations about the origin and held every
  // scan that far out).
  std::vector<Rigid3d> far = initial;
  for (Rigid3d& p : far) p.translation += Eigen::Vector3d(500, -300, 20);
  const LidarBAResult r_far = RunLidarBA(scans, far, LidarBAOptions());
  ASSERT_TRUE(r_far.optimised);
  EXPECT_TRUE(r_far.fixed_scans.empty()) << r_far.fixed_scans.size() << " scans held";
  const LidarBAResult r = RunLidarBA(scans, initial, LidarBAOptions());
  ASSERT_TRUE(r.optimised) << (r.warnings.empty() ? "" : r.warnings[0]);
  EXPECT_TRUE(r.fixed_scans.empty());
  for (size_t j = 1; j < gt.size(); ++j) {
    const Rigid3d near_rel = r.world_from_scan[0].Inverse() * r.world_from_scan[j];
    const Rigid3d far_rel = r_far.world_from_scan[0].Inverse() * r_far.world_from_scan[j];
    EXPECT_LT(TranslationDifference(near_rel, far_rel), 2e-3) << j;
  }
  EXPECT_LT(r.final_cost, r.initial_cost);
  std::vector<double> t_err, r_err;
  for (size_t j = 1; j < gt.size(); ++j) {
    // Gauge: compare poses relative to the first scan.
    const Rigid3d est = r.world_from_scan[0].Inverse() * r.world_from_scan[j];
    const Rigid3d truth = gt[0].Inverse() * gt[j];
    t_err.push_back(TranslationDifference(est, truth));
    r_err.push_back(RotationDifferenceDeg(est.rotation, truth.rotation));
  }
  std::sort(t_err.begin(), t_err.end());
  std::sort(r_err.begin(), r_err.end());
  EXPECT_LT(t_err[t_err.size() / 2], 0.01);
  EXPECT_LT(r_err[r_err.size() / 2], 0.05);
  // The merged map is as thin as the range noise (1.5 cm; voxel-grid averaging thins it further).
  EXPECT_LT(r.final_thickness, 0.015);
  EXPECT_LT(r.final_thickness, 0.7 * r.initial_thickness);
}

// The runaway guard, through its threshold: with lidar.max_scan_move_m below the corrections the
// BA makes (the inputs are 5 cm off), the scans it would move that far keep their input poses
// exactly, the BA says so, and the others are still adjusted. (A real slide, a group of scans
// walking kilometres along a direction they leave free, is the livox loop with 3 cm / 0.15 deg
// of drift per frame: BENCHMARKS.md, "A loop through the hierarchy".)
TEST(LidarBA, AScanMovedPastTheLimitKeepsItsInputPose) {
  testing::TempDir dir;
  const Dataset d = SimulateStreetScans(dir / "sim", 12, 0, 0, SimulatorOptions().seed);
  std::mt19937 rng(4);
  std::vector<Rigid3d> initial = d.ground_truth->world_from_lidar;
  for (size_t j = 1; j < initial.size(); ++j) initial[j] = initial[j] * RandomPose(&rng, 0.05 / std::sqrt(3.0), 0.5);
  const auto scans = LoadScans(d, 40);
  const LidarBAResult free_run = RunLidarBA(scans, initial, LidarBAOptions());
  ASSERT_TRUE(free_run.optimised);
  std::vector<double> moved;
  for (size_t j = 1; j < initial.size(); ++j) moved.push_back(TranslationDifference(free_run.world_from_scan[j], initial[j]));
  std::vector<double> sorted = moved;
  std::sort(sorted.begin(), sorted.end());
  LidarBAOptions o;
  o.max_scan_move_m = sorted[sorted.size() / 2] + 1e-3;  // about half the scans past it
  const LidarBAResult r = RunLidarBA(scans, initial, o);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.front().find("moved past lidar.max_scan_move_m"), std::string::npos) << r.warnings.front();
  size_t held = 0;
  for (size_t j = 1; j < initial.size(); ++j) {
    const bool is_held = std::find(r.fixed_scans.begin(), r.fixed_scans.end(), static_cast<int>(j)) != r.fixed_scans.end();
    if (is_held) {
      ++held;
      EXPECT_EQ(r.world_from_scan[j].translation, initial[j].translation) << j;
    } else {
      EXPECT_LE(TranslationDifference(r.world_from_scan[j], initial[j]), o.max_scan_move_m) << j;
    }
  }
  EXPECT_GT(held, 0u);
  EXPECT_LT(held, initial.size() - 1);
}

std::vector<std::vector<Eigen::Vector3d>> SyntheticScans(int count, bool corridor) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-10, 10);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<std::vector<Eigen::Vector3d>> scans(count);
  for (int j = 0; j < count; ++j) {
    for (int i = 0; i < 3000; ++i) {
      const double x = u(rng), y = corridor ? u(rng) / 5 : u(rng);
      scans[j].emplace_back(x, y, -1.5 + noise(rng));  // floor
      if (corridor) {
        scans[j].emplace_back(x, 2 + noise(rng), y + 0.5);   // two parallel walls along x
        scans[j].emplace_back(x, -2 + noise(rng), y + 0.5);
      }
    }
  }
  return scans;
}

TEST(LidarBA, DegenerateScenesKeepTheInputPosesWithAWarning) {
  for (bool corridor : {false, true}) {
    const auto scans = SyntheticScans(5, corridor);
    std::vector<Rigid3d> poses(5);
    for (int j = 0; j < 5; ++j) poses[j].translation = Eigen::Vector3d(0.01 * j, 0.002 * j, 0.003 * j);
    const LidarBAResult r = RunLidarBA(scans, poses, LidarBAOptions());
    EXPECT_FALSE(r.optimised) << (corridor ? "corridor" : "single plane");
    ASSERT_FALSE(r.warnings.empty());
    EXPECT_NE(r.warnings.back().find("degenerate"), std::string::npos) << r.warnings.back();
    for (int j = 0; j < 5; ++j) EXPECT_EQ(r.world_from_scan[j].translation, poses[j].translation);
  }
}

TEST(LidarBA, TooFewPlanesKeepTheInputPoses) {
  std::vector<std::vector<Eigen::Vector3d>> scans(3, {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(4, 5, 6)});
  const std::vector<Rigid3d> poses(3);
  const LidarBAResult r = RunLidarBA(scans, poses, LidarBAOptions());
  EXPECT_FALSE(r.optimised);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("plane voxels"), std::string::npos);
}

TEST(CameraPoseUpdate, KeepsEachCameraOnItsNearestLidarFrame) {
  // LiDAR frames at t = 0, 1; cameras at 0.2 (nearest 0) and 0.9 (nearest 1).
  const Rigid3d l0(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0));
  const Rigid3d l1(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(1, 0, 0));
  const Rigid3d l0_new(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0.5, 0));
  const Rigid3d l1_new(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(1, 0, 0));
  const Rigid3d c0(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.2, 0, 1));
  const Rigid3d c1(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ())),
                   Eigen::Vector3d(1 + std::cos(0.1), std::sin(0.1), 0));  // 1 m ahead along LiDAR 1's x
  const auto out = UpdateCameraPoses({0.2, 0.9}, {c0, c1}, {0.0, 1.0}, {l0, l1}, {l0_new, l1_new});
  // Camera 0 moves with LiDAR 0: shifted by (0, 0.5, 0).
  EXPECT_LT((out[0].translation - Eigen::Vector3d(0.2, 0.5, 1)).norm(), 1e-12);
  // Camera 1 sits 1 m ahead of LiDAR 1 along its x; LiDAR 1 turned by 0.2 rad more about z.
  EXPECT_LT((out[1].translation - (Eigen::Vector3d(1, 0, 0) + Eigen::Vector3d(std::cos(0.3), std::sin(0.3), 0))).norm(), 1e-12);
  EXPECT_NEAR(RotationDifferenceDeg(out[1].rotation, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()))), 0, 1e-9);
}

TEST(VisibilityMap, ListsExactlyTheFramesThatSeeAVoxel) {
  // Scan 0 sees points A and B, scan 1 only B, scan 2 only C. Cameras at scan times 0, 1, 2 plus
  // one at 0.45 (nearest to nothing but within a window of scan 0 when the window is 0.5 s).
  const Eigen::Vector3d a(0.2, 0.2, 0.2), b(5.1, 0.1, 0.1), c(-3.3, 2.2, 0.1);
  const std::vector<std::vector<Eigen::Vector3d>> scans = {{a, b}, {b}, {c}};
  const std::vector<Rigid3d> poses(3);
  VisibilityMapOptions o;
  VisibilityMap map(scans, poses, {0, 1, 2}, {0, 0.45, 1, 2}, o);
  EXPECT_EQ(map.CamerasSeeing(a), (std::vector<uint32_t>{0}));
  EXPECT_EQ(map.CamerasSeeing(b), (std::vector<uint32_t>{0, 2}));
  EXPECT_EQ(map.CamerasSeeing(c), (std::vector<uint32_t>{3}));
  EXPECT_EQ(map.ScansSeeing(b), (std::vector<uint32_t>{0, 1}));
  EXPECT_TRUE(map.CamerasSeeing(Eigen::Vector3d(50, 50, 50)).empty());
  o.time_window = 0.5;
  VisibilityMap windowed(scans, poses, {0, 1, 2}, {0, 0.45, 1, 2}, o);
  EXPECT_EQ(windowed.CamerasSeeing(a), (std::vector<uint32_t>{0, 1}));
  // Poses place the points: moving scan 2 by 10 m moves C's voxel.
  std::vector<Rigid3d> moved(3);
  moved[2].translation = Eigen::Vector3d(10, 0, 0);
  VisibilityMap shifted(scans, moved, {0, 1, 2}, {0, 0.45, 1, 2}, VisibilityMapOptions());
  EXPECT_TRUE(shifted.CamerasSeeing(c).empty());
  EXPECT_EQ(shifted.CamerasSeeing(c + Eigen::Vector3d(10, 0, 0)), (std::vector<uint32_t>{3}));
}

}  // namespace
}  // namespace lvba
