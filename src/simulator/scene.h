#pragma once
// The simulator's world: textured rectangles (ground, facades, box faces) and vertical cylinders
// (poles), intersected by rays for both the camera and the LiDAR, so images and scans see exactly
// the same surfaces. Radiance is view-independent (Lambertian albedo with fixed sun shading), the
// assumption of the paper's photometric model.

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "simulator/texture.h"

namespace lvba {

struct Material {
  int texture = -1;  // index into Scene::textures, or -1 for a flat (textureless) colour
  Eigen::Vector3f flat_color = Eigen::Vector3f::Constant(0.5f);
  Eigen::Vector2d texture_offset = Eigen::Vector2d::Zero();  // metres, so equal textures differ
};

// origin + s * u_axis + t * v_axis, s in [0, u_length], t in [0, v_length]; normal = u x v.
struct Quad {
  Eigen::Vector3d origin, u_axis, v_axis;
  double u_length = 0, v_length = 0;
  int material = 0;
};

struct Cylinder {
  Eigen::Vector2d center_xy;
  double radius = 0.1, z_min = 0, z_max = 3;
  int material = 0;
};

struct RayHit {
  double distance = 0;
  Eigen::Vector3d point, normal;
  Eigen::Vector3f radiance;
};

class Scene {
 public:
  std::vector<std::shared_ptr<const Texture>> textures;
  std::vector<Material> materials;
  std::vector<Quad> quads;
  std::vector<Cylinder> cylinders;

  // Builds the bounding volume hierarchy; call after the last primitive is added (BuildScene does).
  void Finalize();
  // Nearest hit along origin + d * direction (unit), 0 < d < max_distance.
  bool Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_distance,
                 RayHit* hit) const;
  // Sky colour for rays that hit nothing (cameras only; LiDAR gets no return).
  Eigen::Vector3f Sky(const Eigen::Vector3d& direction) const;

  int AddMaterial(const Material& material);
  // A box on the ground: 5 visible faces (no bottom), all with `material`.
  void AddBox(const Eigen::Vector3d& min_corner, const Eigen::Vector3d& max_corner, int material);
  // A vertical wall from (x0, y0) to (x1, y1), z in [z_min, z_max], facing left of the direction.
  void AddWall(const Eigen::Vector2d& from, const Eigen::Vector2d& to, double z_min, double z_max, int material);

 private:
  struct Node {
    Eigen::Vector3d lo, hi;
    int first = 0, count = 0;  // leaf: primitives [first, first + count) of order_
    int left = -1, right = -1;
  };
  int BuildNode(int first, int count, std::vector<Eigen::Vector3d>* lo, std::vector<Eigen::Vector3d>* hi);
  // Primitive p < quads.size() is a quad, else cylinder p - quads.size(). Returns the hit distance
  // (or +inf) and the surface coordinates.
  double IntersectPrimitive(int p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double best, double* s,
                            double* t) const;

  std::vector<Node> nodes_;
  std::vector<int> order_;
  std::vector<Eigen::Vector3d> quad_normals_;

  Eigen::Vector3f Shade(const Material& material, double s, double t, const Eigen::Vector3d& normal) const;
};

}  // namespace lvba
