#include "visual/direct_solver.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <unordered_map>

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "visual/photometric_cost.h"
#include "visual/pose_manifold.h"
#include "util/parallel_for.h"

namespace lvba {
namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;

// Sparse LDLT of the reduced camera system under whichever ordering factorises it more cheaply.
// AMD is the usual choice, but a long drive's system is banded in the parameters' (time) order
// with wide bands (every frame sees ~75 others through the global scene points), and there AMD's
// greedy minimum degree fills it worse (400 keyframes: 1.39 M against 1.06 M factor entries,
// factorisation 1.7 s against 0.5 s; half of the visual stage). The symbolic analysis gives both
// costs for a fraction of one factorisation, so the choice is made per solve.
template <typename Ordering>
class CountingLDLT : public Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Ordering> {
 public:
  // Multiply-adds of the numeric factorisation: each column's count squared.
  double FactorFlops() const { return this->m_nonZerosPerCol.template cast<double>().squaredNorm(); }
};

class ReducedSystemSolver {
 public:
  void Analyse(const SparseMatrix& h) {
    amd_.analyzePattern(h);
    natural_.analyzePattern(h);
    // A clear margin: where the two are close, AMD (the usual choice) keeps its rounding.
    use_natural_ = natural_.FactorFlops() < 0.5 * amd_.FactorFlops();
  }
  bool Factorize(const SparseMatrix& h) {
    if (use_natural_) return natural_.factorize(h), natural_.info() == Eigen::Success;
    return amd_.factorize(h), amd_.info() == Eigen::Success;
  }
  Eigen::VectorXd Solve(const Eigen::VectorXd& b) const {
    if (use_natural_) return natural_.solve(b);
    return amd_.solve(b);
  }

 private:
  CountingLDLT<Eigen::AMDOrdering<int>> amd_;
  CountingLDLT<Eigen::NaturalOrdering<int>> natural_;
  bool use_natural_ = false;
};

}  // namespace

std::string DirectSolverOptions::Check() const {
  if (max_iterations < 0) return "visual solver: max_iterations must be >= 0";
  if (!(function_tolerance >= 0) || !(gradient_tolerance >= 0) || !(parameter_tolerance >= 0)) {
    return "visual solver: tolerances must be >= 0";
  }
  if (!(initial_radius > 0)) return "visual solver: initial_radius must be > 0";
  return "";
}

namespace {

struct Parameter {
  double* values = nullptr;
  bool pose = false;
  bool constant = false;
  int offset = -1;  // in the tangent vector; -1 when constant
  int ambient() const { return pose ? 7 : 1; }
  int tangent() const { return pose ? 6 : 1; }
};

struct Residual {
  std::unique_ptr<ceres::CostFunction> cost;
  std::unique_ptr<ceres::LossFunction> loss;
  std::vector<int> parameters;
  std::vector<const double*> values;  // the parameters' value pointers, fixed at AddResidualBlock
  const PhotometricCost* photometric = nullptr;
  bool removed = false;
};

// rho(s), rho'(s) of the block's loss (none: s, 1).
void Robust(const ceres::LossFunction* loss, double s, double rho[3]) {
  if (loss == nullptr) {
    rho[0] = s, rho[1] = 1, rho[2] = 0;
    return;
  }
  loss->Evaluate(s, rho);
}

// Photometric blocks over the same four parameters (an image pair) share one 14 x 14 sum.
struct PairGroup {
  std::array<int, 4> parameters;  // reference pose, target pose, eps_ref, eps_target
  std::vector<size_t> residuals;
  PhotometricCost::Matrix14 jtj;  // upper triangle accumulated
  PhotometricCost::Vector14 jtr;
  double cost = 0;
  bool ok = true;
};

}  // namespace

struct DirectProblem::Impl {
  std::vector<Parameter> parameters;
  std::unordered_map<const double*, int> index;
  std::vector<Residual> residuals;

  // Set up by Solve().
  int size = 0;
  std::vector<PairGroup> groups;
  std::vector<size_t> others;  // non-photometric residual ids
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::VectorXd gradient;
  double cost = 0;

