#pragma once
// The layout FAST-LIVO2 writes (and Global-LVBA reads), `--format fastlivo2`:
//   DIR/rig.yaml                    our rig file: camera (OPENCV with k1 k2 p1 p2 when the images
//                                   are distorted), lidar_from_cam (= body_from_cam: the scans
//                                   are in the body frame), time_offset
//   DIR/all_image/<t>.png           images, sorted by name (the name is the timestamp)
//   DIR/all_image/image_poses.txt   TUM world_from_cam, one per image, same order
//   DIR/all_pcd_body/<t>.pcd        scans in the body frame, sorted by name
//   DIR/all_pcd_body/lidar_poses.txt  TUM world_from_body, one per scan, same order
// Distorted images are undistorted once into DIR/all_image_undistorted/ (reused while the
// camera in its camera.txt stamp is unchanged) and the rig camera becomes their PINHOLE camera.

#include <string>

#include "dataset/dataset.h"

namespace lvba {

// True when DIR has all_image/ and all_pcd_body/.
bool LooksLikeFastLivo2(const std::string& dir);

Dataset ReadFastLivo2(const std::string& dir);

}  // namespace lvba
