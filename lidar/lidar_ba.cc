#include "lidar/lidar_ba.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <set>

#include "lidar/plane_cost.h"
#include "util/progress.h"

namespace lvba {
namespace {

std::vector<PointCluster> WorldClusters(const PlaneVoxel& voxel, const std::vector<Rigid3d>& poses) {
  std::vector<PointCluster> world(voxel.scans.size());
  for (size_t k = 0; k < voxel.scans.size(); ++k) world[k] = voxel.local[k].Transformed(poses[voxel.scans[k]]);
  return world;
}

// Left perturbation: q <- Exp(phi) q + rho, i.e. world_from_scan <- (Exp(phi) R, Exp(phi) t + rho).
Rigid3d Perturb(const Rigid3d& pose, const Eigen::Matrix<double, 6, 1>& delta) {
  const Eigen::Vector3d phi = delta.head<3>();
  const double angle = phi.norm();
  const Eigen::Quaterniond q = angle > 1e-15 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle)) : Eigen::Quaterniond::Identity();
  return Rigid3d((q * pose.rotation).normalized(), q * pose.translation + delta.tail<3>());
}

// Gradient and (dense) Hessian over all scans, summed per thread then in thread order, so the
// result is the same for a given thread count.
void Assemble(const std::vector<PlaneVoxel>& voxels, const std::vector<Rigid3d>& poses, Eigen::VectorXd* g,
              Eigen::MatrixXd* h, double* cost) {
  const int dim = 6 * static_cast<int>(poses.size());
  const int threads = omp_get_max_threads();
  std::vector<Eigen::VectorXd> gs(threads, Eigen::VectorXd::Zero(dim));
  std::vector<Eigen::MatrixXd> hs(threads, Eigen::MatrixXd::Zero(dim, dim));
  std::vector<double> costs(threads, 0.0);
#pragma omp parallel for schedule(static)
  for (long v = 0; v < static_cast<long>(voxels.size()); ++v) {
    const int t = omp_get_thread_num();
    const PlaneVoxel& voxel = voxels[v];
    const PlaneCostDerivatives d = PlaneCostWithDerivatives(WorldClusters(voxel, poses));
    costs[t] += d.cost;
    for (size_t a = 0; a < voxel.scans.size(); ++a) {
      gs[t].segment<6>(6 * voxel.scans[a]) += d.gradient[a];
      // Block (b, a) is exactly the transpose of block (a, b): each is formed once.
      for (size_t b = a; b < voxel.scans.size(); ++b) {
        const Eigen::Matrix<double, 6, 6> block = d.HessianBlock(a, b);
        hs[t].block<6, 6>(6 * voxel.scans[a], 6 * voxel.scans[b]) += block;
        if (b != a) hs[t].block<6, 6>(6 * voxel.scans[b], 6 * voxel.scans[a]) += block.transpose();
      }
    }
  }
  *g = Eigen::VectorXd::Zero(dim);
  *h = Eigen::MatrixXd::Zero(dim, dim);
  *cost = 0;
  for (int t = 0; t < threads; ++t) *g += gs[t], *h += hs[t], *cost += costs[t];
}

// True when scan j's constraints leave a (near) null direction: the translation or the rotation
// 3x3 block of its Hessian, each in consistent units, has eigenvalues min/max below `ratio`.
// Scan j's Hessian block is for perturbations about the world origin (Perturb), whose rotation
// part mixes in translation with a lever arm of the scan's distance from the origin: 150 m down a
// street (or UTM coordinates) made every scan look rotation-degenerate. The test therefore uses the
// block re-expressed for rotations about the scan's own position c: with rho = rho_c + [c]x phi,
// T = [[I, 0], [[c]x, I]] and H_c = T^T H T.
bool IsDegenerate(const Eigen::MatrixXd& h, size_t j, const Eigen::Vector3d& c, double ratio) {
  Eigen::Matrix<double, 6, 6> t = Eigen::Matrix<double, 6, 6>::Identity();
  t.block<3, 3>(3, 0) = SkewSymmetric(c);
  const Eigen::Matrix<double, 6, 6> local = t.transpose() * h.block<6, 6>(6 * j, 6 * j) * t;
  for (int part = 0; part < 2; ++part) {
    const Eigen::Matrix3d block = local.block<3, 3>(3 * part, 3 * part);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(block, Eigen::EigenvaluesOnly);
    if (!(eig.eigenvalues()[2] > 0) || eig.eigenvalues()[0] < ratio * eig.eigenvalues()[2]) return true;
  }
  return false;
}

