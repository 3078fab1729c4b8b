#include "simulator/texture.h"
#include "util/parallel_for.h"

#include <algorithm>
#include <cmath>

namespace lvba {
namespace {

uint32_t Hash(uint32_t x, uint32_t y, uint32_t seed) {
  uint32_t h = x * 374761393u + y * 668265263u + seed * 2246822519u;
  h = (h ^ (h >> 13)) * 1274126177u;
  return h ^ (h >> 16);
}
float Random01(uint32_t x, uint32_t y, uint32_t seed) { return (Hash(x, y, seed) & 0xffffff) / float(0xffffff); }

// Value noise with period `period` lattice cells (so the texture tiles), smoothstep-interpolated.
float ValueNoise(double x, double y, int period, uint32_t seed) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const float sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
  auto v = [&](int i, int j) {
    return Random01(static_cast<uint32_t>(((i % period) + period) % period),
                    static_cast<uint32_t>(((j % period) + period) % period), seed);
  };
  const float a = v(x0, y0) + sx * (v(x0 + 1, y0) - v(x0, y0));
  const float b = v(x0, y0 + 1) + sx * (v(x0 + 1, y0 + 1) - v(x0, y0 + 1));
  return a + sy * (b - a);
}

// Fractal sum over octaves from `coarse` cells per tile up to the texel scale; in [0, 1].
float Fbm(int u, int v, int size, int coarse, float persistence, uint32_t seed) {
  float sum = 0, norm = 0, amplitude = 1;
  for (int cells = coarse; cells <= size / 2; cells *= 2) {
    sum += amplitude * ValueNoise(double(u) * cells / size, double(v) * cells / size, cells, seed + cells);
    norm += amplitude;
    amplitude *= persistence;
  }
  return sum / norm;
}

Eigen::Vector3f Mix(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float s) { return a + s * (b - a); }

Eigen::Vector3f Texel(TextureKind kind, int u, int v, int size, uint32_t seed) {
  const float grain = Fbm(u, v, size, 64, 0.7f, seed);
  const float blotch = Fbm(u, v, size, 4, 0.55f, seed + 99);
  switch (kind) {
    case TextureKind::kAsphalt: {
      const float speck = Random01(u, v, seed + 7) > 0.985f ? 0.25f : 0.0f;
      const float g = 0.18f + 0.22f * grain + 0.08f * blotch + speck;
      return Eigen::Vector3f(g, g, 1.03f * g);
    }
    case TextureKind::kBrick: {
      const int row_h = 8, brick_w = 24, mortar = 1;  // texels: 8 cm x 24 cm bricks
      const int row = v / row_h;
      const int shifted = u + (row % 2) * brick_w / 2;
      const bool is_mortar = (v % row_h) < mortar || (shifted % brick_w) < mortar;
      if (is_mortar) return Eigen::Vector3f(0.62f, 0.6f, 0.55f) * (0.85f + 0.2f * grain);
      const float tone = Random01(shifted / brick_w, row, seed + 3);
      const Eigen::Vector3f base = Mix(Eigen::Vector3f(0.45f, 0.17f, 0.1f), Eigen::Vector3f(0.62f, 0.32f, 0.2f), tone);
      return base * (0.75f + 0.45f * grain);
    }
    case TextureKind::kConcrete: {
      const float g = 0.35f + 0.25f * blotch + 0.15f * grain;
      return Eigen::Vector3f(g, 0.97f * g, 0.9f * g);
    }
    case TextureKind::kPaving: {
      const int tile = 30;
      const bool grout = (u % tile) < 2 || (v % tile) < 2;
      const float tone = Random01(u / tile, v / tile, seed + 5);
      const float g = grout ? 0.2f : 0.42f + 0.18f * tone + 0.15f * grain;
      return Eigen::Vector3f(g, 0.95f * g, 0.88f * g);
    }
    case TextureKind::kWood: {
      const float rings = 0.5f + 0.5f * std::sin(0.35f * v + 6.0f * Fbm(u, v, size, 8, 0.5f, seed + 11));
      const Eigen::Vector3f dark(0.3f, 0.18f, 0.08f), light(0.55f, 0.38f, 0.2f);
      return Mix(dark, light, 0.6f * rings + 0.4f * grain);
    }
    case TextureKind::kPoster: {
      const float r = Fbm(u, v, size, 8, 0.65f, seed + 21), g = Fbm(u, v, size, 8, 0.65f, seed + 22),
                  b = Fbm(u, v, size, 8, 0.65f, seed + 23);
      const float stripes = ((u / 6 + v / 9) % 2) ? 0.1f : 0.0f;
      return Eigen::Vector3f(0.1f + 0.6f * r + stripes, 0.1f + 0.6f * g, 0.1f + 0.6f * b);
    }
  }
  return Eigen::Vector3f::Constant(0.5f);
}

}  // namespace

Texture::Texture(TextureKind kind, uint32_t seed, int size, double texel_size)
    : size_(size), texel_size_(texel_size), texels_(size_t(size) * size) {
  ParallelFor(size, [&](int v) {
    for (int u = 0; u < size; ++u) {
      texels_[size_t(v) * size + u] = Texel(kind, u, v, size, seed).cwiseMax(0.0f).cwiseMin(0.75f);
    }
  });
}

Eigen::Vector3f Texture::Lookup(double s, double t) const {
  // Texel centres at integer + 0.5, as in an image.
  const double x = s / texel_size_ - 0.5, y = t / texel_size_ - 0.5;
  const double fx0 = std::floor(x), fy0 = std::floor(y);
  const float ax = static_cast<float>(x - fx0), ay = static_cast<float>(y - fy0);
  // One wrap per axis (the modulo of a 64-bit value was a sixth of the simulator's time); the
  // next texel is the wrapped one's neighbour.
  auto wrap = [&](double i) { return static_cast<int>(((static_cast<long long>(i) % size_) + size_) % size_); };
  const int x0 = wrap(fx0), y0 = wrap(fy0);
  const int x1 = x0 + 1 == size_ ? 0 : x0 + 1, y1 = y0 + 1 == size_ ? 0 : y0 + 1;
  const Eigen::Vector3f& a = texels_[size_t(y0) * size_ + x0];
  const Eigen::Vector3f& b = texels_[size_t(y0) * size_ + x1];
  const Eigen::Vector3f& c = texels_[size_t(y1) * size_ + x0];
  const Eigen::Vector3f& d = texels_[size_t(y1) * size_ + x1];
  return (1 - ay) * ((1 - ax) * a + ax * b) + ay * ((1 - ax) * c + ax * d);
}

}  // namespace lvba
