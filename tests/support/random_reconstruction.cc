#include "support/random_reconstruction.h"

#include <random>
#include <set>
#include <sstream>

namespace lvba::testing {

namespace {

// COLMAP renormalises quaternions when it reads .bin files, as the vector (w, x, y, z) divided by
// its norm. A quaternion that this maps to itself bit for bit lets interop tests compare exactly.
Eigen::Quaterniond StableUnitQuaternion(const Eigen::Quaterniond& q) {
  Eigen::Vector4d wxyz(q.w(), q.x(), q.y(), q.z());
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector4d n = wxyz / wxyz.norm();
    if (n == wxyz) break;
    wxyz = n;
  }
  return Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
}

}  // namespace

Reconstruction MakeRandomReconstruction(uint32_t seed, const RandomReconstructionOptions& options) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> positive(0.1, 1.0);
  Reconstruction rec;
  const CameraModelId models[] = {CameraModelId::kSimplePinhole, CameraModelId::kPinhole,
                                  CameraModelId::kSimpleRadial, CameraModelId::kRadial,
                                  CameraModelId::kOpenCV};
  for (int c = 0; c < options.num_cameras; ++c) {
    Camera camera;
    // Non-contiguous ids, as real databases have after deletions.
    camera.camera_id = static_cast<camera_t>(3 * c + 1);
    camera.model_id = models[(c + seed) % 5];
    camera.width = 320 + 64 * (rng() % 20);
    camera.height = 240 + 48 * (rng() % 20);
    for (int p = 0; p < CameraModelNumParams(camera.model_id); ++p) {
      // Focal lengths and principal points stay positive; distortion small and signed.
      camera.params.push_back(p < (camera.model_id == CameraModelId::kPinhole ||
                                           camera.model_id == CameraModelId::kOpenCV
                                       ? 4
                                       : 3)
                                  ? 100.0 + 900.0 * positive(rng)
                                  : 0.05 * unit(rng));
    }
    rec.AddCamera(camera);
  }
  for (int i = 0; i < options.num_images; ++i) {
    Image image;
    image.image_id = static_cast<image_t>(options.num_images - i + 7 * (i % 3));  // not in name order
    while (rec.ExistsImage(image.image_id)) image.image_id += 101;
    image.name = "seq/frame_" + std::to_string(i) + ".png";
    image.camera_id = static_cast<camera_t>(3 * (rng() % options.num_cameras) + 1);
    image.cam_from_world = Rigid3d(
        StableUnitQuaternion(Eigen::Quaterniond(unit(rng), unit(rng), unit(rng), unit(rng))),
        Eigen::Vector3d(10 * unit(rng), 10 * unit(rng), 10 * unit(rng)));
    image.exposure = 0.5 + positive(rng);
    for (int k = 0; k < options.keypoints_per_image; ++k) {
      Point2D p;
      p.xy = Eigen::Vector2d(640 * positive(rng), 480 * positive(rng));
      image.points2D.push_back(p);
    }
    rec.AddImage(image);
  }
  std::vector<image_t> image_ids;
  for (const auto& [id, image] : rec.Images()) image_ids.push_back(id);
  std::set<std::pair<image_t, point2D_t>> used;
  for (int j = 0; j < options.num_points; ++j) {
    Point3D point;
    point.xyz = Eigen::Vector3d(50 * unit(rng), 50 * unit(rng), 50 * unit(rng));
    point.color = Eigen::Matrix<uint8_t, 3, 1>(rng() % 256, rng() % 256, rng() % 256);
    point.error = positive(rng);
    if (positive(rng) < options.normal_fraction + 0.1) {
      point.normal = Eigen::Vector3d(unit(rng), unit(rng), unit(rng) + 2.0).normalized();
    }
    // Track: distinct free keypoints of random images (empty tracks allowed, COLMAP reads them).
    const int length = options.keypoints_per_image > 0 ? static_cast<int>(rng() % 4) : 0;
    for (int t = 0; t < length; ++t) {
      const image_t image_id = image_ids[rng() % image_ids.size()];
      const point2D_t idx = static_cast<point2D_t>(rng() % options.keypoints_per_image);
      if (used.insert({image_id, idx}).second) point.track.push_back({image_id, idx});
    }
    rec.AddPoint3D(point);
  }
  return rec;
}

std::string DescribeDifference(const Reconstruction& a, const Reconstruction& b,
                               bool compare_side_data) {
  std::ostringstream out;
  if (a.Cameras().size() != b.Cameras().size()) return "camera count differs";
  if (a.Images().size() != b.Images().size()) return "image count differs";
  if (a.Points3D().size() != b.Points3D().size()) return "point count differs";
  for (const auto& [id, ca] : a.Cameras()) {
    if (!b.ExistsCamera(id)) return "camera " + std::to_string(id) + " missing";
    const Camera& cb = b.GetCamera(id);
    if (ca.model_id != cb.model_id || ca.width != cb.width || ca.height != cb.height ||
        ca.params != cb.params) {
      return "camera " + std::to_string(id) + " differs";
    }
  }
  for (const auto& [id, ia] : a.Images()) {
    if (!b.ExistsImage(id)) return "image " + std::to_string(id) + " missing";
    const Image& ib = b.GetImage(id);
    if (ia.name != ib.name || ia.camera_id != ib.camera_id) {
      return "image " + std::to_string(id) + " name/camera differs";
    }
    Eigen::Vector4d qa = ia.cam_from_world.rotation.coeffs(), qb = ib.cam_from_world.rotation.coeffs();
    if (qa.dot(qb) < 0) qb = -qb;
    if (qa != qb || ia.cam_from_world.translation != ib.cam_from_world.translation) {
      out << "image " << id << " pose differs: " << qa.transpose() << " vs " << qb.transpose();
      return out.str();
    }
    if (ia.points2D.size() != ib.points2D.size()) return "image " + std::to_string(id) + " keypoint count differs";
    for (size_t k = 0; k < ia.points2D.size(); ++k) {
      if (ia.points2D[k].xy != ib.points2D[k].xy || ia.points2D[k].point3D_id != ib.points2D[k].point3D_id) {
        return "image " + std::to_string(id) + " point2D " + std::to_string(k) + " differs";
      }
    }
    if (compare_side_data && ia.exposure != ib.exposure) return "image " + std::to_string(id) + " exposure differs";
  }
  for (const auto& [id, pa] : a.Points3D()) {
    if (!b.ExistsPoint3D(id)) return "point " + std::to_string(id) + " missing";
    const Point3D& pb = b.GetPoint3D(id);
    if (pa.xyz != pb.xyz || pa.color != pb.color || pa.error != pb.error || pa.track != pb.track) {
      return "point " + std::to_string(id) + " differs";
    }
    if (compare_side_data && pa.normal.has_value() != pb.normal.has_value()) {
      return "point " + std::to_string(id) + " normal presence differs";
    }
    if (compare_side_data && pa.normal && (*pa.normal - *pb.normal).norm() > 1e-15) {
      return "point " + std::to_string(id) + " normal differs";
    }
  }
  return "";
}

}  // namespace lvba::testing