  // 1/2 rho(|r|^2) of one block; false when the cost refuses the values.
  bool BlockCost(const Residual& r, double* cost_out) const {
    thread_local std::vector<double> buffer;
    buffer.resize(r.cost->num_residuals());
    if (!r.cost->Evaluate(r.values.data(), buffer.data(), nullptr)) return false;
    double s = 0;
    for (double e : buffer) s += e * e;
    double rho[3];
    Robust(r.loss.get(), s, rho);
    *cost_out = 0.5 * rho[0];
    return true;
  }

  bool Evaluate(double* total) {
    std::vector<double> group_cost(groups.size(), 0.0);
    std::vector<char> ok(groups.size(), 1);
    ParallelFor(static_cast<long>(groups.size()), [&](long g) {
      for (size_t id : groups[g].residuals) {
        double c;
        if (!BlockCost(residuals[id], &c)) {
          ok[g] = 0;
          break;
        }
        group_cost[g] += c;
      }
    });
    double sum = 0;
    for (size_t g = 0; g < groups.size(); ++g) {
      if (!ok[g]) return false;
      sum += group_cost[g];
    }
    for (size_t id : others) {
      double c;
      if (!BlockCost(residuals[id], &c)) return false;
      sum += c;
    }
    *total = sum;
    return true;
  }

  // Adds w * block(a, b) of a block's tangent Hessian (rows of parameter a, columns of b) to the
  // lower triangle of the global matrix (every (a, b) is also added as (b, a), so the lower
  // triangle is complete).
  void AddBlock(int a, int b, const Eigen::Ref<const Eigen::MatrixXd>& block) {
    const Parameter& pa = parameters[a];
    const Parameter& pb = parameters[b];
    if (pa.offset < 0 || pb.offset < 0) return;
    for (int i = 0; i < pa.tangent(); ++i) {
      for (int j = 0; j < pb.tangent(); ++j) {
        const int row = pa.offset + i, col = pb.offset + j;
        if (row >= col) triplets.emplace_back(row, col, block(i, j));
      }
    }
  }

  void AddGradient(int a, const Eigen::Ref<const Eigen::VectorXd>& g) {
    const Parameter& p = parameters[a];
    if (p.offset >= 0) gradient.segment(p.offset, p.tangent()) += g;
  }

  // H (lower triangle, as triplets), gradient and cost at the current values.
  bool Linearize() {
    ParallelFor(static_cast<long>(groups.size()), [&](long g) {
      PairGroup& group = groups[g];
      group.jtj.setZero();
      group.jtr.setZero();
      group.cost = 0;
      group.ok = true;
      PhotometricCost::Matrix14 jtj;
      PhotometricCost::Vector14 jtr;
      for (size_t id : group.residuals) {
        const Residual& r = residuals[id];
        double s;
        if (!r.photometric->NormalEquations(r.values.data(), &jtj, &jtr, &s)) {
          group.ok = false;
          break;
        }
        double rho[3];
        Robust(r.loss.get(), s, rho);
        group.jtj.triangularView<Eigen::Upper>() += rho[1] * jtj;
        group.jtr += rho[1] * jtr;
        group.cost += 0.5 * rho[0];
      }
    });
    triplets.clear();
    gradient.setZero(size);
    cost = 0;
    for (const Parameter& p : parameters) {
      for (int i = 0; i < p.tangent() && p.offset >= 0; ++i) triplets.emplace_back(p.offset + i, p.offset + i, 0.0);
    }
    static constexpr int kColumn[4] = {0, 6, 12, 13};
    static constexpr int kWidth[4] = {6, 6, 1, 1};
    for (PairGroup& group : groups) {
      if (!group.ok) return false;
      cost += group.cost;
      const Eigen::Matrix<double, 14, 14> full = group.jtj.selfadjointView<Eigen::Upper>();
      for (int a = 0; a < 4; ++a) {
        AddGradient(group.parameters[a], group.jtr.segment(kColumn[a], kWidth[a]));
        for (int b = 0; b < 4; ++b) {
          AddBlock(group.parameters[a], group.parameters[b], full.block(kColumn[a], kColumn[b], kWidth[a], kWidth[b]));
        }
      }
    }
    for (size_t id : others) {
      const Residual& r = residuals[id];
      const int m = r.cost->num_residuals();
      std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> ambient(r.parameters.size());
      std::vector<double*> jacobians(r.parameters.size());
      for (size_t k = 0; k < r.parameters.size(); ++k) {
        ambient[k].resize(m, parameters[r.parameters[k]].ambient());
        jacobians[k] = ambient[k].data();
      }
      Eigen::VectorXd e(m);
      if (!r.cost->Evaluate(r.values.data(), e.data(), jacobians.data())) return false;
      double rho[3];
      Robust(r.loss.get(), e.squaredNorm(), rho);
      cost += 0.5 * rho[0];
      std::vector<Eigen::MatrixXd> tangent(r.parameters.size());
      for (size_t k = 0; k < r.parameters.size(); ++k) {
        const Parameter& p = parameters[r.parameters[k]];
        if (p.pose) {
          Eigen::Matrix<double, 7, 6, Eigen::RowMajor> plus;
          CamFromWorldManifold().PlusJacobian(p.values, plus.data());
          tangent[k] = ambient[k] * plus;
        } else {
          tangent[k] = ambient[k];
        }
      }
      for (size_t a = 0; a < r.parameters.size(); ++a) {
        AddGradient(r.parameters[a], rho[1] * tangent[a].transpose() * e);
        for (size_t b = 0; b < r.parameters.size(); ++b) {
          AddBlock(r.parameters[a], r.parameters[b], rho[1] * tangent[a].transpose() * tangent[b]);
        }
      }
    }
    return true;
  }

