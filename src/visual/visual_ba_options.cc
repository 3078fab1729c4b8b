#include "visual/visual_ba_options.h"

#include <ceres/loss_function.h>

#include <cmath>

namespace lvba {

bool LossFunctionTypeFromName(const std::string& name, LossFunctionType* type) {
  if (name == "none") return *type = LossFunctionType::kTrivial, true;
  if (name == "huber") return *type = LossFunctionType::kHuber, true;
  if (name == "cauchy") return *type = LossFunctionType::kCauchy, true;
  return false;
}

std::string LossFunctionTypeName(LossFunctionType type) {
  switch (type) {
    case LossFunctionType::kTrivial: return "none";
    case LossFunctionType::kHuber: return "huber";
    case LossFunctionType::kCauchy: return "cauchy";
  }
  return "none";
}

bool VisualSolverTypeFromName(const std::string& name, VisualSolverType* type) {
  if (name == "direct") return *type = VisualSolverType::kDirect, true;
  if (name == "ceres") return *type = VisualSolverType::kCeres, true;
  return false;
}

std::string VisualSolverTypeName(VisualSolverType type) { return type == VisualSolverType::kCeres ? "ceres" : "direct"; }

ceres::LossFunction* VisualBAOptions::CreateLossFunction(int residuals, double spread_in_sigmas) const {
  // The scale is per residual; a patch block's squared norm adds `residuals` of them.
  const double s = loss_scale * spread_in_sigmas * std::sqrt(double(residuals));
  switch (loss) {
    case LossFunctionType::kTrivial: return nullptr;
    case LossFunctionType::kHuber: return new ceres::HuberLoss(s);
    case LossFunctionType::kCauchy: return new ceres::CauchyLoss(s);
  }
  return nullptr;
}

std::string VisualBAOptions::Check() const {
  if (pyramid_levels < 1 || pyramid_levels > 6) return "pyramid_levels must be in [1, 6]";
  if (outer_iterations < 1 || max_lm_iterations < 1) return "outer_iterations and max_lm_iterations must be >= 1";
  if (!(function_tolerance >= 0)) return "function_tolerance must be >= 0";
  if (patch_size < 3 || patch_size % 2 == 0) return "patch_size must be odd and >= 3";
  if (grid_cell < 2) return "grid_cell must be >= 2";
  if (window < 1) return "window must be >= 1";
  if (rig_window < 0 || rig_window > window) return "rig_window must be in [0, window]";
  if (!(support_radius > 0)) return "support_radius must be positive";
  for (double a : {alpha0, alpha1, alpha2}) {
    if (!(a >= 0 && a < 1)) return "alpha0..alpha2 must be in [0, 1)";
  }
  if (!(alpha3 >= -1 && alpha3 < 1)) return "alpha3 must be in [-1, 1)";
  if (!(loss_scale > 0) || !(outlier_factor > 1)) return "loss_scale must be > 0 and outlier_factor > 1";
  if (!(photometric_sigma > 0)) return "photometric_sigma must be positive";
  if (!(prior_rotation_deg > 0) || !(prior_translation_m > 0)) return "prior sigmas must be positive";
  if (!(extrinsic_prior_deg > 0) || !(extrinsic_prior_m > 0)) return "extrinsic prior sigmas must be positive";
  if (!(rig_prior_deg > 0) || !(rig_prior_m > 0)) return "rig prior sigmas must be positive";
  if (!(rig_tie_deg > 0) || !(rig_tie_m > 0)) return "rig tie sigmas must be positive";
  if (!(extrinsic_min_chi2 >= 0)) return "extrinsic_min_chi2 must be >= 0";
  if (!(common_offset_prior_m > 0)) return "common_offset_prior_m must be positive";
  if (common_offset_window < 0 || common_offset_window == 1) return "common_offset_window must be 0 (all frames) or >= 2";
  return "";
}

}  // namespace lvba
