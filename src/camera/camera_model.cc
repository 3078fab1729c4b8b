#include "camera/camera_model.h"

#include <cassert>
#include <cmath>

#include <Eigen/LU>

namespace lvba {
namespace {

struct ModelInfo {
  CameraModelId id;
  const char* name;
  int num_params;
  const char* params_info;
};

constexpr ModelInfo kModels[] = {
    {CameraModelId::kSimplePinhole, "SIMPLE_PINHOLE", 3, "f, cx, cy"},
    {CameraModelId::kPinhole, "PINHOLE", 4, "fx, fy, cx, cy"},
    {CameraModelId::kSimpleRadial, "SIMPLE_RADIAL", 4, "f, cx, cy, k"},
    {CameraModelId::kRadial, "RADIAL", 5, "f, cx, cy, k1, k2"},
    {CameraModelId::kOpenCV, "OPENCV", 8, "fx, fy, cx, cy, k1, k2, p1, p2"},
};

const ModelInfo* FindModel(CameraModelId id) {
  for (const ModelInfo& m : kModels) {
    if (m.id == id) return &m;
  }
  return nullptr;
}

// Distorted normalised coordinates of undistorted (u, v), and d(distorted)/d(u, v).
Eigen::Vector2d Distort(const OpenCVParams& c, const Eigen::Vector2d& uv, Eigen::Matrix2d* j) {
  const double u = uv.x(), v = uv.y();
  const double u2 = u * u, v2 = v * v, uv_ = u * v, r2 = u2 + v2;
  const double radial = c.k1 * r2 + c.k2 * r2 * r2;
  const Eigen::Vector2d out(u + u * radial + 2 * c.p1 * uv_ + c.p2 * (r2 + 2 * u2),
                            v + v * radial + 2 * c.p2 * uv_ + c.p1 * (r2 + 2 * v2));
  if (j != nullptr) {
    const double dradial = c.k1 + 2 * c.k2 * r2;  // d(radial)/d(r2)
    (*j)(0, 0) = 1 + radial + u * dradial * 2 * u + 2 * c.p1 * v + c.p2 * 6 * u;
    (*j)(0, 1) = u * dradial * 2 * v + 2 * c.p1 * u + c.p2 * 2 * v;
    (*j)(1, 0) = v * dradial * 2 * u + 2 * c.p2 * v + c.p1 * 2 * u;
    (*j)(1, 1) = 1 + radial + v * dradial * 2 * v + 2 * c.p2 * u + c.p1 * 6 * v;
  }
  return out;
}

}  // namespace

bool IsKnownCameraModelId(int id) { return FindModel(static_cast<CameraModelId>(id)) != nullptr; }

std::string CameraModelName(CameraModelId model) {
  const ModelInfo* m = FindModel(model);
  return m ? m->name : "UNKNOWN";
}

CameraModelId CameraModelFromName(const std::string& name) {
  for (const ModelInfo& m : kModels) {
    if (name == m.name) return m.id;
  }
  return CameraModelId::kInvalid;
}

int CameraModelNumParams(CameraModelId model) {
  const ModelInfo* m = FindModel(model);
  return m ? m->num_params : 0;
}

std::string CameraModelParamsInfo(CameraModelId model) {
  const ModelInfo* m = FindModel(model);
  return m ? m->params_info : "";
}

OpenCVParams ToOpenCVParams(CameraModelId model, const std::vector<double>& p) {
  assert(static_cast<int>(p.size()) == CameraModelNumParams(model));
  OpenCVParams c{};
  switch (model) {
    case CameraModelId::kSimplePinhole:
      c = {p[0], p[0], p[1], p[2]};
      break;
    case CameraModelId::kPinhole:
      c = {p[0], p[1], p[2], p[3]};
      break;
    case CameraModelId::kSimpleRadial:
      c = {p[0], p[0], p[1], p[2], p[3]};
      break;
    case CameraModelId::kRadial:
      c = {p[0], p[0], p[1], p[2], p[3], p[4]};
      break;
    case CameraModelId::kOpenCV:
      c = {p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7]};
      break;
    case CameraModelId::kInvalid:
      assert(false && "invalid camera model");
      break;
  }
  return c;
}

Eigen::Vector2d CameraModelImgFromCam(CameraModelId model, const std::vector<double>& params,
                                      const Eigen::Vector3d& point_in_cam,
                                      Eigen::Matrix<double, 2, 3>* jacobian) {
  const OpenCVParams c = ToOpenCVParams(model, params);
  const double inv_z = 1.0 / point_in_cam.z();
  const Eigen::Vector2d uv(point_in_cam.x() * inv_z, point_in_cam.y() * inv_z);
  if (model == CameraModelId::kPinhole || model == CameraModelId::kSimplePinhole) {
    // No distortion: the photometric BA's hot path projects millions of patch pixels this way.
    if (jacobian != nullptr) {
      *jacobian << c.fx * inv_z, 0, -c.fx * uv.x() * inv_z, 0, c.fy * inv_z, -c.fy * uv.y() * inv_z;
    }
    return Eigen::Vector2d(c.fx * uv.x() + c.cx, c.fy * uv.y() + c.cy);
  }
  Eigen::Matrix2d d_distorted;
  const Eigen::Vector2d distorted = Distort(c, uv, jacobian ? &d_distorted : nullptr);
  if (jacobian != nullptr) {
    Eigen::Matrix<double, 2, 3> d_uv;
    d_uv << inv_z, 0, -uv.x() * inv_z, 0, inv_z, -uv.y() * inv_z;
    const Eigen::Matrix2d focal = Eigen::Vector2d(c.fx, c.fy).asDiagonal();
    *jacobian = focal * d_distorted * d_uv;
  }
  return Eigen::Vector2d(c.fx * distorted.x() + c.cx, c.fy * distorted.y() + c.cy);
}

Eigen::Vector3d CameraModelCamFromImg(CameraModelId model, const std::vector<double>& params,
                                      const Eigen::Vector2d& pixel) {
  const OpenCVParams c = ToOpenCVParams(model, params);
  const Eigen::Vector2d distorted((pixel.x() - c.cx) / c.fx, (pixel.y() - c.cy) / c.fy);
  // No distortion: the Newton loop below would return its start unchanged (the simulator casts
  // its 16 rays per pixel through here; the loop was a tenth of the demo's simulation).
  if (model == CameraModelId::kPinhole || model == CameraModelId::kSimplePinhole) {
    return Eigen::Vector3d(distorted.x(), distorted.y(), 1.0);
  }
  // Newton on Distort(uv) = distorted, starting from the distorted point; for the mild
  // distortions of real lenses it converges in a handful of steps.
  Eigen::Vector2d uv = distorted;
  for (int iteration = 0; iteration < 100; ++iteration) {
    Eigen::Matrix2d j;
    const Eigen::Vector2d residual = Distort(c, uv, &j) - distorted;
    const Eigen::Vector2d step = j.partialPivLu().solve(residual);
    uv -= step;
    if (step.squaredNorm() < 1e-24) break;
  }
  return Eigen::Vector3d(uv.x(), uv.y(), 1.0);
}

}  // namespace lvba
