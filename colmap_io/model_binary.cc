#include "colmap_io/model_binary.h"

#include "colmap_io/binary_io.h"
#include "util/atomic_file.h"

namespace lvba {
namespace {

constexpr size_t kCameraMinBytes = 4 + 4 + 8 + 8;
constexpr size_t kImageMinBytes = 4 + 7 * 8 + 4 + 1 + 8;
constexpr size_t kPoint2DBytes = 8 + 8 + 8;
constexpr size_t kPoint3DMinBytes = 8 + 3 * 8 + 3 + 8 + 8;
constexpr size_t kTrackElementBytes = 4 + 4;

void ReadCameras(const std::string& path, Reconstruction* reconstruction) {
  BinaryReader reader(path);
  const uint64_t n = reader.Read<uint64_t>("number of cameras");
  reader.CheckCount(n, kCameraMinBytes, "cameras");
  for (uint64_t i = 0; i < n; ++i) {
    Camera camera;
    camera.camera_id = reader.Read<uint32_t>("camera_id");
    const int model = reader.Read<int32_t>("model_id");
    if (!IsKnownCameraModelId(model)) {
      reader.Fail("camera " + std::to_string(camera.camera_id) + ": unknown camera model id " +
                  std::to_string(model) + " (expected 0-4: SIMPLE_PINHOLE..OPENCV)");
    }
    camera.model_id = static_cast<CameraModelId>(model);
    camera.width = reader.Read<uint64_t>("width");
    camera.height = reader.Read<uint64_t>("height");
    camera.params.resize(CameraModelNumParams(camera.model_id));
    for (double& p : camera.params) p = reader.Read<double>("camera params");
    const std::string problem = camera.Validate();
    if (!problem.empty()) reader.Fail("camera " + std::to_string(camera.camera_id) + ": " + problem);
    if (reconstruction->ExistsCamera(camera.camera_id)) {
      reader.Fail("duplicate camera_id " + std::to_string(camera.camera_id));
    }
    reconstruction->AddCamera(std::move(camera));
  }
  reader.ExpectEnd();
}

void ReadImages(const std::string& path, Reconstruction* reconstruction) {
  BinaryReader reader(path);
  const uint64_t n = reader.Read<uint64_t>("number of images");
  reader.CheckCount(n, kImageMinBytes, "images");
  for (uint64_t i = 0; i < n; ++i) {
    Image image;
    image.image_id = reader.Read<uint32_t>("image_id");
    double q[4], t[3];
    for (double& v : q) v = reader.Read<double>("quaternion");
    for (double& v : t) v = reader.Read<double>("translation");
    const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
    if (!(quat.norm() > 1e-9) || !quat.coeffs().allFinite() || !Eigen::Vector3d(t[0], t[1], t[2]).allFinite()) {
      reader.Fail("image " + std::to_string(image.image_id) + ": invalid pose (zero or non-finite)");
    }
    image.cam_from_world = Rigid3d(quat, Eigen::Vector3d(t[0], t[1], t[2]));
    image.camera_id = reader.Read<uint32_t>("camera_id");
    image.name = reader.ReadNulTerminated("image name");
    const uint64_t num_points = reader.Read<uint64_t>("number of points2D");
    reader.CheckCount(num_points, kPoint2DBytes, "points2D");
    image.points2D.resize(num_points);
    for (Point2D& p : image.points2D) {
      p.xy.x() = reader.Read<double>("point2D x");
      p.xy.y() = reader.Read<double>("point2D y");
      p.point3D_id = reader.Read<uint64_t>("point3D_id");
    }
    if (reconstruction->ExistsImage(image.image_id)) {
      reader.Fail("duplicate image_id " + std::to_string(image.image_id));
    }
    reconstruction->AddImage(std::move(image));
  }
  reader.ExpectEnd();
}

void ReadPoints3D(const std::string& path, Reconstruction* reconstruction) {
  BinaryReader reader(path);
  const uint64_t n = reader.Read<uint64_t>("number of points3D");
  reader.CheckCount(n, kPoint3DMinBytes, "points3D");
  for (uint64_t i = 0; i < n; ++i) {
    const point3D_t id = reader.Read<uint64_t>("point3D_id");
    Point3D point;
    for (int k = 0; k < 3; ++k) point.xyz[k] = reader.Read<double>("xyz");
    for (int k = 0; k < 3; ++k) point.color[k] = reader.Read<uint8_t>("rgb");
    point.error = reader.Read<double>("error");
    const uint64_t track_length = reader.Read<uint64_t>("track length");
    reader.CheckCount(track_length, kTrackElementBytes, "track elements");
    point.track.resize(track_length);
    for (TrackElement& el : point.track) {
      el.image_id = reader.Read<uint32_t>("track image_id");
      el.point2D_idx = reader.Read<uint32_t>("track point2D_idx");
    }
    if (id == kInvalidPoint3DId || reconstruction->ExistsPoint3D(id)) {
      reader.Fail("invalid or duplicate point3D_id " + std::to_string(id));
    }
    reconstruction->InsertPoint3D(id, std::move(point));
  }
  reader.ExpectEnd();
}

}  // namespace

void ReadModelBinary(const std::string& dir, Reconstruction* reconstruction) {
  ReadCameras(dir + "/cameras.bin", reconstruction);
  ReadImages(dir + "/images.bin", reconstruction);
  ReadPoints3D(dir + "/points3D.bin", reconstruction);
}

void WriteModelBinary(const std::string& dir, const Reconstruction& reconstruction) {
  {
    AtomicFile file(dir + "/cameras.bin");
    std::ostream& s = file.stream();
    WriteBinary<uint64_t>(s, reconstruction.Cameras().size());
    for (const auto& [id, camera] : reconstruction.Cameras()) {
      WriteBinary<uint32_t>(s, id);
      WriteBinary<int32_t>(s, static_cast<int32_t>(camera.model_id));
      WriteBinary<uint64_t>(s, camera.width);
      WriteBinary<uint64_t>(s, camera.height);
      for (double p : camera.params) WriteBinary<double>(s, p);
    }
    file.Commit();
  }
  {
    AtomicFile file(dir + "/images.bin");
    std::ostream& s = file.stream();
    WriteBinary<uint64_t>(s, reconstruction.Images().size());
    for (const auto& [id, image] : reconstruction.Images()) {
      WriteBinary<uint32_t>(s, id);
      const Eigen::Quaterniond& q = image.cam_from_world.rotation;
      for (double v : {q.w(), q.x(), q.y(), q.z()}) WriteBinary<double>(s, v);
      for (int k = 0; k < 3; ++k) WriteBinary<double>(s, image.cam_from_world.translation[k]);
      WriteBinary<uint32_t>(s, image.camera_id);
      s.write(image.name.c_str(), static_cast<std::streamsize>(image.name.size() + 1));
      WriteBinary<uint64_t>(s, image.points2D.size());
      for (const Point2D& p : image.points2D) {
        WriteBinary<double>(s, p.xy.x());
        WriteBinary<double>(s, p.xy.y());
        WriteBinary<uint64_t>(s, p.point3D_id);
      }
    }
    file.Commit();
  }
  {
    AtomicFile file(dir + "/points3D.bin");
    std::ostream& s = file.stream();
    WriteBinary<uint64_t>(s, reconstruction.Points3D().size());
    for (const auto& [id, point] : reconstruction.Points3D()) {
      WriteBinary<uint64_t>(s, id);
      for (int k = 0; k < 3; ++k) WriteBinary<double>(s, point.xyz[k]);
      for (int k = 0; k < 3; ++k) WriteBinary<uint8_t>(s, point.color[k]);
      WriteBinary<double>(s, point.error);
      WriteBinary<uint64_t>(s, point.track.size());
      for (const TrackElement& el : point.track) {
        WriteBinary<uint32_t>(s, el.image_id);
        WriteBinary<uint32_t>(s, el.point2D_idx);
      }
    }
    file.Commit();
  }
}

}  // namespace lvba
