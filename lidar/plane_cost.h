#pragma once
// The BALM2 plane cost of one voxel and its exact derivatives (paper Sec. II-B; BALM2, Liu et al.).
// A voxel holds world-frame clusters of the points each scan put into it. With the merged cluster
// (N, S, P), mean mu = S / N and covariance A = P / N - mu mu^T, the cost is
//     L = N * lambda_min(A) = sum_i (u^T (q_i - mu))^2,
// the squared point-to-plane distances to the best plane (u: eigenvector of lambda_min).
// Each scan j's pose is perturbed on the left, q <- Exp(phi_j) q + rho_j, delta_j = (phi_j, rho_j).
// The gradient and Hessian below are exact to second order, including the eigenvector-
// perturbation term sum_k (u_k^T dA u)^2 / (lambda_min - lambda_k); derivation in the .cc.

#include <vector>

#include <Eigen/Core>

#include "lidar/point_cluster.h"

namespace lvba {

struct PlaneCostDerivatives {
  double cost = 0;
  std::vector<Eigen::Matrix<double, 6, 1>> gradient;  // per scan in the voxel
  // The 6x6 Hessian block between the voxel's scans a and b. The Hessian is block-diagonal plus
  // rank 3 (the mean's motion and the two eigenvector-rotation terms), so it is kept in that form
  // and blocks are formed on demand: a voxel seen by m scans would otherwise allocate m^2 blocks.
  Eigen::Matrix<double, 6, 6> HessianBlock(size_t a, size_t b) const;

  std::vector<Eigen::Matrix<double, 6, 6>> own;  // block-diagonal part, per scan
  // Rank-3 part: block (a, b) = basis[a] * scaled[b]^T. The columns of basis are b, g1, g2 (see the
  // .cc); scaled folds in their weights (2 / N) (-1, 1 / w1, 1 / w2), so that a block costs one
  // 6x3 by 3x6 product and no division (the LiDAR BA forms m^2 / 2 of them per voxel).
  std::vector<Eigen::Matrix<double, 6, 3>> basis, scaled;
};

// Cost only.
double PlaneCost(const std::vector<PointCluster>& world_clusters);
// Cost, gradient and Hessian with respect to the per-scan left perturbations.
PlaneCostDerivatives PlaneCostWithDerivatives(const std::vector<PointCluster>& world_clusters);

}  // namespace lvba
