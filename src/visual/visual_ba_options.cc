#include "visual/visual_ba_options.h"

namespace lvba {

std::string VisualBAOptions::Check() const {
  if (pyramid_levels < 1 || pyramid_levels > 6) return "pyramid_levels must be in [1, 6]";
  if (outer_iterations < 1 || max_lm_iterations < 1) return "outer_iterations and max_lm_iterations must be >= 1";
  if (!(function_tolerance >= 0)) return "function_tolerance must be >= 0";
  if (solver != "direct" && solver != "ceres") return "solver must be direct or ceres";
  if (patch_size < 3 || patch_size % 2 == 0) return "patch_size must be odd and >= 3";
  if (grid_cell < 2) return "grid_cell must be >= 2";
  if (window < 1) return "window must be >= 1";
  if (!(support_radius > 0)) return "support_radius must be positive";
  for (double a : {alpha0, alpha1, alpha2}) {
    if (!(a >= 0 && a < 1)) return "alpha0..alpha2 must be in [0, 1)";
  }
  if (!(alpha3 >= -1 && alpha3 < 1)) return "alpha3 must be in [-1, 1)";
  if (loss != "huber" && loss != "cauchy" && loss != "none") return "loss must be huber, cauchy or none";
  if (!(loss_scale > 0) || !(outlier_factor > 1)) return "loss_scale must be > 0 and outlier_factor > 1";
  if (!(photometric_sigma > 0)) return "photometric_sigma must be positive";
  if (!(prior_rotation_deg > 0) || !(prior_translation_m > 0)) return "prior sigmas must be positive";
  if (!(extrinsic_prior_deg > 0) || !(extrinsic_prior_m > 0)) return "extrinsic prior sigmas must be positive";
  if (!(common_offset_prior_m > 0)) return "common_offset_prior_m must be positive";
  if (common_offset_window < 0 || common_offset_window == 1) return "common_offset_window must be 0 (all frames) or >= 2";
  return "";
}

}  // namespace lvba