  std::vector<double> Save() const {
    std::vector<double> x;
    for (const Parameter& p : parameters) {
      if (p.offset >= 0) x.insert(x.end(), p.values, p.values + p.ambient());
    }
    return x;
  }

  void Restore(const std::vector<double>& x) {
    size_t at = 0;
    for (const Parameter& p : parameters) {
      if (p.offset < 0) continue;
      std::copy(x.begin() + at, x.begin() + at + p.ambient(), p.values);
      at += p.ambient();
    }
  }

  void Plus(const Eigen::VectorXd& delta) {
    for (const Parameter& p : parameters) {
      if (p.offset < 0) continue;
      if (p.pose) {
        double out[7];
        CamFromWorldManifold().Plus(p.values, delta.data() + p.offset, out);
        std::copy(out, out + 7, p.values);
      } else {
        p.values[0] += delta[p.offset];
      }
    }
  }
};

DirectProblem::DirectProblem() : impl_(std::make_unique<Impl>()) {}
DirectProblem::~DirectProblem() = default;

void DirectProblem::AddParameterBlock(double* values, bool pose) {
  if (impl_->index.count(values)) return;
  impl_->index[values] = static_cast<int>(impl_->parameters.size());
  Parameter p;
  p.values = values;
  p.pose = pose;
  impl_->parameters.push_back(p);
}

bool DirectProblem::HasParameterBlock(const double* values) const { return impl_->index.count(values) > 0; }

void DirectProblem::SetParameterBlockConstant(const double* values) {
  impl_->parameters.at(impl_->index.at(values)).constant = true;
}

size_t DirectProblem::AddResidualBlock(ceres::CostFunction* cost, ceres::LossFunction* loss,
                                       const std::vector<double*>& blocks) {
  Residual r;
  r.cost.reset(cost);
  r.loss.reset(loss);
  for (double* b : blocks) r.parameters.push_back(impl_->index.at(b)), r.values.push_back(b);
  r.photometric = dynamic_cast<const PhotometricCost*>(cost);
  impl_->residuals.push_back(std::move(r));
  return impl_->residuals.size() - 1;
}

void DirectProblem::RemoveResidualBlock(size_t id) { impl_->residuals.at(id).removed = true; }

double DirectProblem::ResidualBlockCost(size_t id) const {
  double c = 0;
  return impl_->BlockCost(impl_->residuals.at(id), &c) ? c : std::numeric_limits<double>::infinity();
}

