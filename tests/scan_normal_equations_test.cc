// The LiDAR BA's normal equations: the block-sparse form must be the dense one with the blocks no
// voxel couples left out, in every operation the LM uses (sums per thread, diagonal, damping,
// product, solve).

#include <gtest/gtest.h>

#include <random>

#include "lidar/scan_normal_equations.h"

namespace lvba {
namespace {

// Voxels seen by runs of consecutive scans, as along a drive; scan 3 is held fixed.
std::vector<PlaneVoxel> BandedVoxels(int scans, std::vector<int>* param, int* free_scans) {
  std::vector<PlaneVoxel> voxels;
  std::mt19937 rng(7);
  for (int v = 0; v < 3 * scans; ++v) {
    PlaneVoxel voxel;
    const int first = static_cast<int>(rng() % scans), length = 2 + static_cast<int>(rng() % 5);
    for (int s = first; s < std::min(scans, first + length); ++s) voxel.scans.push_back(static_cast<uint32_t>(s));
    voxels.push_back(voxel);
  }
  param->assign(scans, -1);
  *free_scans = 0;
  for (int s = 0; s < scans; ++s) {
    if (s != 3) (*param)[s] = (*free_scans)++;
  }
  return voxels;
}

// Adds random blocks for every pair a <= b that a voxel couples, to both forms; returns the dense
// symmetric matrix they make (plus a diagonal that makes it positive definite).
Eigen::MatrixXd FillBoth(const std::vector<PlaneVoxel>& voxels, const std::vector<int>& param, int free_scans,
                         ScanNormalEquations* dense, ScanNormalEquations* sparse, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd full = Eigen::MatrixXd::Zero(6 * free_scans, 6 * free_scans);
  for (const PlaneVoxel& voxel : voxels) {
    for (size_t i = 0; i < voxel.scans.size(); ++i) {
      for (size_t j = i; j < voxel.scans.size(); ++j) {
        const int a = param[voxel.scans[i]], b = param[voxel.scans[j]];
        if (a < 0 || b < 0) continue;
        ScanNormalEquations::Block block = ScanNormalEquations::Block::NullaryExpr([&] { return normal(rng); });
        if (a == b) block = (block + block.transpose()).eval();
        dense->AddToBlock(a, b, block);
        sparse->AddToBlock(a, b, block);
        full.block<6, 6>(6 * a, 6 * b) += block;
        if (a != b) full.block<6, 6>(6 * b, 6 * a) += block.transpose();
      }
    }
  }
  return full;
}

TEST(ScanNormalEquations, SparseFormIsTheDenseOne) {
  std::vector<int> param;
  int free_scans = 0;
  const std::vector<PlaneVoxel> voxels = BandedVoxels(40, &param, &free_scans);
  ScanNormalEquations dense, sparse;
  dense.SetPattern(voxels, param, free_scans, free_scans);
  sparse.SetPattern(voxels, param, free_scans, 0);
  ASSERT_FALSE(dense.IsSparse());
  ASSERT_TRUE(sparse.IsSparse());
  dense.SetZero();
  sparse.SetZero();
  Eigen::MatrixXd full = FillBoth(voxels, param, free_scans, &dense, &sparse, 1);
  // A second thread's partial sums, added as the assembly adds them.
  ScanNormalEquations dense2, sparse2;
  dense2.SharePattern(dense);
  sparse2.SharePattern(sparse);
  dense2.SetZero();
  sparse2.SetZero();
  full += FillBoth(voxels, param, free_scans, &dense2, &sparse2, 2);
  dense.Add(dense2);
  sparse.Add(sparse2);

  // Positive definite by a dominant diagonal, set through the damping path.
  const Eigen::VectorXd diagonal = dense.Diagonal();
  EXPECT_LT((sparse.Diagonal() - diagonal).norm(), 1e-12);
  const Eigen::VectorXd damped = diagonal.array().abs() + 500.0;
  dense.SetDiagonal(damped);
  sparse.SetDiagonal(damped);
  full.diagonal() = damped;
  for (int a = 0; a < free_scans; ++a) {
    EXPECT_LT((sparse.DiagonalBlock(a) - full.block<6, 6>(6 * a, 6 * a)).norm(), 1e-12) << a;
  }
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  const Eigen::VectorXd x = Eigen::VectorXd::NullaryExpr(6 * free_scans, [&] { return normal(rng); });
  EXPECT_LT((dense.Multiply(x) - full * x).norm(), 1e-9 * (full * x).norm());
  EXPECT_LT((sparse.Multiply(x) - full * x).norm(), 1e-9 * (full * x).norm());
  Eigen::VectorXd dense_x, sparse_x;
  ASSERT_TRUE(dense.Solve(full * x, &dense_x));
  ASSERT_TRUE(sparse.Solve(full * x, &sparse_x));
  EXPECT_LT((dense_x - x).norm(), 1e-9 * x.norm());
  EXPECT_LT((sparse_x - x).norm(), 1e-9 * x.norm());
  // Refilled values are used by the next solve (the analysed pattern is kept).
  sparse.SetDiagonal(damped * 2);
  full.diagonal() = damped * 2;
  ASSERT_TRUE(sparse.Solve(full * x, &sparse_x));
  EXPECT_LT((sparse_x - x).norm(), 1e-9 * x.norm());

  // An indefinite matrix: Cholesky fails, LDL^T solves.
  full.diagonal() = -damped;
  sparse.SetDiagonal(-damped);
  ASSERT_TRUE(sparse.Solve(full * x, &sparse_x));
  EXPECT_LT((full * sparse_x - full * x).norm(), 1e-8 * (full * x).norm());
}

// The LiDAR BA keeps per-thread partial sums between iterations and re-shares the pattern only when
// it changed: a new outer iteration's voxels give a new pattern of the same size, whose blocks lie
// elsewhere (an 800-scan drive crashed on the old pattern's indices).
TEST(ScanNormalEquations, ANewPatternOfTheSameSizeIsNotShared) {
  std::vector<int> param;
  int free_scans = 0;
  std::vector<PlaneVoxel> voxels = BandedVoxels(40, &param, &free_scans);
  ScanNormalEquations h, partial;
  h.SetPattern(voxels, param, free_scans, 0);
  partial.SharePattern(h);
  EXPECT_TRUE(partial.SharesPatternWith(h));
  voxels.resize(voxels.size() / 2);  // fewer couplings, the same scans
  h.SetPattern(voxels, param, free_scans, 0);
  EXPECT_EQ(partial.Dimension(), h.Dimension());
  EXPECT_FALSE(partial.SharesPatternWith(h));
  // Dense ones of one size share their (implicit) pattern.
  ScanNormalEquations a, b;
  a.SetPattern(voxels, param, free_scans, free_scans);
  b.SharePattern(a);
  EXPECT_TRUE(b.SharesPatternWith(a));
}

}  // namespace
}  // namespace lvba
