#pragma once
// Id types with COLMAP's widths (camera_t/image_t/point2D_t: uint32, point3D_t: uint64).

#include <cstdint>
#include <limits>

namespace lvba {

using camera_t = uint32_t;
using image_t = uint32_t;
using point2D_t = uint32_t;
using point3D_t = uint64_t;

// COLMAP stores "no 3D point" as the largest uint64 in .bin files and as -1 in .txt files.
constexpr point3D_t kInvalidPoint3DId = std::numeric_limits<point3D_t>::max();

}  // namespace lvba
