#pragma once
// Pose prior of the visual BA, in the shape of COLMAP's pose-prior adjuster: each camera's
// cam_from_world is pulled towards its LiDAR-derived prior P_i = (world_from_lidar'(t_i) *
// lidar_from_cam)^-1, whitened by rotation and translation sigmas.
//
// The priors share one correction D (cam_from_cam', 7 numbers like a pose block): the residual
// compares cam_from_world with D * P_i. A wrong lidar_from_cam moves every camera by the same
// rigid offset, which D absorbs, so the prior keeps only what the LiDAR trajectory knows well:
// the cameras' motion relative to each other. D has its own, wider prior towards identity (the
// extrinsic's calibration uncertainty); with `estimate` false it is held at identity.

#include <ceres/cost_function.h>

#include <vector>

#include "geometry/rigid3.h"

namespace lvba {

// Residuals (6): 2 * vec(q_x * q_prior^-1) / sigma_rad, (centre(x) - centre(prior)) / sigma_m,
// where prior = D * P. Parameter blocks: x (7), D (7).
ceres::CostFunction* MakeCorrectedPosePriorCost(const Rigid3d& prior_cam_from_world, double sigma_rad, double sigma_m);

// Residuals (3): the mean over the given frames of psi(centre(x_i) - centre(D * P_i)) / sigma_m,
// psi = s tanh(./s) per world axis (s = saturation_m). Parameter blocks: x_0 .. x_{n-1} (7 each),
// then D (7). It separates the two jobs: D moves the cameras as a whole (a wrong extrinsic), the
// per-frame priors let them move relative to each other; without it a common shift of all
// cameras costs only n / sigma_prior^2, which photometric biases outweigh (docs/method.md, Visual BA).
// psi saturates so that one frame far off (its observations lost) cannot pay for a common shift
// of all the others by moving the other way; near zero it is the plain deviation.
ceres::CostFunction* MakeCommonOffsetPriorCost(const std::vector<Rigid3d>& prior_cam_from_world, double sigma_m,
                                               double saturation_m);

// Residuals (6) of a rigid rig's follower image against its shot's leader: follower = E * R *
// leader (cam_from_world), R the calibrated follower_from_leader of the shot (their priors), E the
// follower camera's rig correction (cam_from_cam', one per camera, shared by every shot): rotation
// difference / sigma_rad and centre difference / sigma_m, as MakeCorrectedPosePriorCost. With
// sigmas far below the photometric resolution it holds the rig rigid while letting E, and through
// it the rig's relative calibration, be estimated. Parameter blocks: follower, leader, E (7 each).
ceres::CostFunction* MakeRigTieCost(const Rigid3d& follower_from_leader, double sigma_rad, double sigma_m);

// Residuals (6) of D against identity: rotation vector / sigma_rad, translation / sigma_m.
ceres::CostFunction* MakeCorrectionPriorCost(double sigma_rad, double sigma_m);

}  // namespace lvba
