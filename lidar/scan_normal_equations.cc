#include "lidar/scan_normal_equations.h"

#include <algorithm>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>

#include "util/parallel_for.h"

namespace lvba {

struct ScanNormalEquations::Solvers {
  // Dense: the factorisation's storage is kept between solves (a 2400 x 2400 matrix per attempt
  // was a fifth of the stage).
  Eigen::LLT<Eigen::MatrixXd, Eigen::Upper> dense_llt;
  // The upper triangle of H over scalars: per scalar column 6 b + j, the rows of column b's blocks,
  // of its diagonal block only those up to the diagonal. Values are refilled before each solve.
  Eigen::SparseMatrix<double> matrix;
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Upper> llt;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper> ldlt;
  bool sparse_built = false, llt_analysed = false, ldlt_analysed = false;
};

void ScanNormalEquations::SetPattern(const std::vector<PlaneVoxel>& voxels, const std::vector<int>& param, int free_scans,
                                     int dense_max_scans) {
  free_scans_ = free_scans;
  solvers_.reset();
  blocks_.clear();
  dense_.resize(0, 0);
  if (free_scans <= dense_max_scans) {
    pattern_.reset();
    return;
  }
  auto pattern = std::make_shared<Pattern>();
  pattern->first_row.resize(free_scans);
  for (int b = 0; b < free_scans; ++b) pattern->first_row[b] = b;
  for (const PlaneVoxel& voxel : voxels) {
    int first = -1;  // the voxel's lowest free scan: scans are sorted and param increases with them
    for (uint32_t scan : voxel.scans) {
      const int p = param[scan];
      if (p < 0) continue;
      if (first < 0) first = p;
      pattern->first_row[p] = std::min(pattern->first_row[p], first);
    }
  }
  pattern->column_start.assign(free_scans + 1, 0);
  for (int b = 0; b < free_scans; ++b) {
    pattern->column_start[b + 1] = pattern->column_start[b] + (b - pattern->first_row[b] + 1);
  }
  pattern_ = std::move(pattern);
}

void ScanNormalEquations::SharePattern(const ScanNormalEquations& other) {
  free_scans_ = other.free_scans_;
  pattern_ = other.pattern_;
  solvers_.reset();
  blocks_.clear();
  dense_.resize(0, 0);
}

void ScanNormalEquations::SetZero() {
  if (IsSparse()) {
    blocks_.assign(pattern_->column_start.back(), Block::Zero());
  } else {
    dense_.setZero(Dimension(), Dimension());
  }
}

void ScanNormalEquations::Add(const ScanNormalEquations& other) {
  if (IsSparse()) {
    ParallelFor(static_cast<long>(blocks_.size()), [&](long i) { blocks_[i] += other.blocks_[i]; }, 256);
  } else {
    ParallelFor(Dimension(), [&](long c) { dense_.col(c).head(c + 1) += other.dense_.col(c).head(c + 1); }, 64);
  }
}

ScanNormalEquations::Block ScanNormalEquations::DiagonalBlock(int a) const {
  const Block upper = IsSparse() ? blocks_[pattern_->column_start[a + 1] - 1] : Block(dense_.block<6, 6>(6 * a, 6 * a));
  return upper.selfadjointView<Eigen::Upper>();
}

Eigen::VectorXd ScanNormalEquations::Diagonal() const {
  if (!IsSparse()) return dense_.diagonal();
  Eigen::VectorXd d(Dimension());
  for (int b = 0; b < free_scans_; ++b) d.segment<6>(6 * b) = blocks_[pattern_->column_start[b + 1] - 1].diagonal();
  return d;
}

void ScanNormalEquations::SetDiagonal(const Eigen::VectorXd& d) {
  if (!IsSparse()) {
    dense_.diagonal() = d;
    return;
  }
  for (int b = 0; b < free_scans_; ++b) blocks_[pattern_->column_start[b + 1] - 1].diagonal() = d.segment<6>(6 * b);
}

Eigen::VectorXd ScanNormalEquations::Multiply(const Eigen::VectorXd& x) const {
  if (!IsSparse()) return dense_.selfadjointView<Eigen::Upper>() * x;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(Dimension());
  for (int b = 0; b < free_scans_; ++b) {
    for (int k = pattern_->column_start[b]; k < pattern_->column_start[b + 1]; ++k) {
      const int a = pattern_->first_row[b] + (k - pattern_->column_start[b]);
      if (a == b) {
        y.segment<6>(6 * b) += blocks_[k].selfadjointView<Eigen::Upper>() * x.segment<6>(6 * b);
      } else {
        y.segment<6>(6 * a) += blocks_[k] * x.segment<6>(6 * b);
        y.segment<6>(6 * b) += blocks_[k].transpose() * x.segment<6>(6 * a);
      }
    }
  }
  return y;
}

bool ScanNormalEquations::Solve(const Eigen::VectorXd& rhs, Eigen::VectorXd* x) {
  if (!IsSparse()) {
    // The blocked Cholesky is far faster than the (unblocked) LDLT, which takes over where the
    // damped matrix is still indefinite.
    if (solvers_ == nullptr) solvers_ = std::make_shared<Solvers>();
    Eigen::LLT<Eigen::MatrixXd, Eigen::Upper>& llt = solvers_->dense_llt;
    llt.compute(dense_);
    if (llt.info() == Eigen::Success) {
      *x = llt.solve(rhs);
      return true;
    }
    Eigen::LDLT<Eigen::MatrixXd, Eigen::Upper> ldlt(dense_);
    if (ldlt.info() != Eigen::Success) return false;
    *x = ldlt.solve(rhs);
    return true;
  }
  const Pattern& p = *pattern_;
  if (solvers_ == nullptr) solvers_ = std::make_shared<Solvers>();
  Solvers& s = *solvers_;
  const auto row_of = [&](int b, int k) { return p.first_row[b] + (k - p.column_start[b]); };
  if (!s.sparse_built) {
    const int n = Dimension();
    std::vector<Eigen::Triplet<double>> entries;
    for (int b = 0; b < free_scans_; ++b) {
      for (int k = p.column_start[b]; k < p.column_start[b + 1]; ++k) {
        const int a = row_of(b, k);
        for (int j = 0; j < 6; ++j) {
          for (int i = 0; i < (a == b ? j + 1 : 6); ++i) entries.emplace_back(6 * a + i, 6 * b + j, 0.0);
        }
      }
    }
    s.matrix.resize(n, n);
    s.matrix.setFromTriplets(entries.begin(), entries.end());
    // The refill below writes one value per entry: an entry dropped or merged would shift them all.
    if (s.matrix.nonZeros() != static_cast<Eigen::Index>(entries.size())) {
      throw std::logic_error("ScanNormalEquations: the sparse pattern lost entries");
    }
    s.sparse_built = true;
  }
  // Column-major storage lists column 6 b + j's rows in block order, so the values are refilled
  // by scalar column, then block, then row in the block.
  double* value = s.matrix.valuePtr();
  for (int b = 0; b < free_scans_; ++b) {
    for (int j = 0; j < 6; ++j) {
      for (int k = p.column_start[b]; k < p.column_start[b + 1]; ++k) {
        for (int i = 0; i < (row_of(b, k) == b ? j + 1 : 6); ++i) *value++ = blocks_[k](i, j);
      }
    }
  }
  if (!s.llt_analysed) {
    s.llt.cholmod().print = 0;  // a matrix that is not positive definite is handled below, not printed
    s.llt.analyzePattern(s.matrix);
    s.llt_analysed = true;
  }
  s.llt.factorize(s.matrix);
  if (s.llt.info() == Eigen::Success) {
    *x = s.llt.solve(rhs);
    return true;
  }
  if (!s.ldlt_analysed) s.ldlt.analyzePattern(s.matrix), s.ldlt_analysed = true;
  s.ldlt.factorize(s.matrix);
  if (s.ldlt.info() != Eigen::Success) return false;
  *x = s.ldlt.solve(rhs);
  return true;
}

}  // namespace lvba
