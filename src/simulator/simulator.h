#pragma once
// `lvba simulate`: a LiDAR + camera rig driving through a textured scene, written in the lvba folder
// format with ground truth (gt/lidar_poses.txt, gt/camera_poses.txt, gt/exposures.txt).
//
// What is simulated, and how the initial (front-end) poses are made wrong:
//   images     ray cast through the same surfaces the LiDAR samples, 4x4 supersampled, bilinear
//              texture lookup, times the frame's exposure, plus Gaussian noise, 8-bit quantised
//   scans      instantaneous (no motion distortion), range noise along the beam, intensity from
//              the surface albedo; written as KITTI .bin in the LiDAR frame
//   exposure   a random walk of log-exposure per frame, clamped to exposure_range
//   lidar_drift      error per frame-to-frame step in the scanner frame (odometry drift), applied
//                    to LiDAR and camera poses together
//   pose_noise       independent error per camera pose (in the camera frame)
//   extrinsic_error  rig.yaml's lidar_from_cam is off by this; initial camera poses use it
//   cameras    mono, stereo or surround rig (below); images of several cameras in CAMERA/ folders
//   time_offset      initial camera poses are taken this many seconds late on the trajectory
// Deterministic for a seed and independent of the thread count.

#include <cstdint>
#include <string>

namespace lvba {

struct SimulatorOptions {
  int frames = 40;
  uint32_t seed = 1;
  int width = 640;
  int height = 480;
  std::string trajectory = "street";  // street | loop
  std::string lidar = "spinning64";   // spinning32 | spinning64 | livox
  double pose_noise_m = 0.02, pose_noise_deg = 0.2;
  double lidar_drift_m = 0.01, lidar_drift_deg = 0.05;
  double extrinsic_error_m = 0.0, extrinsic_error_deg = 0.0;
  double time_offset = 0.0;
  double exposure_min = 0.8, exposure_max = 1.2;
  double image_noise = 2.0;  // sigma in 8-bit grey levels
  double rate_hz = 10.0;     // LiDAR and camera rate
  // The rig: "mono" (one front camera), "stereo" (front pair 0.5 m apart, named left and right) or
  // "surround" (front, and left and right turned 50 deg out). Every camera fires at the same time,
  // each with its own exposure walk; extrinsic_error applies to each camera independently.
  std::string cameras = "mono";

  std::string Check() const;
};

struct SimulationSummary {
  size_t lidar_points = 0;
  size_t images = 0;
};

// Writes the dataset to `out_dir` atomically (an earlier folder is replaced only on success);
// `overwrite` lets it replace a folder that is not an earlier `lvba simulate` output.
SimulationSummary Simulate(const SimulatorOptions& options, const std::string& out_dir, bool overwrite = false);

}  // namespace lvba
