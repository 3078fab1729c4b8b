#include <ceres/manifold_test_utils.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/jacobian_check.h"

#include <ceres/autodiff_cost_function.h>

#include <random>

#include "visual/photometric_cost.h"
#include "visual/pose_manifold.h"

namespace lvba {
namespace {

// A smooth synthetic image, so the bilinear interpolant is close to the function it samples.
FloatImage SmoothImage(int w, int h, double phase) {
  FloatImage image;
  image.width = w, image.height = h;
  image.rgb.resize(size_t(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        image.rgb[(size_t(y) * w + x) * 3 + c] =
            static_cast<float>(120 + 60 * std::sin(0.11 * x + 0.07 * y + phase + c) + 30 * std::cos(0.05 * x * (c + 1) - 0.13 * y));
      }
  return image;
}

Camera TestCamera() {
  Camera camera;
  camera.camera_id = 1;
  camera.model_id = CameraModelId::kPinhole;
  camera.width = 320, camera.height = 240;
  camera.params = {250, 250, 160, 120};
  return camera;
}

struct PatchSetup {
  Camera camera = TestCamera();
  FloatImage target = SmoothImage(160, 120, 0.3);
  ReferencePatch patch;
  Rigid3d ref, tgt;
};

PatchSetup MakePatchSetup(std::mt19937* rng) {
  PatchSetup s;
  std::normal_distribution<double> n(0, 1);
  s.ref = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.05 * n(*rng), Eigen::Vector3d(n(*rng), n(*rng), n(*rng)).normalized())),
                  Eigen::Vector3d(0.1 * n(*rng), 0.1 * n(*rng), 0.1 * n(*rng)));
  s.tgt = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d(n(*rng), n(*rng), n(*rng)).normalized())),
                  Eigen::Vector3d(0.3, 0.05 * n(*rng), 0.1)) * s.ref;
  // A plane 5 m ahead of the reference camera, tilted.
  const Rigid3d world_from_ref = s.ref.Inverse();
  s.patch.point = world_from_ref * Eigen::Vector3d(0.2, -0.1, 5.0);
  s.patch.normal = (world_from_ref.rotation * Eigen::Vector3d(0.2, 0.1, -1.0)).normalized();
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx) {
      const Eigen::Vector2d u = s.camera.ImgFromCam(s.ref * s.patch.point) + 2.0 * Eigen::Vector2d(dx, dy);
      s.patch.rays.push_back(s.camera.CamFromImg(u));
      s.patch.colors.push_back(Eigen::Vector3d(100 + dx, 110 + dy, 120));
    }
  return s;
}

// Ceres' own checks of a manifold (Plus/Minus round trips both ways, Jacobians against numeric
// differences) at random poses, with rotations of any size between x and y.
TEST(CamFromWorldManifold, SatisfiesCeresManifoldInvariants) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  CamFromWorldManifold manifold;
  const auto random_pose = [&] {
    Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
    q.normalize();
    Eigen::Matrix<double, 7, 1> x;
    x << q.x(), q.y(), q.z(), q.w(), 10 * normal(rng), 10 * normal(rng), 10 * normal(rng);
    return x;
  };
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd x = random_pose(), y = random_pose();
    Eigen::VectorXd delta(6);
    for (int k = 0; k < 6; ++k) delta[k] = 0.5 * normal(rng);
    using namespace ceres;  // the macro names its matchers and Vector unqualified
    const double kTolerance = 1e-9;
    EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, kTolerance);
  }
}

TEST(PhotometricCost, TangentJacobiansMatchNumericDifferences) {
  std::mt19937 rng(7);
  CamFromWorldManifold manifold;
  for (int trial = 0; trial < 5; ++trial) {
    PatchSetup s = MakePatchSetup(&rng);
    PhotometricCost cost(&s.patch, &s.target, &s.camera, 1);
    double ref[7], tgt[7], er = 0.8 + 0.1 * trial, et = 1.3 - 0.1 * trial;
    PoseToBlock(s.ref, ref);
    PoseToBlock(s.tgt, tgt);
    const double* params[4] = {ref, tgt, &er, &et};
    const int n = cost.num_residuals();
    Eigen::VectorXd r0(n);
    Eigen::MatrixXd d_ref, d_tgt;
    Eigen::VectorXd d_er, d_et;
    ASSERT_TRUE(cost.EvaluateTangent(params, r0.data(), &d_ref, &d_tgt, &d_er, &d_et));
    // Residuals with one pose moved by a tangent increment, or the exposures by an offset.
    const auto residuals = [&](const double* r, const double* t, double a, double b) {
      Eigen::VectorXd out(n);
      const double* p[4] = {r, t, &a, &b};
      cost.EvaluateTangent(p, out.data(), nullptr, nullptr, nullptr, nullptr);
      return out;
    };
    for (int pose = 0; pose < 2; ++pose) {
      const auto moved = [&](const Eigen::VectorXd& delta) {
        double x[7];
        manifold.Plus(pose == 0 ? ref : tgt, delta.data(), x);
        return pose == 0 ? residuals(x, tgt, er, et) : residuals(ref, x, er, et);
      };
      EXPECT_TRUE(testing::JacobianMatchesNumeric(pose == 0 ? d_ref : d_tgt, moved, 1e-6, 1e-4))
          << "trial " << trial << " pose " << pose;
    }
    const auto exposure_moved = [&](int e) {
      return [&, e](const Eigen::VectorXd& delta) {
        return residuals(ref, tgt, er + (e == 0 ? delta[0] : 0), et + (e == 1 ? delta[0] : 0));
      };
    };
    EXPECT_TRUE(testing::JacobianMatchesNumeric(d_er, exposure_moved(0))) << "trial " << trial << " reference exposure";
    EXPECT_TRUE(testing::JacobianMatchesNumeric(d_et, exposure_moved(1))) << "trial " << trial << " target exposure";
    // Ambient Jacobians (what Ceres sees) times the manifold's PlusJacobian give the tangent ones.
    std::vector<double> j0(n * 7), j1(n * 7), j2(n), j3(n);
    double* jac[4] = {j0.data(), j1.data(), j2.data(), j3.data()};
    Eigen::VectorXd r(n);
    ASSERT_TRUE(cost.Evaluate(params, r.data(), jac));
    double plus_jacobian[42];
    manifold.PlusJacobian(ref, plus_jacobian);
    const Eigen::MatrixXd via_ambient = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>>(j0.data(), n, 7) *
                                        Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>>(plus_jacobian);
    EXPECT_LT((via_ambient - d_ref).norm(), 1e-9 * (1 + d_ref.norm()));
    manifold.PlusJacobian(tgt, plus_jacobian);
    const Eigen::MatrixXd via_ambient_t = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>>(j1.data(), n, 7) *
                                          Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>>(plus_jacobian);
    EXPECT_LT((via_ambient_t - d_tgt).norm(), 1e-9 * (1 + d_tgt.norm()));
    EXPECT_LT((Eigen::Map<Eigen::VectorXd>(j2.data(), n) - d_er).norm(), 1e-12 * (1 + d_er.norm()));
    EXPECT_LT((Eigen::Map<Eigen::VectorXd>(j3.data(), n) - d_et).norm(), 1e-12 * (1 + d_et.norm()));
    EXPECT_LT((r - r0).norm(), 1e-12 * (1 + r0.norm()));
  }
}

