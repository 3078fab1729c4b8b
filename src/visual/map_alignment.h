#pragma once
// Dense photometric alignment of every image against the LiDAR map coloured by the other images:
// the stage after the patch BA (docs/method.md, "Map alignment").
//
// The patch BA compares a few hundred DoG-selected patches per image; the colorize-and-render
// judge (the paper's evaluation) compares every LiDAR point. This stage minimises that judge's own
// inconsistency: each map voxel takes the mean radiance I / eps of the scan points in it, each
// point coloured through its scan's nearest image (as the judge colours), *leaving out the image
// being aligned* (so an image is never pulled towards its own colours), and each image's pose
// alone (a rigid rig: each shot's, its images at fixed relative poses) is moved by
// Levenberg-Marquardt to minimise the Huber cost of I_i(Pi(T_i p)) - eps_i r over the voxels it
// sees (the nearest one per pixel). Colours are recomputed between rounds, coarse to
// fine over Gaussian blur levels. The LiDAR map is fixed, so it anchors every pose: there is no
// gauge to hold. Exposures are not changed.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "geometry/rigid3.h"
#include "image/image.h"
#include "scene/camera.h"

namespace lvba {

struct MapAlignmentOptions {
  bool enabled = true;
  double voxel_size = 0.05;  // metres; the judge's map voxel
  double min_depth = 0.5;    // metres in front of the camera
  // Gaussian blur (pixels) of each level, coarse to fine: the first widens the basin for the
  // patch BA's residual misalignment, the last sets the precision. A blur of sigma pixels is a
  // different width in metres in each view, and the alignment pays for it with a bias along the
  // optical axis (from the true poses, unheld: 1.7 cm at 2, 0.6 at 1, 0.2 at 0.5): 0.5 at the end
  // put simulated cameras 10-40 % nearer the truth than 1 at the same cost (docs/method.md).
  std::vector<double> blur_sigmas = {2.0, 0.5};
  int rounds_per_level = 2;  // colour the map, then align every image, this many times per level
  int max_iterations = 10;   // LM iterations per image and round
  double huber = 12.0;       // 8-bit levels, on a voxel's 3-channel residual norm
  // Sigmas of each image's prior (MapAlignmentInput::prior_cam_from_world), in the camera's axes:
  // the colour consistency cannot tell where along a straight street of planes a camera is
  // (every point slides along its own plane), the LiDAR can.
  double prior_translation_m = 0.02;
  double prior_rotation_deg = 0.5;
  // The stage starts from the priors instead of the given poses (the patch BA's) when the map
  // coloured by the priors agrees with them better than the map coloured by the given poses
  // agrees with those: the mean cost per seen voxel of each set at the first level's blur.
  // One set for all images: each image is aligned to the others' colours.
  bool prior_start = true;
  // The mean of the cameras' deviations from their priors (camera axes) is held at zero after
  // every round: a motion of all cameras together is what colour consistency sees least
  // (HoldMeanDeviation); the common part is the LiDAR's and the extrinsic's (the patch BA's D).
  bool hold_mean_rotation = true;
  bool hold_mean_translation = true;
  int hold_window = 0;  // images the mean is taken over (centred on each image); 0: all
  int min_voxels = 1000;       // an image seeing fewer voxels keeps its pose
  // An image moved further than this from where the stage found it is put back (a guard, as the
  // patch BA's): its map evidence did not hold it.
  double max_translation = 0.3;    // metres
  double max_rotation_deg = 1.0;
  std::string Check() const;
};

struct MapAlignmentInput {
  std::vector<const std::vector<Eigen::Vector3f>*> scans_world;  // per scan, world frame
  // Per scan: the images of its nearest shot, in rig order; a point is coloured by the first one
  // it falls in.
  std::vector<std::vector<size_t>> scan_images;
  std::vector<const ImageRgb8*> images;  // per image
  std::vector<const Camera*> cameras;    // per image
  std::vector<double> exposures;         // per image
  // Per image, where the LiDAR puts the camera (its trajectory at the image time times
  // lidar_from_cam); empty: no prior.
  std::vector<Rigid3d> prior_cam_from_world;
  // Images that move as one, leader first (a rigid rig's shots: the others keep their pose
  // relative to the leader, and only the leader's prior counts); empty: each image alone.
  std::vector<std::vector<size_t>> groups;
};

struct MapAlignmentResult {
  std::vector<Rigid3d> cam_from_world;  // per image
  size_t map_voxels = 0;
  std::vector<size_t> voxels_seen;      // per image, in its last iteration
  std::vector<size_t> kept_at_input;    // images left where they were (too few voxels, or guarded)
  // MapAlignmentOptions::prior_start: whether the two sets were compared, their mean costs, and
  // whether the priors won.
  bool start_compared = false;
  double start_cost_given = 0, start_cost_prior = 0;
  bool started_at_prior = false;
  // Mean Huber cost per seen voxel over all images, at the finest level, before its first round
  // and after its last.
  double cost_before = 0, cost_after = 0;
  int iterations = 0;                   // LM iterations, summed over images and rounds
  // Per image: how far the stage moved the camera centre (m) and turned it (deg).
  std::vector<double> moved_m, turned_deg;
};

MapAlignmentResult AlignToColouredMap(const MapAlignmentInput& input, const std::vector<Rigid3d>& cam_from_world,
                                      const MapAlignmentOptions& options);

}  // namespace lvba