DirectSolverSummary DirectProblem::Solve(const DirectSolverOptions& options) {
  Impl& s = *impl_;
  s.size = 0;
  for (Parameter& p : s.parameters) {
    p.offset = p.constant ? -1 : s.size;
    if (!p.constant) s.size += p.tangent();
  }
  s.groups.clear();
  s.others.clear();
  std::map<std::array<int, 4>, size_t> group_of;
  for (size_t id = 0; id < s.residuals.size(); ++id) {
    const Residual& r = s.residuals[id];
    if (r.removed) continue;
    if (r.photometric == nullptr) {
      s.others.push_back(id);
      continue;
    }
    const std::array<int, 4> key = {r.parameters[0], r.parameters[1], r.parameters[2], r.parameters[3]};
    auto [it, added] = group_of.emplace(key, s.groups.size());
    if (added) s.groups.push_back(PairGroup{key, {}, {}, {}, 0, true});
    s.groups[it->second].residuals.push_back(id);
  }

  DirectSolverSummary summary;
  if (!s.Linearize()) {
    s.Evaluate(&summary.initial_cost);
    summary.final_cost = summary.initial_cost;
    return summary;
  }
  summary.initial_cost = summary.final_cost = s.cost;
  if (s.size == 0) return summary;

  Eigen::SparseMatrix<double> h(s.size, s.size);
  ReducedSystemSolver solver;
  bool analysed = false;
  double radius = options.initial_radius, decrease_factor = 2.0;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    if (s.gradient.lpNorm<Eigen::Infinity>() <= options.gradient_tolerance) break;
    h.setFromTriplets(s.triplets.begin(), s.triplets.end());
    const Eigen::VectorXd diagonal = h.diagonal();
    Eigen::SparseMatrix<double> damped = h;
    for (int i = 0; i < s.size; ++i) damped.coeffRef(i, i) += std::clamp(diagonal[i], 1e-6, 1e32) / radius;
    if (!analysed) solver.Analyse(damped), analysed = true;
    bool solved = solver.Factorize(damped);
    ++summary.iterations;
    Eigen::VectorXd delta;
    if (solved) {
      delta = solver.Solve(-s.gradient);
      solved = delta.allFinite();
    }
    double model_decrease = 0;
    std::vector<double> saved;
    double new_cost = 0;
    bool evaluated = false;
    if (solved) {
      saved = s.Save();
      const double x_norm = Eigen::Map<const Eigen::VectorXd>(saved.data(), saved.size()).norm();
      if (delta.norm() <= options.parameter_tolerance * (x_norm + options.parameter_tolerance)) break;
      model_decrease = -(s.gradient.dot(delta) + 0.5 * delta.dot(h.selfadjointView<Eigen::Lower>() * delta));
      s.Plus(delta);
      evaluated = s.Evaluate(&new_cost);
    }
    const double gain = evaluated && model_decrease > 0 ? (s.cost - new_cost) / model_decrease : -1.0;
    if (gain > 1e-3) {
      const double relative = (s.cost - new_cost) / std::max(s.cost, 1e-300);
      ++summary.successful_steps;
      radius = std::min(1e16, radius / std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * gain - 1.0, 3)));
      decrease_factor = 2.0;
      if (!s.Linearize()) break;  // cannot happen: the values were just evaluated
      summary.final_cost = s.cost;
      if (relative <= options.function_tolerance) break;
    } else {
      if (!saved.empty()) s.Restore(saved);
      radius /= decrease_factor;
      decrease_factor *= 2.0;
      if (radius < 1e-32) break;
    }
  }
  summary.final_cost = s.cost;
  return summary;
}

Eigen::MatrixXd DirectProblem::TangentCovariance(const double* values) {
  Impl& s = *impl_;
  auto it = s.index.find(values);
  if (it == s.index.end() || s.size == 0) return {};
  const Parameter& p = s.parameters[it->second];
  if (p.offset < 0 || !s.Linearize()) return {};
  Eigen::SparseMatrix<double> h(s.size, s.size);
  h.setFromTriplets(s.triplets.begin(), s.triplets.end());
  ReducedSystemSolver solver;
  solver.Analyse(h);
  if (!solver.Factorize(h)) return {};
  Eigen::MatrixXd covariance(p.tangent(), p.tangent());
  for (int k = 0; k < p.tangent(); ++k) {
    const Eigen::VectorXd column = solver.Solve(Eigen::VectorXd::Unit(s.size, p.offset + k));
    if (!column.allFinite()) return {};
    covariance.col(k) = column.segment(p.offset, p.tangent());
  }
  return covariance;
}

}  // namespace lvba
