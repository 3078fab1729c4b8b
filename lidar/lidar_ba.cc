#include "lidar/lidar_ba.h"

#include <stdexcept>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <set>

#include "lidar/plane_cost.h"
#include "lidar/scan_normal_equations.h"
#include "util/progress.h"
#include "util/parallel_for.h"

namespace lvba {
namespace {

std::vector<PointCluster> WorldClusters(const PlaneVoxel& voxel, const std::vector<Rigid3d>& poses) {
  std::vector<PointCluster> world(voxel.scans.size());
  for (size_t k = 0; k < voxel.scans.size(); ++k) world[k] = voxel.local[k].Transformed(poses[voxel.scans[k]]);
  return world;
}

// Left perturbation about the world origin: q <- Exp(phi) q + rho, i.e. world_from_scan <-
// (Exp(phi) R, Exp(phi) t + rho). The plane cost's derivatives are in this form.
Rigid3d Perturb(const Rigid3d& pose, const Eigen::Matrix<double, 6, 1>& delta) {
  const Eigen::Quaterniond q = ExpSO3(delta.head<3>());
  return Rigid3d((q * pose.rotation).normalized(), q * pose.translation + delta.tail<3>());
}

// Gradient and Hessian over the free scans (`param[scan]`: its parameter block, -1 when held
// fixed), into `h` (its pattern set). Only the upper triangle is formed: the solver reads no more,
// and a voxel seen by m scans adds m (m + 1) / 2 blocks instead of m^2. Sums are per thread (the
// first thread's in `h`, the others' in `partial`), then in thread order, so the result is the
// same for a given thread count. `partial` keeps its storage between calls: allocating it afresh
// cost more in page faults than the sums themselves.
void Assemble(const std::vector<PlaneVoxel>& voxels, const std::vector<Rigid3d>& poses, const std::vector<int>& param,
              std::vector<ScanNormalEquations>* partial, Eigen::VectorXd* g, ScanNormalEquations* h, double* cost) {
  const int dim = h->Dimension();
  const int threads = LoopThreads();
  partial->resize(threads - 1);
  for (ScanNormalEquations& p : *partial) {
    // A new outer iteration's voxels make a new pattern, often of the same size.
    if (!p.SharesPatternWith(*h)) p.SharePattern(*h);
  }
  const auto sums_of = [&](int t) { return t == 0 ? h : &(*partial)[t - 1]; };
  std::vector<Eigen::VectorXd> gs(threads, Eigen::VectorXd::Zero(dim));
  std::vector<double> costs(threads, 0.0);
  // One index per thread under the static schedule: each thread touches its own pages first.
  ParallelForStatic(threads, [&](long, int t) { sums_of(t)->SetZero(); });
  ParallelForStatic(static_cast<long>(voxels.size()), [&](long v, int t) {
    ScanNormalEquations& ht = *sums_of(t);
    const PlaneVoxel& voxel = voxels[v];
    const PlaneCostDerivatives d = PlaneCostWithDerivatives(WorldClusters(voxel, poses));
    costs[t] += d.cost;
    for (size_t a = 0; a < voxel.scans.size(); ++a) {
      const int pa = param[voxel.scans[a]];
      if (pa < 0) continue;
      gs[t].segment<6>(6 * pa) += d.gradient[a];
      // voxel.scans is sorted and param increasing in the scan index, so pb > pa for b > a.
      for (size_t b = a; b < voxel.scans.size(); ++b) {
        const int pb = param[voxel.scans[b]];
        if (pb >= 0) ht.AddToBlock(pa, pb, d.HessianBlock(a, b));
      }
    }
  });
  *g = gs[0];
  *cost = costs[0];
  for (int t = 1; t < threads; ++t) *g += gs[t], *cost += costs[t];
  for (int t = 1; t < threads; ++t) h->Add((*partial)[t - 1]);
}

// True when parameter block j's constraints leave a (near) null direction: the translation or the
// rotation 3x3 block of its Hessian, each in consistent units, has eigenvalues min/max below
// `ratio`. The Hessian is for perturbations about the world origin (Perturb), whose rotation part
// mixes in translation with a lever arm of the scan's distance from the origin: 150 m down a
// street (or UTM coordinates) made every scan look rotation-degenerate. The test therefore uses the
// block re-expressed for rotations about the scan's own position c: with rho = rho_c + [c]x phi,
// T = [[I, 0], [[c]x, I]] and H_c = T^T H T.
bool IsDegenerate(const ScanNormalEquations& h, int j, const Eigen::Vector3d& c, double ratio) {
  Eigen::Matrix<double, 6, 6> t = Eigen::Matrix<double, 6, 6>::Identity();
  t.block<3, 3>(3, 0) = SkewSymmetric(c);
  const Eigen::Matrix<double, 6, 6> own = h.DiagonalBlock(j);
  const Eigen::Matrix<double, 6, 6> local = t.transpose() * own * t;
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
  if (!(step_tolerance >= 0)) return "step_tolerance must be >= 0";
  if (!(max_scan_move_m > 0) || !(max_scan_turn_deg > 0)) return "max_scan_move_m and max_scan_turn_deg must be positive";
  if (min_planes < 1 || min_planes_per_scan < 0) return "min_planes must be >= 1 and min_planes_per_scan >= 0";
  if (!(min_plane_point_fraction >= 0 && min_plane_point_fraction < 1)) return "min_plane_point_fraction must be in [0, 1)";
  if (!(degeneracy_ratio >= 0 && degeneracy_ratio < 1)) return "degeneracy_ratio must be in [0, 1)";
  if (dense_max_scans < 0) return "dense_max_scans must be >= 0";
  return "";
}

double TotalPlaneCost(const std::vector<PlaneVoxel>& voxels, const std::vector<Rigid3d>& poses, double* mean_thickness) {
  // Per-voxel values summed in voxel order: the same total for any thread count.
  std::vector<double> costs(voxels.size()), thicknesses(voxels.size());
  ParallelFor(static_cast<long>(voxels.size()), [&](long v) {
    const std::vector<PointCluster> world = WorldClusters(voxels[v], poses);
    double n = 0;
    for (const PointCluster& w : world) n += w.n;
    costs[v] = PlaneCost(world);
    thicknesses[v] = std::sqrt(std::max(0.0, costs[v] / n));
  });
  double cost = 0, thickness = 0;
  for (size_t v = 0; v < voxels.size(); ++v) cost += costs[v], thickness += thicknesses[v];
  if (mean_thickness != nullptr) *mean_thickness = voxels.empty() ? 0.0 : thickness / voxels.size();
  return cost;
}

namespace {

// The BA proper, in whatever frame `initial` is given.
LidarBAResult SolveLidarBA(const std::vector<std::vector<Eigen::Vector3d>>& scans, const std::vector<Rigid3d>& initial,
                           const LidarBAOptions& options) {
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
  // Normal equations and the solver's storage, reused over every iteration of a pattern.
  std::vector<ScanNormalEquations> partial;
  Eigen::VectorXd g;
  ScanNormalEquations h;
  int retries = 0;  // outer iterations run again after a runaway (below)
  for (size_t outer = 0; outer < sizes.size(); ++outer) {
    const std::vector<Rigid3d> poses_before = poses;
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
    std::vector<int> index, param;  // parameter block -> scan, scan -> parameter block (-1: fixed)
    const auto update_index = [&] {
      index.clear();
      param.assign(m, -1);
      for (size_t j = 0; j < m; ++j) {
        if (free[j]) param[j] = static_cast<int>(index.size()), index.push_back(static_cast<int>(j));
      }
    };
    update_index();
    if (index.empty()) break;
    h.SetPattern(voxels, param, static_cast<int>(index.size()), options.dense_max_scans);
    double lambda = 1e-4, nu = 2;
    for (int it = 0; it < options.max_lm_iterations; ++it) {
      double cost;
      Assemble(voxels, poses, param, &partial, &g, &h, &cost);
      if (it == 0) {
        // Scans the planes leave unconstrained in some direction keep their input pose.
        bool changed = false;
        for (size_t a = 0; a < index.size(); ++a) {
          if (!IsDegenerate(h, static_cast<int>(a), poses[index[a]].translation, options.degeneracy_ratio)) continue;
          free[index[a]] = false;
          poses[index[a]] = initial[index[a]];
          result.fixed_scans.push_back(index[a]);
          changed = true;
        }
        if (changed) {
          update_index();
          if (index.empty()) {
            result.warnings.push_back("lidar ba: degenerate geometry (every scan is unconstrained in some direction, "
                                      "e.g. a single plane or a corridor): input poses kept");
            result.world_from_scan = initial;
            return result;
          }
          result.warnings.push_back("lidar ba: " + std::to_string(result.fixed_scans.size()) +
                                    " scans are degenerate (unconstrained in some direction): their input poses kept");
          h.SetPattern(voxels, param, static_cast<int>(index.size()), options.dense_max_scans);
          it = -1;  // re-assemble for the remaining scans
          continue;
        }
      }
      const Eigen::VectorXd diagonal = h.Diagonal();
      // The exact eigenvalue Hessian can be indefinite away from the optimum, with negative diagonal
      // entries: the damping scales with |diagonal| so that a large lambda always gives a short
      // gradient step (scaling by the signed diagonal left such steps unchanged however large lambda).
      const Eigen::VectorXd scale = diagonal.cwiseAbs().cwiseMax(1e-9);
      bool accepted = false;
      for (int attempt = 0; attempt < 10 && !accepted; ++attempt) {
        // Damped in place and restored exactly: a copy of a 2400 x 2400 Hessian per attempt was
        // a fifth of the stage.
        h.SetDiagonal(diagonal + lambda * scale);
        Eigen::VectorXd step;
        const bool solved = h.Solve(g, &step);
        h.SetDiagonal(diagonal);
        if (!solved) {
          lambda *= nu;
          nu *= 2;
          continue;
        }
        step = -step;
        if (step.cwiseAbs().maxCoeff() < options.step_tolerance) {
          it = options.max_lm_iterations;  // converged: no scan would move by more than the tolerance
          accepted = true;
          break;
        }
        std::vector<Rigid3d> trial = poses;
        for (size_t a = 0; a < index.size(); ++a) {
          trial[index[a]] = Perturb(poses[index[a]], step.segment<6>(6 * a));
        }
        const double new_cost = TotalPlaneCost(voxels, trial);
        const Eigen::VectorXd h_step = h.Multiply(step);
        const double predicted = -(g.dot(step) + 0.5 * step.dot(h_step));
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
    // A group of scans that holds together but to nothing else (a livox looking at one wall, a
    // corridor) can slide along its free direction without any cost: each scan's own Hessian block
    // is not degenerate, the group's is, and LM walks it kilometres away (a simulated loop with
    // 3 cm / 0.15 deg of drift per frame: 14 scans 2.9 km off). Such scans keep their input poses
    // and the outer iteration runs again without them.
    std::vector<int> runaway;
    for (size_t j = 1; j < m; ++j) {
      if (free[j] && (TranslationDifference(poses[j], initial[j]) > options.max_scan_move_m ||
                      RotationDifferenceDeg(poses[j].rotation, initial[j].rotation) > options.max_scan_turn_deg)) {
        runaway.push_back(static_cast<int>(j));
      }
    }
    if (!runaway.empty() && retries < 3) {
      ++retries;
      poses = poses_before;
      for (int j : runaway) {
        free[j] = false;
        poses[j] = initial[j];
        result.fixed_scans.push_back(j);
      }
      char text[200];
      std::snprintf(text, sizeof(text),
                    "lidar ba: %zu scans moved past lidar.max_scan_move_m %.1f m / max_scan_turn_deg %.1f deg from "
                    "their input (scan %d first): input poses kept, the iteration run again",
                    runaway.size(), options.max_scan_move_m, options.max_scan_turn_deg, runaway.front());
      result.warnings.push_back(text);
      --outer;
      continue;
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

}  // namespace

LidarBAResult RunLidarBA(const std::vector<std::vector<Eigen::Vector3d>>& scans,
                         const std::vector<Rigid3d>& initial, const LidarBAOptions& options) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw std::invalid_argument("RunLidarBA: " + problem);
  if (scans.size() != initial.size()) throw std::invalid_argument("RunLidarBA: one initial pose per scan");
  if (initial.empty()) return SolveLidarBA(scans, initial, options);
  // The arithmetic runs with the first scan near the origin. In world coordinates far from it (a
  // drive's later chunks, UTM) the clusters' sums of outer products carry n t t^T terms that cancel
  // in every covariance, and a rotation about the world origin moves a scan by its distance times
  // the angle, so the normal equations lose their conditioning: the same 100 simulated frames 1 km
  // down the road ended 15 cm from the truth instead of 4 (docs/long_recordings.md). The shift is a
  // whole number of the coarsest voxels (rounded towards zero), so the voxel grids are as before
  // and a recording that starts within a voxel of the origin gives bit for bit what it gave.
  double grid = options.voxels.root_voxel_size;
  for (double size : options.root_voxel_sizes) grid = std::max(grid, size);
  const Eigen::Vector3d origin = (initial[0].translation / grid).unaryExpr([](double v) { return std::trunc(v); }) * grid;
  std::vector<Rigid3d> local = initial;
  for (Rigid3d& p : local) p.translation -= origin;
  LidarBAResult result = SolveLidarBA(scans, local, options);
  for (Rigid3d& p : result.world_from_scan) p.translation += origin;
  return result;
}

}  // namespace lvba
