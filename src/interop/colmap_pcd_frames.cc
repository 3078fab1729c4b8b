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
  // Camera y points down in the image: its world direction, averaged, is "down".
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (const CameraFrame& f : d.camera_frames) up -= f.world_from_cam.rotation * Eigen::Vector3d::UnitY();
  up = up.norm() > 1e-9 ? Eigen::Vector3d(up.normalized()) : Eigen::Vector3d::UnitZ();
  Eigen::Vector3d forward = d.camera_frames.empty() ? Eigen::Vector3d::UnitX()
                                                    : Eigen::Vector3d(d.camera_frames[0].world_from_cam.rotation * Eigen::Vector3d::UnitZ());
  forward -= forward.dot(up) * up;
  if (forward.norm() < 1e-6) forward = up.unitOrthogonal();
  forward.normalize();
  Eigen::Matrix3d world_from_map;
  world_from_map.col(0) = forward;
  world_from_map.col(1) = up.cross(forward);
  world_from_map.col(2) = up;
  return Rigid3d(Eigen::Quaterniond(world_from_map.transpose()).normalized(), Eigen::Vector3d::Zero());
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
