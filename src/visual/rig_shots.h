#pragma once
// The images of a rig that move as one: a shot's images, the rig's first camera leading (image ids
// follow time, and a rig's cameras need not fire in rig order: KITTI's camera 3 fires 0.6 ms
// before camera 2). Used by the visual BA (one pose per shot, D in the leader's frame) and the map
// alignment (a shot aligned as one).

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lvba {

// Groups of positions into `shots` / `cameras` (per image: its shot, its camera's rig index or
// id), each group one shot's images with the rig's first camera (the lowest) leading, groups in
// order of their first image. A shot without an image of the first camera (a dropped frame) is
// left as single images: D and the other cameras' rig corrections are relative to that camera.
// A single camera gives one group per image.
std::vector<std::vector<size_t>> RigShotGroups(const std::vector<uint32_t>& shots, const std::vector<uint32_t>& cameras);

}  // namespace lvba
