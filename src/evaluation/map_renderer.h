#pragma once
// Renders a radiance map into a camera (the paper's render step with its depth map): each map point
// is projected, the nearest depth wins per pixel (z-buffer), colour I = eps * r. Pixels no point
// reaches are invalid.
// - kPoints (default): a point draws the one pixel it falls in. Nothing fills holes with colour
//   from elsewhere, so a misplaced camera shows as the full colour error it causes (true against
//   noisy poses: 1.5-2x the splats' PSNR gap on the simulator, 1.4x their SSIM gap on KITTI;
//   docs/evaluation.md).
// - kSplat: a square of the point's voxel seen from the camera, half-size 0.5 * f * voxel_size /
//   depth pixels, clamped to [0.5, max_splat_half_size]: fewer holes near the camera, for pictures
//   and comparisons with figures measured before points became the default.

#include <cstdint>
#include <string>
#include <vector>

#include "evaluation/radiance_map.h"
#include "image/image.h"
#include "scene/camera.h"

namespace lvba {

enum class RenderMode { kPoints, kSplat };
// "points" / "splat"; false for any other name.
bool RenderModeFromName(const std::string& name, RenderMode* mode);
const char* RenderModeName(RenderMode mode);

struct RenderOptions {
  RenderMode mode = RenderMode::kPoints;
  double voxel_size = 0.05;           // the radiance map's voxel size
  double max_splat_half_size = 3.0;   // pixels, kSplat only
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
