#pragma once
// A cost whose pose blocks are given, some of them, through another pose: the inner cost's block
// k is ties[k] * (outer block outer_of[k]), both cam_from_world (pose_manifold.h's 7 numbers), or
// that outer block as it is. How the Ceres backend keeps a rig shot's cameras rigid: Ceres has no
// tied parameter blocks, so a follower's residuals take its leader's block (and a patch between
// two cameras of one shot takes that block once, as Ceres requires). q' = q_F q and
// t' = R_F t + t_F are linear in the ambient numbers, so the chain rule is one constant 7 x 7
// matrix per tied block.

#include <memory>
#include <optional>
#include <vector>

#include <ceres/cost_function.h>

#include "geometry/rigid3.h"

namespace lvba {

class TiedPoseCost : public ceres::CostFunction {
 public:
  // Takes ownership of `inner`. `outer_of[k]`: the outer block inner block k comes from (outer
  // blocks numbered 0, 1, ... in their first use); `ties[k]`: its tie (empty: passed as is).
  TiedPoseCost(ceres::CostFunction* inner, const std::vector<int>& outer_of, const std::vector<std::optional<Rigid3d>>& ties);
  bool Evaluate(const double* const* parameters, double* residuals, double** jacobians) const override;

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  std::vector<int> outer_of_;
  std::vector<std::optional<Rigid3d>> ties_;
};

}  // namespace lvba
