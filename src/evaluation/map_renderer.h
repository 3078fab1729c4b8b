#pragma once
// Renders a radiance map into a camera (the paper's render step): each map point is projected and
// drawn as a square splat, nearest depth wins per pixel (z-buffer), colour I = eps * r.
// Splat footprint: the point's voxel seen from the camera, half-size 0.5 * f * voxel_size / depth
// pixels, clamped to [0.5, max_splat_half_size]: sparse LiDAR leaves few holes near the camera
// while distant points stay point-sized. Pixels no point reaches are invalid.

#include <cstdint>
#include <vector>

#include "evaluation/radiance_map.h"
#include "image/image.h"
#include "scene/camera.h"

namespace lvba {

struct RenderOptions {
  double voxel_size = 0.05;           // the radiance map's voxel size
  double max_splat_half_size = 3.0;   // pixels
  double min_depth = 0.5;             // metres
  std::string Check() const;
};

struct RenderedImage {
  ImageRgb8 image;             // exposure * radiance, rounded and clamped to 8 bits
  std::vector<uint8_t> valid;  // 1 where a map point was drawn
  std::vector<float> depth;    // metres; +inf where invalid
  double Coverage() const;
};

RenderedImage RenderRadianceMap(const RadianceMap& map, const Camera& camera, const Rigid3d& cam_from_world,
                                double exposure, const RenderOptions& options);

}  // namespace lvba
