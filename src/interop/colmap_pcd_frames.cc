#include "interop/colmap_pcd_frames.h"

#include <cmath>

namespace lvba {

Eigen::Matrix3d ColmapPcdInternalFromMap() {
  Eigen::Matrix3d a;
  a << 0, -1, 0,  //
      0, 0, -1,   //
      1, 0, 0;
  return a;
}

Rigid3d ColmapPcdMapFromWorld(const Dataset& d) {
  if (d.camera_frames.empty()) return Rigid3d();
  // The first camera's body frame (x its view, y left, z its up), so that image 1 starts at the
  // map origin with all angles zero. Colmap-PCD's pair initialisation needs exactly that: it puts
  // the first pair's points where each feature's ray *from the internal origin* meets its map
  // plane (src/lidar/pcd_projection.cc, the PcdProj::SetNewImage overload that fills pt_xyzs,
  // called by IncrementalMapper::RegisterInitialImagePairByDepthProj), without image 1's pose. A
  // first camera elsewhere puts those points off by its offset, the first global BA filters them
  // all and the mapper gives up (seen on KITTI with the camera 1.3 m from a level map's origin).
  const Rigid3d cam_from_body(Eigen::Quaterniond(ColmapPcdInternalFromMap()), Eigen::Vector3d::Zero());
  return (d.camera_frames.front().world_from_cam * cam_from_body).Inverse();
}

Eigen::Matrix3d RotationFromRollPitchYaw(const RollPitchYaw& a) {
  return (Eigen::AngleAxisd(a.yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(a.pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(a.roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

RollPitchYaw RollPitchYawFromRotation(const Eigen::Matrix3d& r) {
  RollPitchYaw a;
  a.pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  a.yaw = std::atan2(r(1, 0), r(0, 0));
  a.roll = std::atan2(r(2, 1), r(2, 2));
  return a;
}

Rigid3d WorldFromCamFromMapBody(const Rigid3d& map_from_world, const Eigen::Matrix3d& map_from_body,
                                const Eigen::Vector3d& position_in_map) {
  // body_from_cam: camera x (right) = -y_body, camera y (down) = -z_body, camera z = x_body,
  // which is the transpose of int_from_map with the axes named alike.
  const Eigen::Matrix3d body_from_cam = ColmapPcdInternalFromMap().transpose();
  const Rigid3d map_from_cam(Eigen::Quaterniond(map_from_body * body_from_cam).normalized(), position_in_map);
  return map_from_world.Inverse() * map_from_cam;
}

void MapBodyFromWorldFromCam(const Rigid3d& map_from_world, const Rigid3d& world_from_cam, Eigen::Matrix3d* map_from_body,
                             Eigen::Vector3d* position_in_map) {
  const Rigid3d map_from_cam = map_from_world * world_from_cam;
  *map_from_body = map_from_cam.rotation.toRotationMatrix() * ColmapPcdInternalFromMap();
  *position_in_map = map_from_cam.translation;
}

}  // namespace lvba