double PlanePointFraction(const std::vector<PlaneVoxel>& voxels, const std::vector<std::vector<Eigen::Vector3d>>& scans) {
  size_t on_planes = 0, all = 0;
  for (const PlaneVoxel& v : voxels) {
    for (const auto& p : v.points) on_planes += p.size();
  }
  for (const auto& s : scans) all += s.size();
  return all == 0 ? 0.0 : static_cast<double>(on_planes) / static_cast<double>(all);
}

}  // namespace

std::string LidarBAOptions::Check() const {
  const std::string v = voxels.Check();
  if (!v.empty()) return v;
  for (double s : root_voxel_sizes) {
    if (!(s > 0)) return "root_voxel_sizes must be positive";
  }
  if (!(downsample >= 0)) return "downsample must be >= 0";
  if (!(max_range > 0)) return "max_range must be positive";
  if (max_lm_iterations < 1) return "max_lm_iterations must be >= 1";
  if (min_planes < 1 || min_planes_per_scan < 0) return "min_planes must be >= 1 and min_planes_per_scan >= 0";
  if (!(min_plane_point_fraction >= 0 && min_plane_point_fraction < 1)) return "min_plane_point_fraction must be in [0, 1)";
  if (!(degeneracy_ratio >= 0 && degeneracy_ratio < 1)) return "degeneracy_ratio must be in [0, 1)";
  return "";
}

double TotalPlaneCost(const std::vector<PlaneVoxel>& voxels, const std::vector<Rigid3d>& poses, double* mean_thickness) {
  // Per-voxel values summed in voxel order: the same total for any thread count.
  std::vector<double> costs(voxels.size()), thicknesses(voxels.size());
#pragma omp parallel for schedule(static)
  for (long v = 0; v < static_cast<long>(voxels.size()); ++v) {
    const std::vector<PointCluster> world = WorldClusters(voxels[v], poses);
    double n = 0;
    for (const PointCluster& w : world) n += w.n;
    costs[v] = PlaneCost(world);
    thicknesses[v] = std::sqrt(std::max(0.0, costs[v] / n));
  }
  double cost = 0, thickness = 0;
  for (size_t v = 0; v < voxels.size(); ++v) cost += costs[v], thickness += thicknesses[v];
  if (mean_thickness != nullptr) *mean_thickness = voxels.empty() ? 0.0 : thickness / voxels.size();
  return cost;
}

