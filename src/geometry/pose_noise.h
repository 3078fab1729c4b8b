#pragma once
// Random rigid errors, the simulator's noise model: used by `lvba simulate` and by
// `--perturb-cameras`, which applies the same model to any dataset's camera poses (to measure how
// the visual BA recovers from a bad start on real data).

#include <random>

#include "geometry/rigid3.h"

namespace lvba {

// gaussian: each axis of the rotation vector and of the translation is N(0, s / sqrt(3)), so the
// vectors' norms are of size `deg` and `m`; otherwise exactly `deg` about and `m` along random
// directions.
Rigid3d RandomPoseError(std::mt19937* rng, double m, double deg, bool gaussian);

}  // namespace lvba
