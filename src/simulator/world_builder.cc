#include "simulator/world_builder.h"

#include <cmath>
#include <random>

namespace lvba {
namespace {

constexpr double kStreetSpeed = 5.0;   // m/s (18 km/h)
constexpr double kLoopRadius = 9.0;    // m
constexpr double kLoopTurns = 1.05;    // the loop always closes: it ends just past its start

std::vector<int> AddTexturedMaterials(Scene* scene, uint32_t seed, std::mt19937* rng) {
  const TextureKind kinds[] = {TextureKind::kAsphalt, TextureKind::kBrick, TextureKind::kConcrete,
                               TextureKind::kPaving, TextureKind::kWood, TextureKind::kPoster};
  std::vector<int> materials;
  for (int k = 0; k < 6; ++k) {
    scene->textures.push_back(std::make_shared<Texture>(kinds[k], seed * 31 + k));
    Material m;
    m.texture = k;
    m.texture_offset = Eigen::Vector2d((*rng)() % 1000 * 0.01, (*rng)() % 1000 * 0.01);
    materials.push_back(scene->AddMaterial(m));
  }
  return materials;  // asphalt, brick, concrete, paving, wood, poster
}

int FlatMaterial(Scene* scene, const Eigen::Vector3f& color) {
  Material m;
  m.flat_color = color;
  return scene->AddMaterial(m);
}

// A row of facades along x at lateral offset y (facing the road), from x0 to x1.
void AddFacadeRow(Scene* scene, double x0, double x1, double y, bool left_side, const std::vector<int>& textured,
                  int flat, std::mt19937* rng) {
  std::uniform_real_distribution<double> width(6, 14), height(5, 14), setback(0, 1.5);
  double x = x0;
  int index = 0;
  while (x < x1) {
    const double w = width(*rng), h = height(*rng), s = setback(*rng);
    const double yy = left_side ? y + s : -(y + s);
    // Every fourth facade is a plain painted wall: textureless, as real streets have.
    const int material = (index % 4 == 3) ? flat : textured[1 + (*rng)() % 5];
    const Eigen::Vector2d a(x, yy), b(x + w, yy);
    // Facades face the road: left of travel is -y on the left side (run -x), +y on the right.
    if (left_side) {
      scene->AddWall(b, a, 0, h, material);
    } else {
      scene->AddWall(a, b, 0, h, material);
    }
    // A side wall where this facade meets its neighbour, which sits at another setback.
    const Eigen::Vector2d back(x, yy + (left_side ? 3.0 : -3.0));
    scene->AddWall(left_side ? back : a, left_side ? a : back, 0, h, material);
    x += w;
    ++index;
  }
}

}  // namespace

Trajectory::Trajectory(std::string kind, double duration, uint32_t seed)
    : kind_(std::move(kind)), duration_(duration), phase_((seed % 1000) * 0.001 * 2 * M_PI) {}

Eigen::Vector3d Trajectory::Position(double t) const {
  if (kind_ == "loop") {
    const double angle = 2 * M_PI * kLoopTurns * t / duration_;
    // Walking bob of 2 cm at 1.8 Hz, hand height 1.4 m.
    return Eigen::Vector3d(kLoopRadius * std::cos(angle), kLoopRadius * std::sin(angle),
                           1.4 + 0.02 * std::sin(2 * M_PI * 1.8 * t));
  }
  // Street: a gentle lane change, LiDAR 1.8 m above ground.
  return Eigen::Vector3d(kStreetSpeed * t, 0.8 * std::sin(0.25 * t + phase_), 1.8);
}

Rigid3d Trajectory::WorldFromBody(double t) const {
  const double h = 1e-3;
  const Eigen::Vector3d velocity = (Position(t + h) - Position(t - h)) / (2 * h);
  const double yaw = std::atan2(velocity.y(), velocity.x());
  double roll = 0, pitch = 0;
  if (kind_ == "loop") {  // a hand-held rig sways
    roll = 0.015 * std::sin(2 * M_PI * 0.9 * t + phase_);
    pitch = 0.02 * std::sin(2 * M_PI * 0.6 * t) + 0.05;  // looking slightly down
  }
  const Eigen::Quaterniond rotation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                      Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  return Rigid3d(rotation, Position(t));
}

Scene BuildScene(const std::string& kind, double duration, uint32_t seed) {
  Scene scene;
  std::mt19937 rng(seed * 7919 + 13);
  const std::vector<int> textured = AddTexturedMaterials(&scene, seed, &rng);
  const int flat_wall = FlatMaterial(&scene, Eigen::Vector3f(0.62f, 0.58f, 0.5f));
  const int flat_box = FlatMaterial(&scene, Eigen::Vector3f(0.3f, 0.35f, 0.45f));
  const int pole = FlatMaterial(&scene, Eigen::Vector3f(0.25f, 0.25f, 0.22f));
  std::uniform_real_distribution<double> u(0, 1);
  if (kind == "loop") {
    const double r = kLoopRadius;
    // Ground, a central block and an outer courtyard wall (sides of 2 * (r + 7)).
    Quad ground{Eigen::Vector3d(-r - 8, -r - 8, 0), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 2 * r + 16, 2 * r + 16, textured[3]};
    scene.quads.push_back(ground);
    scene.AddBox(Eigen::Vector3d(-4, -4, 0), Eigen::Vector3d(4, 4, 6), textured[1]);
    const double o = r + 7;
    const Eigen::Vector2d corners[] = {{-o, -o}, {o, -o}, {o, o}, {-o, o}};
    for (int k = 0; k < 4; ++k) {
      // Counter-clockwise seen from above: left of travel, the facing side, is inside.
      const Eigen::Vector2d a = corners[k], b = corners[(k + 1) % 4];
      const int segments = 4;
      for (int s = 0; s < segments; ++s) {
        const Eigen::Vector2d p = a + (b - a) * (double(s) / segments), q = a + (b - a) * (double(s + 1) / segments);
        const int material = (k * segments + s) % 5 == 4 ? flat_wall : textured[1 + (k * segments + s) % 5];
        scene.AddWall(p, q, 0, 4 + 3 * u(rng), material);
      }
    }
    for (int k = 0; k < 6; ++k) {  // crates and poles between the path and the walls
      const double angle = 2 * M_PI * (k + 0.5 * u(rng)) / 6, radius = r + 3 + 2 * u(rng);
      const Eigen::Vector3d c(radius * std::cos(angle), radius * std::sin(angle), 0);
      scene.AddBox(c - Eigen::Vector3d(0.5, 0.5, 0), c + Eigen::Vector3d(0.5, 0.5, 0.9 + 0.6 * u(rng)),
                   k % 2 ? textured[4] : flat_box);
      const double pa = angle + 0.5;
      scene.cylinders.push_back({Eigen::Vector2d((r + 2.0) * std::cos(pa), (r + 2.0) * std::sin(pa)), 0.12, 0, 3.5, pole});
    }
    scene.Finalize();
    return scene;
  }
  // Street along +x.
  const double length = kStreetSpeed * duration;
  const double x0 = -25, x1 = length + 40;
  Quad road{Eigen::Vector3d(x0, -6, 0), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), x1 - x0, 12, textured[0]};
  scene.quads.push_back(road);
  Quad walk_left{Eigen::Vector3d(x0, 6, 0.12), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), x1 - x0, 6, textured[3]};
  Quad walk_right{Eigen::Vector3d(x0, -12, 0.12), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), x1 - x0, 6, textured[3]};
  scene.quads.push_back(walk_left);
  scene.quads.push_back(walk_right);
  const int curb = FlatMaterial(&scene, Eigen::Vector3f(0.55f, 0.55f, 0.52f));
  scene.AddWall({x1, 6}, {x0, 6}, 0, 0.12, curb);
  scene.AddWall({x0, -6}, {x1, -6}, 0, 0.12, curb);
  AddFacadeRow(&scene, x0, x1, 11.0, true, textured, flat_wall, &rng);
  AddFacadeRow(&scene, x0, x1, 11.0, false, textured, flat_wall, &rng);
  for (double x = x0 + 5; x < x1; x += 9 + 6 * u(rng)) {  // parked boxes (cars, kiosks) and poles
    const double side = u(rng) < 0.5 ? 1 : -1;
    const double y = side * (4.5 + 0.8 * u(rng));
    scene.AddBox(Eigen::Vector3d(x, y - 0.9, 0), Eigen::Vector3d(x + 3.5 + u(rng), y + 0.9, 1.3 + 0.5 * u(rng)),
                 u(rng) < 0.5 ? textured[5] : (u(rng) < 0.5 ? textured[4] : flat_box));
    scene.cylinders.push_back({Eigen::Vector2d(x + 6, -side * 6.6), 0.1 + 0.05 * u(rng), 0, 4 + 2 * u(rng), pole});
  }
  scene.Finalize();
  return scene;
}

}  // namespace lvba