LidarBAResult RunLidarBA(const std::vector<std::vector<Eigen::Vector3d>>& scans,
                         const std::vector<Rigid3d>& initial, const LidarBAOptions& options) {
  LidarBAResult result;
  result.world_from_scan = initial;
  const size_t m = scans.size();
  std::vector<Rigid3d> poses = initial;
  std::vector<double> sizes = options.root_voxel_sizes;
  if (sizes.empty()) sizes.push_back(options.voxels.root_voxel_size);
  std::vector<PlaneVoxel> voxels;
  std::vector<bool> free(m, true);
  free[0] = false;  // gauge
  Progress progress("lidar ba: outer iterations", sizes.size());
  for (size_t outer = 0; outer < sizes.size(); ++outer) {
    PlaneVoxelOptions vo = options.voxels;
    vo.root_voxel_size = sizes[outer];
    voxels = BuildPlaneVoxels(scans, poses, vo);
    result.plane_point_fraction = PlanePointFraction(voxels, scans);
    if (static_cast<int>(voxels.size()) < options.min_planes) {
      result.nothing_to_optimise = "lidar ba: only " + std::to_string(voxels.size()) + " plane voxels (need " +
                                   std::to_string(options.min_planes) + "): input poses kept";
    } else if (result.plane_point_fraction < options.min_plane_point_fraction) {
      char text[200];
      std::snprintf(text, sizeof(text),
                    "lidar ba: only %.2f %% of the points lie on planes (need %.1f %%; unstructured scene?): "
                    "input poses kept",
                    100 * result.plane_point_fraction, 100 * options.min_plane_point_fraction);
      result.nothing_to_optimise = text;
    }
    if (!result.nothing_to_optimise.empty()) {
      result.warnings.push_back(result.nothing_to_optimise);
      return result;
    }
    std::vector<int> planes_per_scan(m, 0);
    for (const PlaneVoxel& v : voxels) {
      for (uint32_t s : v.scans) ++planes_per_scan[s];
    }
    for (size_t j = 1; j < m; ++j) {
      if (free[j] && planes_per_scan[j] < options.min_planes_per_scan) {
        free[j] = false;
        poses[j] = initial[j];
        result.fixed_scans.push_back(static_cast<int>(j));
        result.warnings.push_back("lidar ba: scan " + std::to_string(j) + " sees only " +
                                  std::to_string(planes_per_scan[j]) + " planes: input pose kept");
      }
    }
    std::vector<int> index;  // free scans -> parameter block
    for (size_t j = 0; j < m; ++j) {
      if (free[j]) index.push_back(static_cast<int>(j));
    }
    if (index.empty()) break;
    double lambda = 1e-4, nu = 2;
    for (int it = 0; it < options.max_lm_iterations; ++it) {
      Eigen::VectorXd g_all;
      Eigen::MatrixXd h_all;
      double cost;
      Assemble(voxels, poses, &g_all, &h_all, &cost);
      if (it == 0) {
        // Scans the planes leave unconstrained in some direction keep their input pose.
        bool changed = false;
        for (size_t a = 0; a < index.size(); ++a) {
          if (!IsDegenerate(h_all, index[a], poses[index[a]].translation, options.degeneracy_ratio)) continue;
          free[index[a]] = false;
          poses[index[a]] = initial[index[a]];
          result.fixed_scans.push_back(index[a]);
          changed = true;
        }
        if (changed) {
          index.clear();
          for (size_t j = 0; j < m; ++j) {
            if (free[j]) index.push_back(static_cast<int>(j));
          }
          if (index.empty()) {
            result.warnings.push_back("lidar ba: degenerate geometry (every scan is unconstrained in some direction, "
                                      "e.g. a single plane or a corridor): input poses kept");
            result.world_from_scan = initial;
            return result;
          }
          result.warnings.push_back("lidar ba: " + std::to_string(result.fixed_scans.size()) +
                                    " scans are degenerate (unconstrained in some direction): their input poses kept");
          it = -1;  // re-assemble for the remaining scans
          continue;
        }
      }
      const int dim = 6 * static_cast<int>(index.size());
      Eigen::VectorXd g(dim);
      Eigen::MatrixXd h(dim, dim);
      for (size_t a = 0; a < index.size(); ++a) {
        g.segment<6>(6 * a) = g_all.segment<6>(6 * index[a]);
        for (size_t b = 0; b < index.size(); ++b) h.block<6, 6>(6 * a, 6 * b) = h_all.block<6, 6>(6 * index[a], 6 * index[b]);
      }
      bool accepted = false;
      for (int attempt = 0; attempt < 10 && !accepted; ++attempt) {
        Eigen::MatrixXd damped = h;
        damped.diagonal() += lambda * h.diagonal().cwiseMax(1e-9);
        const Eigen::VectorXd step = -damped.ldlt().solve(g);
        std::vector<Rigid3d> trial = poses;
        for (size_t a = 0; a < index.size(); ++a) trial[index[a]] = Perturb(poses[index[a]], step.segment<6>(6 * a));
        const double new_cost = TotalPlaneCost(voxels, trial);
        const double predicted = -(g.dot(step) + 0.5 * step.dot(h * step));
        const double rho = predicted > 0 ? (cost - new_cost) / predicted : -1;
        if (rho > 0 && new_cost < cost) {
          poses = trial;
          lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2 * rho - 1, 3));
          nu = 2;
          accepted = true;
          ++result.lm_iterations;
          if ((cost - new_cost) < 1e-10 * cost) it = options.max_lm_iterations;  // converged
        } else {
          lambda *= nu;
          nu *= 2;
        }
      }
      if (!accepted) break;
    }
    progress.Tick();
  }
  result.plane_voxels = voxels.size();
  result.initial_cost = TotalPlaneCost(voxels, initial, &result.initial_thickness);
  result.final_cost = TotalPlaneCost(voxels, poses, &result.final_thickness);
  if (result.final_cost > result.initial_cost) {
    result.warnings.push_back("lidar ba: the optimised cost is above the input's: input poses kept");
    result.final_cost = result.initial_cost;
    result.final_thickness = result.initial_thickness;
    return result;
  }
  result.world_from_scan = poses;
  result.optimised = true;
  return result;
}

}  // namespace lvba
