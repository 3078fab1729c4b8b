#pragma once
// KITTI odometry sequences: DIR = ".../sequences/NN" with calib.txt, times.txt, image_2/, velodyne/,
// and ground truth ".../poses/NN.txt" (world_from_cam0, 3x4 row-major per line) when present.
// The initial poses are those ground-truth poses unless `initial_lidar_poses` (a TUM file of
// world_from_lidar, one per scan) is given; the ground truth is kept for evaluation either way.

#include <string>

#include "dataset/dataset.h"

namespace lvba {

Dataset ReadKittiOdometry(const std::string& sequence_dir, const std::string& initial_lidar_poses = "");

}  // namespace lvba
