#include "evaluation/map_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lvba {

bool RenderModeFromName(const std::string& name, RenderMode* mode) {
  if (name == "points") {
    *mode = RenderMode::kPoints;
  } else if (name == "splat") {
    *mode = RenderMode::kSplat;
  } else {
    return false;
  }
  return true;
}

const char* RenderModeName(RenderMode mode) { return mode == RenderMode::kPoints ? "points" : "splat"; }

std::string RenderOptions::Check() const {
  if (!(voxel_size > 0)) return "voxel_size must be positive";
  if (!(max_splat_half_size >= 0.5)) return "max_splat_half_size must be >= 0.5 pixels";
  if (!(min_depth > 0)) return "min_depth must be positive";
  return "";
}

double RenderedImage::Coverage() const {
  if (valid.empty()) return 0.0;
  size_t n = 0;
  for (uint8_t v : valid) n += v;
  return double(n) / valid.size();
}

RenderedImage RenderRadianceMap(const RadianceMap& map, const Camera& camera, const Rigid3d& cam_from_world,
                                double exposure, const RenderOptions& options) {
  const int w = static_cast<int>(camera.width), h = static_cast<int>(camera.height);
  RenderedImage out;
  out.image = ImageRgb8(w, h);
  out.valid.assign(size_t(w) * h, 0);
  out.depth.assign(size_t(w) * h, std::numeric_limits<float>::infinity());
  std::vector<int> winner(size_t(w) * h, -1);
  const Eigen::Matrix3d rotation = cam_from_world.rotation.toRotationMatrix();
  const double focal = camera.CalibrationMatrix()(0, 0);
  for (size_t i = 0; i < map.Size(); ++i) {
    const Eigen::Vector3d pc = rotation * map.xyz[i].cast<double>() + cam_from_world.translation;
    if (pc.z() < options.min_depth) continue;
    const Eigen::Vector2d px = camera.ImgFromCam(pc);
    const float depth = static_cast<float>(pc.z());
    if (options.mode == RenderMode::kPoints) {
      // Pixel (i, j) spans [i, i + 1) x [j, j + 1): its centre is at +0.5, as in COLMAP.
      if (!(px.x() >= 0 && px.y() >= 0 && px.x() < w && px.y() < h)) continue;
      const size_t k = size_t(px.y()) * w + size_t(px.x());
      if (depth < out.depth[k]) out.depth[k] = depth, winner[k] = static_cast<int>(i);
      continue;
    }
    const double half = std::clamp(0.5 * focal * options.voxel_size / pc.z(), 0.5, options.max_splat_half_size);
    // Off the image (or not finite): nothing to draw, and the casts below would be undefined.
    if (!(px.x() + half >= 0 && px.x() - half < w && px.y() + half >= 0 && px.y() - half < h)) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(px.x() - half)));
    const int x1 = std::min(w - 1, static_cast<int>(std::ceil(px.x() + half)) - 1);
    const int y0 = std::max(0, static_cast<int>(std::floor(px.y() - half)));
    const int y1 = std::min(h - 1, static_cast<int>(std::ceil(px.y() + half)) - 1);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const size_t k = size_t(y) * w + x;
        if (depth < out.depth[k]) out.depth[k] = depth, winner[k] = static_cast<int>(i);
      }
    }
  }
  for (size_t k = 0; k < winner.size(); ++k) {
    if (winner[k] < 0) continue;
    out.valid[k] = 1;
    const Eigen::Vector3f c = static_cast<float>(exposure) * map.radiance[winner[k]];
    uint8_t* px = out.image.data.data() + k * 3;
    for (int ch = 0; ch < 3; ++ch) px[ch] = ToByte(c[ch]);
  }
  return out;
}

}  // namespace lvba
