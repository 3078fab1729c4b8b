#pragma once
// Procedural surface textures for the simulator: tileable RGB albedo images with detail at many
// scales (so DoG finds points at every pyramid level), looked up bilinearly in metres.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace lvba {

enum class TextureKind { kAsphalt, kBrick, kConcrete, kPaving, kWood, kPoster };

class Texture {
 public:
  // size x size texels of texel_size metres each; deterministic for (kind, seed).
  Texture(TextureKind kind, uint32_t seed, int size = 1024, double texel_size = 0.01);
  // Albedo at surface coordinates (metres), bilinear, wrapping around.
  Eigen::Vector3f Lookup(double s, double t) const;
  double texel_size() const { return texel_size_; }

 private:
  int size_;
  double texel_size_;
  std::vector<Eigen::Vector3f> texels_;
};

}  // namespace lvba
