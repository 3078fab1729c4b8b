#pragma once
// Scene layouts and body trajectories of the simulator, chosen together so the sensors always see
// structure: "street" is a car driving between facades with parked boxes and poles; "loop" is a
// handheld rig walking around a courtyard block and back to its start (revisits matter for global
// constraints): it makes 1.05 turns over the recording whatever the frame count, so its speed
// scales with 1 / frames.

#include <cstdint>
#include <string>

#include "geometry/rigid3.h"
#include "simulator/scene.h"

namespace lvba {

// world_from_body(t) of a smooth trajectory; body frame x forward, y left, z up.
class Trajectory {
 public:
  Trajectory(std::string kind, double duration, uint32_t seed);
  Rigid3d WorldFromBody(double t) const;
  double duration() const { return duration_; }

 private:
  Eigen::Vector3d Position(double t) const;
  std::string kind_;
  double duration_;
  double phase_;
};

// The scene for a trajectory kind; deterministic for the seed.
Scene BuildScene(const std::string& kind, double duration, uint32_t seed);

}  // namespace lvba
