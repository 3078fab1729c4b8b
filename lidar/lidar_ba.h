#pragma once
// Stage 1 of LVBA (paper Sec. II-B): LiDAR bundle adjustment in the manner of BALM2. Plane voxels
// from the adaptive voxelization tie the scans together; Levenberg-Marquardt minimises the sum of
// their costs N * lambda_min over all scan poses (first scan fixed: the gauge), re-voxelising
// between outer iterations, optionally coarse to fine over root voxel sizes.
//
// Guards (each reported in LidarBAResult::warnings, and the poses handed back unchanged):
//   - fewer than min_planes planes in total, or plane points below min_plane_point_fraction;
//   - a degenerate problem: every scan's constraints leave a (near) null direction, e.g. a single
//     plane or a corridor, where the solution would wander (a single degenerate scan is held fixed);
//   - a final cost above the cost of the input poses (never return something worse);
//   - a scan moved past max_scan_move_m / max_scan_turn_deg (a group's slide) keeps its input pose.
// A scan that sees fewer than min_planes_per_scan planes keeps its input pose (it is held fixed).

#include <string>
#include <vector>

#include "geometry/rigid3.h"
#include "lidar/plane_voxel_map.h"

namespace lvba {

struct LidarBAOptions {
  PlaneVoxelOptions voxels;
  // Root sizes of successive outer iterations (coarse to fine); empty = voxels.root_voxel_size.
  std::vector<double> root_voxel_sizes = {2.0, 1.0, 1.0};
  double downsample = 0.1;       // scans are voxel-grid downsampled to this cell (m) first
  double max_range = 80.0;       // farther points are dropped (m)
  int max_lm_iterations = 30;    // per outer iteration
  // LM stops when no entry of the step (rad, m; the left perturbation about the world origin)
  // exceeds this: past it the cost changes below its rounding and every further attempt was
  // rejected (up to ten factorisations each time).
  double step_tolerance = 1e-6;
  int min_planes = 30;
  int min_planes_per_scan = 8;
  // Fewer plane points than this fraction of all (downsampled) points means the "planes" are chance
  // alignments in unstructured points (foliage, clutter): on such scans the eigenvalue test still
  // passes a few 1 m voxels, and optimising them would pull the poses decimetres off. Structured
  // scenes measure far above it (simulator 0.6-0.98, KITTI raw 0.8; volume scatter below 0.01).
  double min_plane_point_fraction = 0.02;
  // A scan whose translation or rotation Hessian block has min/max eigenvalue below this is
  // degenerate (a plane or corridor leaves a direction free) and keeps its input pose.
  double degeneracy_ratio = 1e-3;
  // Up to this many free scans the normal equations are dense; past it block-sparse (a voxel
  // couples only the scans that see it), so a long drive costs time and memory linear in its scans
  // (lidar/scan_normal_equations.h). The crossover: BENCHMARKS.md, "LiDAR BA: dense and sparse".
  int dense_max_scans = 500;
  // A scan the BA moves further than this from its input pose slid along a direction its group of
  // scans leaves free (their planes all parallel): it keeps its input pose and the outer iteration
  // runs again. Far above any front-end's error within a chunk (centimetres to decimetres), far
  // below a slide (kilometres).
  double max_scan_move_m = 5.0;
  double max_scan_turn_deg = 10.0;
  std::string Check() const;
};

struct LidarBAResult {
  std::vector<Rigid3d> world_from_scan;  // optimised (or the input where a guard held)
  bool optimised = false;                // false when a guard returned the input poses
  double initial_cost = 0, final_cost = 0;  // at the final voxelisation
  double initial_thickness = 0, final_thickness = 0;  // mean sqrt(lambda_min) over plane voxels (m)
  size_t plane_voxels = 0;
  double plane_point_fraction = 0;  // of the scan points, in plane voxels (last voxelisation)
  int lm_iterations = 0;
  std::vector<std::string> warnings;
  std::vector<int> fixed_scans;  // held at their input pose (too few planes)
  // Set when the scene gave nothing to optimise (too few plane voxels): the run is degraded.
  std::string nothing_to_optimise;
};

// `scans[j]`: scan j's points in its own frame (already filtered); `initial_world_from_scan[j]`.
// Throws std::invalid_argument when the options do not pass Check() or the sizes differ.
LidarBAResult RunLidarBA(const std::vector<std::vector<Eigen::Vector3d>>& scans,
                         const std::vector<Rigid3d>& initial_world_from_scan, const LidarBAOptions& options);

// Sum of voxel costs and mean thickness for given poses and voxels.
double TotalPlaneCost(const std::vector<PlaneVoxel>& voxels, const std::vector<Rigid3d>& world_from_scan,
                      double* mean_thickness = nullptr);

}  // namespace lvba
