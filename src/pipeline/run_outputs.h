#pragma once
// What `lvba run` leaves in its output folder, besides report.json (run_report.h):
//   sparse/0/{cameras,images,points3D}.{bin,txt} + points3D_normals.txt + exposures.txt
//       refined cam_from_world per image, scene points as points3D with tracks (reference first);
//       image id = camera frame index + 1, the same ids as database.db. A point's RGB is its
//       exposure-compensated radiance (I / eps bilinear at each observation, averaged over the
//       track) in frame 0's exposure, 8-bit; its error is the RMS photometric difference of its
//       patch over its targets in 8-bit levels (visual_ba.cc), not a reprojection error.
//   database.db   cameras; images with the *input* poses as priors; keypoints at the scene points'
//                 projections (row = point2D index); matches and calibrated two_view_geometries
//                 between each scene point's reference frame and its targets. No descriptors:
//                 lvba matches photometrically, and COLMAP's triangulator and adjuster need none.
//   project.ini   for `colmap gui --project_path OUT/project.ini` (database, images, model);
//                 its image_path is OUT/images when that is written
//   images/, depths/, transforms.json, sparse_pc.ply   for 3DGS / nerfstudio (trainer_outputs.h)
//   poses/camera_poses.txt, poses/lidar_poses.txt   TUM world_from_sensor, input timestamps
//   exposures.txt "name eps", first frame 1
//   map_rgb.ply   binary: float xyz, uchar rgb (exposure-compensated radiance), float normal
//                 (the LiDAR plane normal, 0 0 0 where the voxel is not on a plane); map_rgb.pcd too
//                 when asked.

#include <memory>
#include <string>
#include <vector>

#include "dataset/dataset.h"
#include "evaluation/radiance_map.h"
#include "lidar/plane_points.h"
#include "pipeline/trainer_outputs.h"
#include "scene/reconstruction.h"

namespace lvba {

struct RunProducts {
  const Dataset* dataset = nullptr;
  std::vector<Rigid3d> world_from_lidar;  // per LiDAR frame, final
  std::vector<Rigid3d> world_from_cam;    // per camera frame, final
  std::vector<double> exposures;          // per camera frame, first 1
  const Reconstruction* scene = nullptr;  // visual BA scene points (ids = frame index), or nullptr
  const std::vector<PlanePoint>* plane_points = nullptr;
  RadianceMapOptions map;
  // The map of these poses and exposures over all camera frames when the final evaluation already
  // colourised it; null: colourised here.
  std::shared_ptr<const RadianceMap> radiance_map;
  // A recording of more shots than this colours and writes its map a window of shots at a time
  // (pipeline/map_output.h; 0: one map).
  int map_window_shots = 0;
  bool write_pcd = false;
  bool colour_points3D = true;
  TrainerOutputOptions trainer;  // images/, depths/, transforms.json, sparse_pc.ply
};

struct ExportCounts {
  size_t images = 0, points3D = 0, observations = 0, matched_pairs = 0, map_points = 0;
};

// The model as exported: one camera (id 1), image i + 1 per camera frame; points3D coloured from
// the images when products.colour_points3D (each image read once).
Reconstruction BuildExportModel(const RunProducts& products);

// poses/lidar_poses.txt and poses/camera_poses.txt (TUM, the input timestamps; camera times on the
// camera clock). Also used by `lvba lidar-ba`.
void WritePoseFiles(const std::string& dir, const Dataset& dataset, const std::vector<Rigid3d>& world_from_lidar,
                    const std::vector<Rigid3d>& world_from_cam);

// Writes every file above into `dir` (the atomic output's temporary folder); `final_dir` is where
// it will live, for the absolute paths in project.ini.
ExportCounts WriteRunOutputs(const RunProducts& products, const std::string& dir, const std::string& final_dir);

}  // namespace lvba
