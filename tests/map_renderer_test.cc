// The render step on hand-placed map points: which pixels a point draws in each mode, and that the
// nearest point wins a pixel.
#include <gtest/gtest.h>

#include "evaluation/map_renderer.h"

namespace lvba {
namespace {

// 20 x 10 pinhole, f = 10, principal point (10, 5); camera at the world origin looking along +z.
Camera SmallCamera() {
  Camera c;
  c.model_id = CameraModelId::kPinhole;
  c.width = 20, c.height = 10;
  c.params = {10, 10, 10, 5};
  return c;
}

// A point that projects to pixel coordinates (x, y) at the given depth.
Eigen::Vector3f PointAt(double x, double y, double depth) {
  return Eigen::Vector3f(float((x - 10) / 10 * depth), float((y - 5) / 10 * depth), float(depth));
}

size_t Drawn(const RenderedImage& r) {
  size_t n = 0;
  for (uint8_t v : r.valid) n += v;
  return n;
}

TEST(MapRenderer, PointsModeDrawsThePixelThePointFallsIn) {
  RadianceMap map;
  map.xyz = {PointAt(3.7, 2.2, 4.0)};
  map.radiance = {Eigen::Vector3f(100, 50, 25)};
  RenderOptions o;
  ASSERT_EQ(o.mode, RenderMode::kPoints);  // the default
  const RenderedImage r = RenderRadianceMap(map, SmallCamera(), Rigid3d(), 2.0, o);
  ASSERT_EQ(Drawn(r), 1u);
  const size_t k = 2 * 20 + 3;  // pixel (3, 2): centres are at +0.5
  EXPECT_EQ(r.valid[k], 1);
  EXPECT_NEAR(r.depth[k], 4.0, 1e-6);
  // Colour is exposure * radiance.
  EXPECT_EQ(r.image.data[k * 3 + 0], 200);
  EXPECT_EQ(r.image.data[k * 3 + 1], 100);
  EXPECT_EQ(r.image.data[k * 3 + 2], 50);
}

TEST(MapRenderer, NearestPointWinsAPixel) {
  RadianceMap map;
  map.xyz = {PointAt(5.5, 5.5, 8.0), PointAt(5.2, 5.9, 2.0), PointAt(5.8, 5.1, 6.0)};
  map.radiance = {Eigen::Vector3f(10, 10, 10), Eigen::Vector3f(200, 200, 200), Eigen::Vector3f(90, 90, 90)};
  const RenderedImage r = RenderRadianceMap(map, SmallCamera(), Rigid3d(), 1.0, RenderOptions());
  ASSERT_EQ(Drawn(r), 1u);
  EXPECT_EQ(r.image.data[(5 * 20 + 5) * 3], 200);
  EXPECT_NEAR(r.depth[5 * 20 + 5], 2.0, 1e-6);
}

TEST(MapRenderer, SplatModeDrawsTheVoxelFootprint) {
  RadianceMap map;
  // Half-size 0.5 * f * voxel / depth = 0.5 * 10 * 0.4 / 1 = 2 pixels around (10.5, 5.5): the
  // square [8.5, 12.5] x [3.5, 7.5] touches 5 x 5 pixels.
  map.xyz = {PointAt(10.5, 5.5, 1.0)};
  map.radiance = {Eigen::Vector3f(1, 1, 1)};
  RenderOptions o;
  o.mode = RenderMode::kSplat;
  o.voxel_size = 0.4;
  EXPECT_EQ(Drawn(RenderRadianceMap(map, SmallCamera(), Rigid3d(), 1.0, o)), 25u);
  // Far away the footprint is clamped to half-size 0.5: [10, 11] x [5, 6], one pixel.
  map.xyz = {PointAt(10.5, 5.5, 100.0)};
  EXPECT_EQ(Drawn(RenderRadianceMap(map, SmallCamera(), Rigid3d(), 1.0, o)), 1u);
  // The same near point in points mode stays one pixel.
  map.xyz = {PointAt(10.5, 5.5, 1.0)};
  o.mode = RenderMode::kPoints;
  EXPECT_EQ(Drawn(RenderRadianceMap(map, SmallCamera(), Rigid3d(), 1.0, o)), 1u);
}

TEST(MapRenderer, PointsOutsideTheImageOrTooNearAreSkipped) {
  RadianceMap map;
  map.xyz = {PointAt(-0.1, 3, 4), PointAt(20.0, 3, 4), PointAt(3, 10.0, 4), PointAt(3, 3, 0.2)};
  map.radiance.assign(4, Eigen::Vector3f(1, 1, 1));
  EXPECT_EQ(Drawn(RenderRadianceMap(map, SmallCamera(), Rigid3d(), 1.0, RenderOptions())), 0u);
}

TEST(MapRenderer, ModeNamesRoundTrip) {
  for (RenderMode mode : {RenderMode::kPoints, RenderMode::kSplat}) {
    RenderMode read = mode == RenderMode::kPoints ? RenderMode::kSplat : RenderMode::kPoints;
    ASSERT_TRUE(RenderModeFromName(RenderModeName(mode), &read));
    EXPECT_EQ(read, mode);
  }
  RenderMode unchanged = RenderMode::kSplat;
  EXPECT_FALSE(RenderModeFromName("point", &unchanged));
  EXPECT_EQ(unchanged, RenderMode::kSplat);
}

}  // namespace
}  // namespace lvba
