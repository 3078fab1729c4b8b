#include <gtest/gtest.h>

#include "support/jacobian_check.h"

#include <random>

#include "camera/camera_model.h"
#include "scene/camera.h"

namespace lvba {
namespace {

const std::vector<std::pair<CameraModelId, std::vector<double>>>& ExampleCameras() {
  static const std::vector<std::pair<CameraModelId, std::vector<double>>> cameras = {
      {CameraModelId::kSimplePinhole, {700, 320, 240}},
      {CameraModelId::kPinhole, {700, 720, 321, 239}},
      {CameraModelId::kSimpleRadial, {700, 320, 240, -0.08}},
      {CameraModelId::kRadial, {700, 320, 240, -0.1, 0.03}},
      {CameraModelId::kOpenCV, {700, 720, 321, 239, -0.12, 0.04, 0.001, -0.0015}},
  };
  return cameras;
}

TEST(CameraModel, IdsNamesAndParameterCountsAreColmaps) {
  EXPECT_EQ(CameraModelName(static_cast<CameraModelId>(0)), "SIMPLE_PINHOLE");
  EXPECT_EQ(CameraModelName(static_cast<CameraModelId>(1)), "PINHOLE");
  EXPECT_EQ(CameraModelName(static_cast<CameraModelId>(2)), "SIMPLE_RADIAL");
  EXPECT_EQ(CameraModelName(static_cast<CameraModelId>(3)), "RADIAL");
  EXPECT_EQ(CameraModelName(static_cast<CameraModelId>(4)), "OPENCV");
  const int counts[] = {3, 4, 4, 5, 8};
  for (int id = 0; id < 5; ++id) {
    const auto model = static_cast<CameraModelId>(id);
    EXPECT_EQ(CameraModelNumParams(model), counts[id]);
    EXPECT_EQ(CameraModelFromName(CameraModelName(model)), model);
  }
  EXPECT_EQ(CameraModelFromName("FISHEYE"), CameraModelId::kInvalid);
  EXPECT_FALSE(IsKnownCameraModelId(5));
}

TEST(CameraModel, PinholeProjectionByHand) {
  // u = fx * X/Z + cx, v = fy * Y/Z + cy.
  const Eigen::Vector2d px = CameraModelImgFromCam(CameraModelId::kPinhole, {500, 400, 320, 240},
                                                   Eigen::Vector3d(1, -2, 4));
  EXPECT_DOUBLE_EQ(px.x(), 500 * 0.25 + 320);
  EXPECT_DOUBLE_EQ(px.y(), 400 * -0.5 + 240);
}

TEST(CameraModel, RadialDistortionByHand) {
  // RADIAL: u' = u (1 + k1 r^2 + k2 r^4).
  const double u = 0.2, v = -0.1, r2 = u * u + v * v, k1 = -0.1, k2 = 0.03;
  const Eigen::Vector2d px = CameraModelImgFromCam(CameraModelId::kRadial, {600, 300, 200, k1, k2},
                                                   Eigen::Vector3d(u, v, 1));
  const double scale = 1 + k1 * r2 + k2 * r2 * r2;
  EXPECT_NEAR(px.x(), 600 * u * scale + 300, 1e-12);
  EXPECT_NEAR(px.y(), 600 * v * scale + 200, 1e-12);
}

TEST(CameraModel, OpenCVTangentialByHand) {
  const double u = 0.3, v = 0.2, p1 = 0.01, p2 = -0.02, r2 = u * u + v * v;
  const Eigen::Vector2d px = CameraModelImgFromCam(
      CameraModelId::kOpenCV, {1, 1, 0, 0, 0, 0, p1, p2}, Eigen::Vector3d(u, v, 1));
  EXPECT_NEAR(px.x(), u + 2 * p1 * u * v + p2 * (r2 + 2 * u * u), 1e-15);
  EXPECT_NEAR(px.y(), v + 2 * p2 * u * v + p1 * (r2 + 2 * v * v), 1e-15);
}

TEST(CameraModel, UnprojectInvertsProject) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (const auto& [model, params] : ExampleCameras()) {
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector3d point(u(rng) * 4, u(rng) * 3, 1.0 + u(rng) + 2.0);
      const Eigen::Vector2d px = CameraModelImgFromCam(model, params, point);
      const Eigen::Vector3d ray = CameraModelCamFromImg(model, params, px);
      EXPECT_LT((ray - point / point.z()).norm(), 1e-10) << CameraModelName(model);
    }
  }
}

TEST(CameraModel, JacobianMatchesNumericDifferences) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (const auto& [model, params] : ExampleCameras()) {
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d point(u(rng) * 3, u(rng) * 2, 2.0 + u(rng));
      Eigen::Matrix<double, 2, 3> analytic;
      CameraModelImgFromCam(model, params, point, &analytic);
      const auto image_of = [&, model = model, &params = params](const Eigen::VectorXd& delta) {
        return Eigen::VectorXd(CameraModelImgFromCam(model, params, Eigen::Vector3d(point + delta)));
      };
      EXPECT_TRUE(testing::JacobianMatchesNumeric(analytic, image_of)) << CameraModelName(model);
    }
  }
}

TEST(CameraModel, SpecialisedModelsEqualOpenCVWithZeros) {
  const Eigen::Vector3d point(0.4, -0.3, 2.0);
  const Eigen::Vector2d simple_radial =
      CameraModelImgFromCam(CameraModelId::kSimpleRadial, {700, 320, 240, -0.08}, point);
  const Eigen::Vector2d opencv = CameraModelImgFromCam(
      CameraModelId::kOpenCV, {700, 700, 320, 240, -0.08, 0, 0, 0}, point);
  EXPECT_LT((simple_radial - opencv).norm(), 1e-12);
}

TEST(Camera, ValidateNamesTheProblem) {
  Camera camera;
  camera.camera_id = 1;
  camera.model_id = CameraModelId::kPinhole;
  camera.width = 640;
  camera.height = 480;
  camera.params = {500, 500, 320};
  EXPECT_NE(camera.Validate().find("takes 4 parameters"), std::string::npos) << camera.Validate();
  camera.params = {500, 500, 320, 240};
  EXPECT_EQ(camera.Validate(), "");
  camera.params[0] = -1;
  EXPECT_NE(camera.Validate(), "");
  camera.params[0] = 500;
  camera.width = 0;
  EXPECT_NE(camera.Validate(), "");
}

}  // namespace
}  // namespace lvba

namespace lvba {
namespace {

// The shared Jacobian check itself: it passes the right Jacobian and names the wrong column.
TEST(JacobianCheck, PassesTheRightJacobianAndNamesAWrongColumn) {
  Eigen::MatrixXd right(2, 2);
  right << 2, 0, 0, 3;
  const auto f = [](const Eigen::VectorXd& x) { return Eigen::Vector2d(2 * x[0] + x[0] * x[0], 3 * x[1]).eval(); };
  const auto as_vector = [&](const Eigen::VectorXd& x) { return Eigen::VectorXd(f(x)); };
  EXPECT_TRUE(testing::JacobianMatchesNumeric(right, as_vector));
  Eigen::MatrixXd wrong = right;
  wrong(1, 1) = 3.01;
  const ::testing::AssertionResult result = testing::JacobianMatchesNumeric(wrong, as_vector);
  EXPECT_FALSE(result);
  EXPECT_NE(std::string(result.message()).find("column 1"), std::string::npos) << result.message();
}

}  // namespace
}  // namespace lvba