// The direct solver's terms are exactly J^T J and J^T r of the tangent Jacobian checked above.
TEST(PhotometricCost, NormalEquationsAreThoseOfTheTangentJacobian) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 3; ++trial) {
    PatchSetup s = MakePatchSetup(&rng);
    PhotometricCost cost(&s.patch, &s.target, &s.camera, 1, 2.0);
    double ref[7], tgt[7], er = 0.9, et = 1.2;
    PoseToBlock(s.ref, ref);
    PoseToBlock(s.tgt, tgt);
    const double* params[4] = {ref, tgt, &er, &et};
    const int n = cost.num_residuals();
    Eigen::VectorXd r(n), d_er, d_et;
    Eigen::MatrixXd d_ref, d_tgt;
    ASSERT_TRUE(cost.EvaluateTangent(params, r.data(), &d_ref, &d_tgt, &d_er, &d_et));
    Eigen::MatrixXd j(n, 14);
    j << d_ref, d_tgt, d_er, d_et;
    PhotometricCost::Matrix14 jtj;
    PhotometricCost::Vector14 jtr;
    double squared_norm = 0;
    ASSERT_TRUE(cost.NormalEquations(params, &jtj, &jtr, &squared_norm));
    const Eigen::MatrixXd expected = j.transpose() * j;
    const Eigen::MatrixXd full = jtj.selfadjointView<Eigen::Upper>();
    EXPECT_LT((full - expected).norm(), 1e-9 * expected.norm()) << trial;
    EXPECT_LT((jtr - j.transpose() * r).norm(), 1e-9 * (1 + jtr.norm())) << trial;
    EXPECT_NEAR(squared_norm, r.squaredNorm(), 1e-9 * r.squaredNorm());
    et = 100;  // out of the exposure range: refused, as Evaluate() refuses it
    EXPECT_FALSE(cost.NormalEquations(params, &jtj, &jtr, &squared_norm));
  }
}

TEST(PhotometricCost, HomographyIsIdentityForOneFrameAndMatchesPointProjection) {
  std::mt19937 rng(8);
  PatchSetup s = MakePatchSetup(&rng);
  const Eigen::Matrix3d k = s.camera.CalibrationMatrix();
  Eigen::Matrix3d h = PlaneHomography(k, s.ref, s.ref, s.patch.point, s.patch.normal);
  h /= h(2, 2);
  EXPECT_LT((h - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  h = PlaneHomography(k, s.ref, s.tgt, s.patch.point, s.patch.normal);
  for (size_t i = 0; i < s.patch.rays.size(); ++i) {
    // Warp through the plane (ray-plane intersection) = homography = projection of the plane point.
    Eigen::Vector2d warped;
    ASSERT_TRUE(WarpToTarget(s.patch, i, s.ref, s.tgt, s.camera, 0, &warped));
    const Eigen::Vector3d ref_pixel = k * s.patch.rays[i];
    const Eigen::Vector3d hu = h * ref_pixel;
    EXPECT_LT((hu.hnormalized() - warped).norm(), 1e-6);
    // The 3D point on the plane along the reference ray, projected directly.
    const Rigid3d world_from_ref = s.ref.Inverse();
    const Eigen::Vector3d d = world_from_ref.rotation * s.patch.rays[i];
    const Eigen::Vector3d c = world_from_ref.translation;
    const Eigen::Vector3d x = c + s.patch.normal.dot(s.patch.point - c) / s.patch.normal.dot(d) * d;
    EXPECT_NEAR(s.patch.normal.dot(x - s.patch.point), 0, 1e-9);
    EXPECT_LT((s.camera.ImgFromCam(s.tgt * x) - warped).norm(), 1e-6);
  }
}

}  // namespace
}  // namespace lvba
