#pragma once
// What LVBA takes in, whatever the source format: one rig, LiDAR frames and camera frames with
// rough poses in one world frame, and ground truth when a simulator or benchmark provides it.
// Scans and images stay on disk (paths only): they are read when a stage needs them, so a
// recording of thousands of frames costs kilobytes here.

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "geometry/rigid3.h"
#include "lidar/sweep_deskew.h"
#include "scene/camera.h"

namespace lvba {

class FrameCache;  // dataset/frame_cache.h

// One camera of the rig.
struct RigCamera {
  Camera camera;  // camera.camera_id is the camera's index + 1 (its COLMAP camera id)
  // Maps camera-frame coordinates into the LiDAR frame: x_lidar = lidar_from_cam * x_cam.
  Rigid3d lidar_from_cam;
  // t_cam = t_lidar + time_offset (seconds): the camera clock's lag behind the LiDAR clock.
  double time_offset = 0.0;
  // Its image folder relative to the image root ("image_02"). For a rig of several cameras it
  // prefixes the image names (COLMAP's names are relative to one image root); empty for one.
  std::string name;
};

// A LiDAR and the cameras around it (one or more).
struct Rig {
  std::vector<RigCamera> cameras = std::vector<RigCamera>(1);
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

// One image.
struct CameraFrame {
  double timestamp = 0.0;  // on the LiDAR clock (its camera's time_offset already applied)
  std::string name;        // unique; the COLMAP image name
  std::string image_path;
  Rigid3d world_from_cam;
  uint32_t camera = 0;     // index into rig.cameras
  // Index of the rig's shot (the trigger all cameras share; KITTI's frame number): frame
  // selection keeps or drops a shot's images together.
  uint32_t shot = 0;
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
  std::vector<CameraFrame> camera_frames;  // sorted by (time, camera)
  std::optional<GroundTruth> ground_truth;
  // Things the loader skipped or repaired (empty scans, dropped NaN points): the run report lists them.
  std::vector<std::string> warnings;
  // Files read outside `root` (KITTI raw's calibration beside the drive, --initial-poses, --images):
  // with root and the image and scan folders, what an output folder may never replace.
  std::vector<std::string> outside_files;
  // Decoded images and read scans shared by the stages of a run (null: each read goes to disk).
  // `lvba run` sets it; read frames with ReadCameraImage / ReadLidarScan (dataset/frame_cache.h).
  std::shared_ptr<FrameCache> frame_cache;

  // Index of the LiDAR frame nearest in time to camera frame `camera_index`.
  size_t NearestLidarFrame(size_t camera_index) const;
  // The rig camera that took camera frame `camera_index`.
  const RigCamera& CameraOf(size_t camera_index) const { return rig.cameras.at(camera_frames.at(camera_index).camera); }
};

// Sorts camera_frames (and the ground truth's cameras) by (time, camera) and numbers the shots.
// Every loader calls it last.
void SortImagesAndNumberShots(Dataset* dataset);

// Per camera frame its shot, for a rig of several cameras; empty for one camera (each of its
// frames is a shot of its own), which is what the shot-aware steps take as "no rig".
std::vector<uint32_t> RigShotsOfFrames(const Dataset& dataset);

// Per LiDAR frame: the images (camera frame indices) of the shot nearest it in time among the
// images with `use_camera[i]`, in rig camera order: the camera frames that colour that scan. At
// least one image must be used.
std::vector<std::vector<size_t>> NearestShotImagesOfScans(const Dataset& dataset, const std::vector<bool>& use_camera);

// root, the folders of every image and scan, and outside_files.
std::vector<std::string> DatasetInputPaths(const Dataset& dataset);

}  // namespace lvba
