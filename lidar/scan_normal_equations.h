#pragma once
// The LiDAR BA's Levenberg-Marquardt normal equations H x = -g over the free scans' 6-dof blocks.
// A plane voxel couples only the scans that see it, so along a drive H is banded: a scan shares
// voxels with the scans within the LiDAR's range of it. Small problems keep H dense (Eigen's
// blocked Cholesky is the fastest there); past `dense_max_scans` free scans H is stored by its
// envelope (each block column from the first scan any voxel couples with it down to the diagonal:
// a block's place is found in constant time while the voxels are summed, and a band's Cholesky
// factor fills the envelope anyway) and CHOLMOD's supernodal Cholesky solves, so memory and time
// grow linearly with the drive's length instead of with its square (6N x 6N doubles were 1.1 GB
// at 2,000 scans, per thread). A loop's revisit widens the columns it couples.
//
// Only the upper triangle (block (a, b) with a <= b) is formed and read.

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "lidar/plane_voxel_map.h"

namespace lvba {

class ScanNormalEquations {
 public:
  using Block = Eigen::Matrix<double, 6, 6>;

  // `param[scan]`: the scan's parameter block, or -1 when it is held fixed; blocks are numbered in
  // increasing scan order. The pattern (which blocks exist) holds until the next call.
  void SetPattern(const std::vector<PlaneVoxel>& voxels, const std::vector<int>& param, int free_scans,
                  int dense_max_scans);
  // The same pattern as `other`, with zero values (per-thread partial sums).
  void SharePattern(const ScanNormalEquations& other);

  bool IsSparse() const { return pattern_ != nullptr; }
  // True when `other` has this one's blocks (the same pattern object, or both dense of one size).
  bool SharesPatternWith(const ScanNormalEquations& other) const {
    return free_scans_ == other.free_scans_ && pattern_ == other.pattern_;
  }
  int Dimension() const { return 6 * free_scans_; }
  void SetZero();
  // Block (a, b), a <= b, must be in the pattern (a voxel seen by both scans). Inline: the
  // assembly calls it m (m + 1) / 2 times per voxel of m scans.
  void AddToBlock(int a, int b, const Block& value) {
    if (pattern_ != nullptr) {
      blocks_[BlockIndex(a, b)] += value;
    } else {
      dense_.block<6, 6>(6 * a, 6 * b) += value;
    }
  }
  // this += other's upper triangle (the same pattern); in parallel over columns or blocks.
  void Add(const ScanNormalEquations& other);

  Block DiagonalBlock(int a) const;  // symmetric, both triangles filled
  Eigen::VectorXd Diagonal() const;
  void SetDiagonal(const Eigen::VectorXd& diagonal);
  // H x for the symmetric H.
  Eigen::VectorXd Multiply(const Eigen::VectorXd& x) const;
  // Solves H x = rhs by Cholesky, by LDL^T where H is not positive definite. False when neither
  // factorisation succeeds.
  bool Solve(const Eigen::VectorXd& rhs, Eigen::VectorXd* x);

 private:
  // Block column b holds rows first_row[b] .. b, in that order, from column_start[b].
  struct Pattern {
    std::vector<int> column_start;  // free_scans + 1 entries
    std::vector<int> first_row;     // free_scans entries
  };
  int BlockIndex(int a, int b) const { return pattern_->column_start[b] + (a - pattern_->first_row[b]); }

  int free_scans_ = 0;
  std::shared_ptr<const Pattern> pattern_;  // null: dense
  Eigen::MatrixXd dense_;
  std::vector<Block> blocks_;
  // The factorisations' storage and, when sparse, the analysed pattern, kept while the pattern
  // holds. Not shared between copies' solves: SharePattern and SetPattern reset it.
  struct Solvers;
  std::shared_ptr<Solvers> solvers_;
};

}  // namespace lvba
