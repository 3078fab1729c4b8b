#include "lidar/plane_cost.h"

#include <Eigen/Eigenvalues>

#include "geometry/rigid3.h"

namespace lvba {
namespace {

PointCluster Merge(const std::vector<PointCluster>& clusters) {
  PointCluster total;
  for (const PointCluster& c : clusters) total += c;
  return total;
}

}  // namespace

double PlaneCost(const std::vector<PointCluster>& world_clusters) {
  const PointCluster total = Merge(world_clusters);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(total.Covariance(), Eigen::EigenvaluesOnly);
  return total.n * std::max(0.0, eig.eigenvalues()[0]);
}

// Derivation (lambda = u^T A u; linear and quadratic parts A1, A2 of A(delta)):
//   q_i(delta) = q_i + J_i delta_j + 1/2 [phi]x^2 q_i,   J_i = [-[q_i]x | I],   J_i^T u = [q_i x u; u].
//   u^T A1 u = (2 / N) sum_j delta_j^T (v_j x u; s_j u),  v_j = (P_j - S_j mu^T) u, s_j = u^T (S_j - N_j mu).
//   u^T A2 u = (1 / N) sum_i (u^T J_i delta)^2 - (u^T mu1)^2 + (1 / N) sum_j phi_j^T (sym(u v_j^T) - (u^T v_j) I) phi_j
//   with the first two terms from the clusters: sum_{i in j} (J_i^T u)(J_i^T u)^T =
//   [[u]x P_j [u]x^T, (S_j x u) u^T; u (S_j x u)^T, N_j u u^T], and N mu1 = sum_j (S_j x u; N_j u)^T delta_j.
//   u_k^T A1 u = (1 / N) sum_j delta_j^T g_kj,
//   g_kj = (v_j x u_k + ((P_j - S_j mu^T) u_k) x u;  s_j u_k + (u_k^T (S_j - N_j mu)) u).
//   lambda(delta) ~ lambda + u^T A1 u + u^T A2 u + sum_k (u_k^T A1 u)^2 / (lambda - lambda_k).
// L = N lambda; gradient and Hessian (twice the quadratic part) follow.
PlaneCostDerivatives PlaneCostWithDerivatives(const std::vector<PointCluster>& world_clusters) {
  const size_t m = world_clusters.size();
  const PointCluster total = Merge(world_clusters);
  const double n = total.n;
  const Eigen::Vector3d mu = total.Mean();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(total.Covariance());
  const Eigen::Vector3d lambda = eig.eigenvalues();
  const Eigen::Vector3d u = eig.eigenvectors().col(0);
  PlaneCostDerivatives out;
  out.cost = n * std::max(0.0, lambda[0]);
  out.gradient.assign(m, Eigen::Matrix<double, 6, 1>::Zero());
  out.own.resize(m);
  out.basis.resize(m), out.scaled.resize(m);
  // The coupling's weights: the mean's motion, then the two eigenvector rotations (a zero gap
  // between eigenvalues drops its term rather than dividing by it).
  const double w1 = lambda[0] - lambda[1], w2 = lambda[0] - lambda[2];
  const Eigen::Vector3d weights(-2.0 / n, std::abs(w1) > 1e-15 ? 2.0 / (n * w1) : 0.0,
                                std::abs(w2) > 1e-15 ? 2.0 / (n * w2) : 0.0);  // N * 2 * (1/N^2)
  const Eigen::Matrix3d ux = SkewSymmetric(u);
  for (size_t j = 0; j < m; ++j) {
    const PointCluster& c = world_clusters[j];
    const Eigen::Matrix3d centred = c.p - c.s * mu.transpose();  // P_j - S_j mu^T
    const Eigen::Vector3d v = centred * u;
    const double s = u.dot(c.s - c.n * mu);
    out.gradient[j] << 2 * v.cross(u), 2 * s * u;
    // Block-diagonal parts: (1/N) sum (J^T u)(J^T u)^T and the second-order rotation term.
    Eigen::Matrix<double, 6, 6> own = Eigen::Matrix<double, 6, 6>::Zero();
    const Eigen::Vector3d su = c.s.cross(u);
    own.topLeftCorner<3, 3>() = ux * c.p * ux.transpose();
    own.topRightCorner<3, 3>() = su * u.transpose();
    own.bottomLeftCorner<3, 3>() = u * su.transpose();
    own.bottomRightCorner<3, 3>() = c.n * u * u.transpose();
    const Eigen::Matrix3d uv = u * v.transpose();
    own.topLeftCorner<3, 3>() += 0.5 * (uv + uv.transpose()) - u.dot(v) * Eigen::Matrix3d::Identity();
    out.own[j] = 2.0 * own;  // N * 2 * (1/N) * own
    Eigen::Matrix<double, 6, 3>& basis = out.basis[j];
    basis.col(0) << su, c.n * u;
    for (int k = 1; k <= 2; ++k) {
      const Eigen::Vector3d uk = eig.eigenvectors().col(k);
      basis.col(k) << v.cross(uk) + (centred * uk).cross(u), s * uk + uk.dot(c.s - c.n * mu) * u;
    }
    out.scaled[j] = basis * weights.asDiagonal();
  }
  return out;
}

Eigen::Matrix<double, 6, 6> PlaneCostDerivatives::HessianBlock(size_t a, size_t c) const {
  Eigen::Matrix<double, 6, 6> block = basis[a] * scaled[c].transpose();
  if (a == c) block += own[a];
  return block;
}

}  // namespace lvba
