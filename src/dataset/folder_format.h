#pragma once
// The lvba folder format: what `lvba simulate` writes and what users with their own front-end
// produce (docs/inputs.md, "Folder format").
//   DIR/rig.yaml            camera {model, width, height, params}, lidar_from_cam, time_offset
//   DIR/lidar/poses.txt     TUM world_from_lidar, one per scan
//   DIR/lidar/scans/        one scan per pose, sorted by name (.bin, .pcd, .ply)
//   DIR/camera/images.txt   "t name" per image (camera clock), name relative to camera/images/
//   DIR/camera/poses.txt    optional TUM world_from_cam per image, same order
//   DIR/gt/                 optional lidar_poses.txt, camera_poses.txt (TUM), exposures.txt

#include <string>

#include "dataset/dataset.h"

namespace lvba {

// Throws IoError / FormatError naming the file and line. Zero-byte scans are skipped with a
// warning in dataset.warnings (a LiDAR frame less is safe; a wrong pose is not).
Dataset ReadFolderDataset(const std::string& dir);

// Writes rig, poses, image list and ground truth. Scan and image files are linked (symbolic
// links to the absolute source paths) unless they already lie at their destination.
void WriteFolderDataset(const std::string& dir, const Dataset& dataset);

// rig.yaml on its own (also written by the simulator).
Rig ReadRigYaml(const std::string& path);

// rig.yaml of a recording whose poses may be of another body (rosbag input): `pose_frame: lidar`
// (default) or `pose_frame: imu` with `lidar_from_imu` (row-major 4x4, x_lidar = lidar_from_imu *
// x_imu), for front-ends whose odometry is the IMU's (FAST-LIVO2, R3LIVE).
struct RigWithPoseFrame {
  Rig rig;
  bool poses_are_imu = false;
  Rigid3d lidar_from_imu;
};
RigWithPoseFrame ReadRigYamlWithPoseFrame(const std::string& path);
void WriteRigYaml(const std::string& path, const Rig& rig);

}  // namespace lvba
