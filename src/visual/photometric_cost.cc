#include "visual/photometric_cost.h"

#include <algorithm>
#include <cmath>

#include "visual/pose_manifold.h"

#include "geometry/rigid3.h"

namespace lvba {
void PoseToBlock(const Rigid3d& p, double* b) {
  b[0] = p.rotation.x(), b[1] = p.rotation.y(), b[2] = p.rotation.z(), b[3] = p.rotation.w();
  b[4] = p.translation.x(), b[5] = p.translation.y(), b[6] = p.translation.z();
}

Rigid3d BlockToPose(const double* b) {
  return Rigid3d(Eigen::Quaterniond(b[3], b[0], b[1], b[2]), Eigen::Vector3d(b[4], b[5], b[6]));
}

PatchWarp::PatchWarp(const ReferencePatch& patch, const Rigid3d& ref_from_world, const Rigid3d& target_from_world,
                     const Camera& camera, int level)
    : patch_(patch), camera_(camera), scale_(1.0 / std::pow(2.0, level)) {
  const Eigen::Matrix3d r_ref = ref_from_world.rotation.toRotationMatrix();
  const Eigen::Matrix3d r_target = target_from_world.rotation.toRotationMatrix();
  const Eigen::Vector3d centre = -(r_ref.transpose() * ref_from_world.translation);
  q_ = r_target * r_ref.transpose();
  w_ = r_ref * patch.normal;
  b_ = r_target * centre + target_from_world.translation;
  k_ = patch.normal.dot(patch.point - centre);
  pinhole_ = camera.model_id == CameraModelId::kPinhole || camera.model_id == CameraModelId::kSimplePinhole;
  if (pinhole_) {
    const OpenCVParams c = ToOpenCVParams(camera.model_id, camera.params);
    fx_ = c.fx * scale_, fy_ = c.fy * scale_, cx_ = c.cx * scale_, cy_ = c.cy * scale_;
  }
}

bool PatchWarp::Project(const Eigen::Vector3d& x, bool with_d_proj, Pixel* out) const {
  out->nd = w_.dot(x);
  if (std::abs(out->nd) < 1e-9) return false;
  out->s = k_ / out->nd;  // ray length to the plane, in units of the world direction R_r^T x
  if (!(out->s > 0)) return false;
  out->qx = q_ * x;
  out->in_target = b_ + out->s * out->qx;
  const Eigen::Vector3d& xt = out->in_target;
  if (xt.z() < 1e-3) return false;
  if (pinhole_) {
    const double inv_z = 1.0 / xt.z();
    const double u = xt.x() * inv_z, v = xt.y() * inv_z;
    out->pixel = Eigen::Vector2d(fx_ * u + cx_, fy_ * v + cy_);
    if (with_d_proj) out->d_proj << fx_ * inv_z, 0, -fx_ * u * inv_z, 0, fy_ * inv_z, -fy_ * v * inv_z;
  } else {
    out->pixel = camera_.ImgFromCam(xt, with_d_proj ? &out->d_proj : nullptr) * scale_;
    if (with_d_proj) out->d_proj *= scale_;
  }
  return true;
}

// Target: X_t <- Exp(phi) X_t + rho, so d X_t = [-[X_t]x, I].
// Reference: the ray (centre c, direction d) moves; the hit X = c + s d on the fixed plane has
// dX/dc = M and dX/dd = s M with M = I - d n^T / (n^T d). Under the left perturbation of
// ref_from_world, dc = -R^T rho and dd = R^T [x]x phi. In the target frame
// R_t M R^T = Q - Q x w^T / nd =: A, so d X_t = [s A [x]x, -A].
Eigen::Matrix<double, 2, 12> PatchWarp::Jacobian(const Eigen::Vector3d& x, const Pixel& p) const {
  Eigen::Matrix<double, 2, 12> j;
  const Eigen::Matrix<double, 2, 3> b = p.d_proj * q_ - ((p.d_proj * p.qx) / p.nd) * w_.transpose();  // d_proj A
  for (int row = 0; row < 2; ++row) {
    // A row r of B times [x]x is (r x x)^T.
    j.block<1, 3>(row, 0) = p.s * Eigen::Vector3d(b.row(row).transpose()).cross(x).transpose();
  }
  j.block<2, 3>(0, 3) = -b;
  j.block<2, 3>(0, 6) = -p.d_proj * SkewSymmetric(p.in_target);
  j.block<2, 3>(0, 9) = p.d_proj;
  return j;
}

bool PatchWarp::Warp(size_t i, Eigen::Vector2d* pixel, Eigen::Matrix<double, 2, 6>* d_ref,
                     Eigen::Matrix<double, 2, 6>* d_target) const {
  Pixel p;
  const bool jacobians = d_ref != nullptr || d_target != nullptr;
  if (!Project(patch_.rays[i], jacobians, &p)) return false;
  *pixel = p.pixel;
  if (jacobians) {
    const Eigen::Matrix<double, 2, 12> j = Jacobian(patch_.rays[i], p);
    if (d_ref != nullptr) *d_ref = j.leftCols<6>();
    if (d_target != nullptr) *d_target = j.rightCols<6>();
  }
  return true;
}

bool WarpToTarget(const ReferencePatch& patch, size_t i, const Rigid3d& ref_from_world, const Rigid3d& target_from_world,
                  const Camera& camera, int level, Eigen::Vector2d* pixel, Eigen::Matrix<double, 2, 6>* d_ref,
                  Eigen::Matrix<double, 2, 6>* d_target) {
  return PatchWarp(patch, ref_from_world, target_from_world, camera, level).Warp(i, pixel, d_ref, d_target);
}

Eigen::Matrix3d PlaneHomography(const Eigen::Matrix3d& k, const Rigid3d& ref_from_world, const Rigid3d& target_from_world,
                                const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  // The paper's symbols: R, t are world_from_cam (t = camera position).
  const Rigid3d world_from_ref = ref_from_world.Inverse(), world_from_target = target_from_world.Inverse();
  const Eigen::Matrix3d r_r = world_from_ref.rotation.toRotationMatrix(), r_t = world_from_target.rotation.toRotationMatrix();
  const Eigen::Vector3d& t_r = world_from_ref.translation;
  const Eigen::Vector3d& t_t = world_from_target.translation;
  return k * r_t.transpose() * (n.dot(p - t_r) * Eigen::Matrix3d::Identity() + (t_r - t_t) * n.transpose()) * r_r * k.inverse();
}

PhotometricCost::PhotometricCost(const ReferencePatch* patch, const FloatImage* target, const Camera* camera, int level,
                                 double sigma, bool weighted)
    : patch_(patch), target_(target), camera_(camera), level_(level), inv_sigma_(1.0 / sigma), weighted_(weighted) {
  set_num_residuals(static_cast<int>(3 * patch->rays.size()));
  *mutable_parameter_block_sizes() = {7, 7, 1, 1};
}

// One pass over the patch. For each pixel i that lands inside the target, `pixel_sink(warp, i, p,
// r, g, d_eps_ref, d_eps_target)` gets the projected pixel p, its three residuals r and the weighted
// image gradient g (3 x 2, one row per channel), so that a residual row's pose Jacobian is
// g.row(c) * warp.Jacobian(ray, p); pixels outside give zero residuals and no call. Everything is
// on the stack: this runs once per residual block and LM iteration, the hot loop of the visual BA.
template <typename PixelSink>
void PhotometricCost::EvaluatePixels(double const* const* parameters, double* residuals, bool jacobians,
                                     PixelSink&& pixel_sink) const {
  const Rigid3d ref = BlockToPose(parameters[0]), target = BlockToPose(parameters[1]);
  const double eps_r = parameters[2][0], eps_t = parameters[3][0];
  const double a = 1.0 / (eps_r * eps_r) + 1.0 / (eps_t * eps_t);
  const double w = (weighted_ ? 1.0 / std::sqrt(a) : 1.0) * inv_sigma_;
  // dw/d eps = a^(-3/2) eps^-3 (zero when unweighted).
  const double dw_r = weighted_ ? inv_sigma_ * std::pow(a, -1.5) / (eps_r * eps_r * eps_r) : 0.0;
  const double dw_t = weighted_ ? inv_sigma_ * std::pow(a, -1.5) / (eps_t * eps_t * eps_t) : 0.0;
  const PatchWarp warp(*patch_, ref, target, *camera_, level_);
  PatchWarp::Pixel p;
  for (size_t i = 0; i < patch_->rays.size(); ++i) {
    Eigen::Vector3d value, gx, gy;
    double* r = residuals + 3 * i;
    if (!warp.Project(patch_->rays[i], jacobians, &p) ||
        !target_->Sample(p.pixel.x(), p.pixel.y(), &value, jacobians ? &gx : nullptr, jacobians ? &gy : nullptr)) {
      r[0] = r[1] = r[2] = 0;
      continue;
    }
    const Eigen::Vector3d& color = patch_->colors[i];
    const Eigen::Vector3d e = value / eps_t - color / eps_r;
    Eigen::Map<Eigen::Vector3d> pixel_residuals(r);
    pixel_residuals = w * e;
    if (!jacobians) continue;
    Eigen::Matrix<double, 3, 2> g;
    g << gx, gy;
    g *= w / eps_t;
    const Eigen::Vector3d d_eps_r = dw_r * e + (w / (eps_r * eps_r)) * color;
    const Eigen::Vector3d d_eps_t = dw_t * e - (w / (eps_t * eps_t)) * value;
    pixel_sink(warp, i, p, Eigen::Map<const Eigen::Vector3d>(r), g, d_eps_r, d_eps_t);
  }
}

// Row by row (Ceres' layout): `row_sink(row, d_ref, d_target, d_eps_ref, d_eps_target)`, zero rows
// for pixels outside the target.
template <typename RowSink>
void PhotometricCost::EvaluateRows(double const* const* parameters, double* residuals, bool jacobians,
                                   RowSink&& row_sink) const {
  if (!jacobians) {
    EvaluatePixels(parameters, residuals, false,
                   [](const auto&, size_t, const auto&, const auto&, const auto&, const auto&, const auto&) {});
    return;
  }
  // Zero rows first; the pixels inside the target overwrite theirs.
  const Eigen::Matrix<double, 1, 6> zero = Eigen::Matrix<double, 1, 6>::Zero();
  for (int row = 0; row < num_residuals(); ++row) row_sink(row, zero, zero, 0.0, 0.0);
  EvaluatePixels(parameters, residuals, true,
                 [&](const PatchWarp& warp, size_t i, const PatchWarp::Pixel& p, const Eigen::Vector3d&,
                     const Eigen::Matrix<double, 3, 2>& g, const Eigen::Vector3d& er, const Eigen::Vector3d& et) {
                   const Eigen::Matrix<double, 2, 12> jw = warp.Jacobian(patch_->rays[i], p);
                   for (int c = 0; c < 3; ++c) {
                     const Eigen::Matrix<double, 1, 12> row = g.row(c) * jw;
                     row_sink(static_cast<int>(3 * i + c), row.leftCols<6>(), row.rightCols<6>(), er[c], et[c]);
                   }
                 });
}

bool PhotometricCost::EvaluateTangent(double const* const* parameters, double* residuals, Eigen::MatrixXd* d_ref_pose,
                                      Eigen::MatrixXd* d_target_pose, Eigen::VectorXd* d_eps_ref,
                                      Eigen::VectorXd* d_eps_target) const {
  const bool jac = d_ref_pose != nullptr;
  if (jac) {
    const int n = num_residuals();
    d_ref_pose->resize(n, 6), d_target_pose->resize(n, 6), d_eps_ref->resize(n), d_eps_target->resize(n);
  }
  EvaluateRows(parameters, residuals, jac,
               [&](int row, const Eigen::Matrix<double, 1, 6>& jr, const Eigen::Matrix<double, 1, 6>& jt, double er, double et) {
                 d_ref_pose->row(row) = jr;
                 d_target_pose->row(row) = jt;
                 (*d_eps_ref)[row] = er;
                 (*d_eps_target)[row] = et;
               });
  return true;
}

bool PhotometricCost::NormalEquations(double const* const* parameters, Matrix14* jtj, Vector14* jtr,
                                      double* squared_norm) const {
  for (int k : {2, 3}) {
    if (!(parameters[k][0] >= kMinExposure && parameters[k][0] <= kMaxExposure)) return false;
  }
  thread_local std::vector<double> residuals;
  residuals.resize(num_residuals());
  // Per pixel the three channels share the warp Jacobian jw, so the pose block is jw^T S jw with
  // S = g^T g (2 x 2): a fraction of the work of three 14-column rank updates. (Taking the patch's
  // mean jw for every pixel, as DSO does, saves a fifth of the solve but moves the optimum reached
  // on a non-smooth cost by 0.002 deg; measured in BENCHMARKS.md.)
  Eigen::Matrix<double, 12, 12> pose = Eigen::Matrix<double, 12, 12>::Zero();
  Eigen::Matrix<double, 12, 2> pose_eps = Eigen::Matrix<double, 12, 2>::Zero();
  Eigen::Matrix2d eps = Eigen::Matrix2d::Zero();
  Eigen::Matrix<double, 12, 1> g_pose = Eigen::Matrix<double, 12, 1>::Zero();
  Eigen::Vector2d g_eps = Eigen::Vector2d::Zero();
  EvaluatePixels(parameters, residuals.data(), true,
                 [&](const PatchWarp& warp, size_t i, const PatchWarp::Pixel& p, const Eigen::Vector3d& r,
                     const Eigen::Matrix<double, 3, 2>& g, const Eigen::Vector3d& er, const Eigen::Vector3d& et) {
                   const Eigen::Matrix<double, 2, 12> jw = warp.Jacobian(patch_->rays[i], p);
                   Eigen::Matrix<double, 3, 2> d_eps;
                   d_eps << er, et;
                   // lazyProduct: coefficient-wise code for these small fixed sizes, not Eigen's GEMM.
                   const Eigen::Matrix2d s = g.transpose().lazyProduct(g);
                   const Eigen::Matrix<double, 12, 2> jw_t_s = jw.transpose().lazyProduct(s);
                   pose.noalias() += jw_t_s.lazyProduct(jw);
                   pose_eps.noalias() += jw.transpose().lazyProduct(g.transpose().lazyProduct(d_eps));
                   eps.noalias() += d_eps.transpose().lazyProduct(d_eps);
                   g_pose.noalias() += jw.transpose().lazyProduct(g.transpose() * r);
                   g_eps.noalias() += d_eps.transpose() * r;
                 });
  jtj->topLeftCorner<12, 12>() = pose;
  jtj->topRightCorner<12, 2>() = pose_eps;
  jtj->bottomRightCorner<2, 2>() = eps;
  jtj->bottomLeftCorner<2, 12>() = pose_eps.transpose();
  jtr->head<12>() = g_pose;
  jtr->tail<2>() = g_eps;
  *squared_norm = Eigen::Map<const Eigen::VectorXd>(residuals.data(), residuals.size()).squaredNorm();
  return true;
}

bool PhotometricCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  for (int k : {2, 3}) {
    if (!(parameters[k][0] >= kMinExposure && parameters[k][0] <= kMaxExposure)) return false;
  }
  if (jacobians == nullptr) {
    EvaluateRows(parameters, residuals, false, [](int, const auto&, const auto&, double, double) {});
    return true;
  }
  // Ceres wants ambient (7-column, row-major) pose Jacobians: tangent row x (6 x 7) per row,
  // written straight into its buffers.
  using Row7 = Eigen::Map<Eigen::Matrix<double, 1, 7>>;
  const Eigen::Matrix<double, 6, 7> to_ambient_ref = TangentToAmbient(parameters[0]);
  const Eigen::Matrix<double, 6, 7> to_ambient_target = TangentToAmbient(parameters[1]);
  EvaluateRows(parameters, residuals, true,
               [&](int row, const Eigen::Matrix<double, 1, 6>& jr, const Eigen::Matrix<double, 1, 6>& jt, double er, double et) {
                 if (jacobians[0] != nullptr) Row7(jacobians[0] + 7 * row) = jr * to_ambient_ref;
                 if (jacobians[1] != nullptr) Row7(jacobians[1] + 7 * row) = jt * to_ambient_target;
                 if (jacobians[2] != nullptr) jacobians[2][row] = er;
                 if (jacobians[3] != nullptr) jacobians[3][row] = et;
               });
  return true;
}

}  // namespace lvba
