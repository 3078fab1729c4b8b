#pragma once
// What LVBA takes in, whatever the source format: one rig, LiDAR frames and camera frames with
// rough poses in one world frame, and ground truth when a simulator or benchmark provides it.
// Scans and images stay on disk (paths only): they are read when a stage needs them, so a
// recording of thousands of frames costs kilobytes here.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "geometry/rigid3.h"
#include "lidar/sweep_deskew.h"
#include "scene/camera.h"

namespace lvba {

struct Rig {
  Camera camera;
  // Maps camera-frame coordinates into the LiDAR frame: x_lidar = lidar_from_cam * x_cam.
  Rigid3d lidar_from_cam;
  // t_cam = t_lidar + time_offset (seconds): the camera clock's lag behind the LiDAR clock.
  double time_offset = 0.0;
};

struct LidarFrame {
  double timestamp = 0.0;
  Rigid3d world_from_lidar;
  std::string scan_path;
  // True for frames between camera keyframes: they feed the LiDAR map only.
  bool keyframe = true;
  // Motion during the sweep when the scan file is not motion-compensated (KITTI raw); read the
  // scan with ReadFrameScan (dataset/frame_scan.h), which applies it.
  std::optional<SweepMotion> sweep;
};

struct CameraFrame {
  double timestamp = 0.0;  // on the LiDAR clock (time_offset already applied)
  std::string name;        // unique; the COLMAP image name
  std::string image_path;
  Rigid3d world_from_cam;
};

struct GroundTruth {
  std::vector<Rigid3d> world_from_lidar;  // per LiDAR frame, same order
  std::vector<Rigid3d> world_from_cam;    // per camera frame, same order
  std::map<std::string, double> exposures;  // image name -> exposure (any common scale)
};

struct Dataset {
  std::string root;
  std::string format;  // "folder", "kitti_raw", "kitti_odometry", "fastlivo2"
  Rig rig;
  std::vector<LidarFrame> lidar_frames;    // sorted by time
  std::vector<CameraFrame> camera_frames;  // sorted by time
  std::optional<GroundTruth> ground_truth;
  // Things the loader skipped or repaired (empty scans, dropped NaN points): the run report lists them.
  std::vector<std::string> warnings;
  // Files read outside `root` (KITTI raw's calibration beside the drive, --initial-poses, --images):
  // with root and the image and scan folders, what an output folder may never replace.
  std::vector<std::string> outside_files;

  // Index of the LiDAR frame nearest in time to camera frame `camera_index`.
  size_t NearestLidarFrame(size_t camera_index) const;
};

// root, the folders of every image and scan, and outside_files.
std::vector<std::string> DatasetInputPaths(const Dataset& dataset);

}  // namespace lvba
