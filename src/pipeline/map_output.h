#pragma once
// The run's coloured map: map_rgb.ply (and map_rgb.pcd with output.write_pcd), the radiance of
// every LiDAR voxel at the final poses and exposures, with the LiDAR plane normals where a plane
// point lies in the voxel. A recording of more shots than RunProducts::map_window_shots is
// coloured and written a window of shots at a time (evaluation/shot_windows.h): only one
// window's map is held, so the memory stops growing with the drive. A voxel that a window shares
// with the window before it is written once, with the earlier window's colour; the trainers'
// sparse_pc.ply is then thinned window by window.

#include <memory>
#include <string>

#include "evaluation/radiance_map.h"
#include "pipeline/run_outputs.h"

namespace lvba {

struct RunMap {
  size_t points = 0;  // written
  // What sparse_pc.ply is thinned from: the map, or with windows about trainer.init_points of it.
  std::shared_ptr<const RadianceMap> for_trainers;
};

RunMap WriteRunMap(const RunProducts& products, const std::string& dir);

}  // namespace lvba
