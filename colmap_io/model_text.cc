#include "colmap_io/model_text.h"

#include <iomanip>
#include <sstream>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/text_lines.h"

namespace lvba {
namespace {

// COLMAP writes doubles with precision 17 in the default float format, which round-trips.
void SetPrecision(std::ostream& stream) { stream << std::setprecision(17); }

double FieldDouble(const TextLineReader& reader, const std::string& field, const char* name) {
  double value;
  if (!ParseDouble(field, &value)) {
    reader.Fail(std::string(name) + " is not a finite number: '" + field + "'");
  }
  return value;
}

unsigned long long FieldUint(const TextLineReader& reader, const std::string& field,
                             const char* name, unsigned long long max) {
  unsigned long long value;
  if (!ParseUint64(field, &value) || value > max) {
    reader.Fail(std::string(name) + " is not an integer in [0, " + std::to_string(max) +
                "]: '" + field + "'");
  }
  return value;
}

void ReadCameras(const std::string& path, Reconstruction* reconstruction) {
  TextLineReader reader(path);
  std::string line;
  while (reader.NextDataLine(&line)) {
    const std::vector<std::string> f = SplitFields(line);
    if (f.size() < 4) reader.Fail("expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]");
    Camera camera;
    camera.camera_id = FieldUint(reader, f[0], "CAMERA_ID", UINT32_MAX);
    camera.model_id = CameraModelFromName(f[1]);
    if (camera.model_id == CameraModelId::kInvalid) {
      reader.Fail("unknown camera model '" + f[1] +
                  "' (expected SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL or OPENCV)");
    }
    camera.width = FieldUint(reader, f[2], "WIDTH", UINT32_MAX);
    camera.height = FieldUint(reader, f[3], "HEIGHT", UINT32_MAX);
    const size_t expected = 4 + CameraModelNumParams(camera.model_id);
    if (f.size() != expected) {
      reader.Fail(f[1] + " needs " + std::to_string(expected - 4) + " parameters (" +
                  CameraModelParamsInfo(camera.model_id) + "), found " +
                  std::to_string(f.size() - 4));
    }
    for (size_t i = 4; i < f.size(); ++i) camera.params.push_back(FieldDouble(reader, f[i], "PARAM"));
    const std::string problem = camera.Validate();
    if (!problem.empty()) reader.Fail("camera " + f[0] + ": " + problem);
    if (reconstruction->ExistsCamera(camera.camera_id)) reader.Fail("duplicate CAMERA_ID " + f[0]);
    reconstruction->AddCamera(std::move(camera));
  }
}

void ReadImages(const std::string& path, Reconstruction* reconstruction) {
  TextLineReader reader(path);
  std::string line;
  while (reader.NextDataLine(&line)) {
    const std::vector<std::string> f = SplitFields(line);
    if (f.size() != 10) {
      reader.Fail("expected 10 fields IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, found " +
                  std::to_string(f.size()));
    }
    Image image;
    image.image_id = FieldUint(reader, f[0], "IMAGE_ID", UINT32_MAX);
    const Eigen::Quaterniond q(FieldDouble(reader, f[1], "QW"), FieldDouble(reader, f[2], "QX"),
                               FieldDouble(reader, f[3], "QY"), FieldDouble(reader, f[4], "QZ"));
    if (q.norm() < 1e-9) reader.Fail("zero quaternion");
    image.cam_from_world =
        Rigid3d(q, Eigen::Vector3d(FieldDouble(reader, f[5], "TX"), FieldDouble(reader, f[6], "TY"),
                                   FieldDouble(reader, f[7], "TZ")));
    image.camera_id = FieldUint(reader, f[8], "CAMERA_ID", UINT32_MAX);
    image.name = f[9];
    if (reconstruction->ExistsImage(image.image_id)) reader.Fail("duplicate IMAGE_ID " + f[0]);
    // The POINTS2D line always follows, even when empty; it is not a comment.
    if (!reader.NextLine(&line)) reader.Fail("missing POINTS2D line for image " + f[0]);
    const std::vector<std::string> p = SplitFields(line);
    if (p.size() % 3 != 0) {
      reader.Fail("POINTS2D must be triples (X Y POINT3D_ID), found " + std::to_string(p.size()) +
                  " fields");
    }
    image.points2D.resize(p.size() / 3);
    for (size_t i = 0; i < image.points2D.size(); ++i) {
      Point2D& point = image.points2D[i];
      point.xy = Eigen::Vector2d(FieldDouble(reader, p[3 * i], "X"),
                                 FieldDouble(reader, p[3 * i + 1], "Y"));
      if (p[3 * i + 2] != "-1") {
        point.point3D_id = FieldUint(reader, p[3 * i + 2], "POINT3D_ID", kInvalidPoint3DId - 1);
      }
    }
    reconstruction->AddImage(std::move(image));
  }
}

void ReadPoints3D(const std::string& path, Reconstruction* reconstruction) {
  TextLineReader reader(path);
  std::string line;
  while (reader.NextDataLine(&line)) {
    const std::vector<std::string> f = SplitFields(line);
    if (f.size() < 8 || (f.size() - 8) % 2 != 0) {
      reader.Fail("expected POINT3D_ID X Y Z R G B ERROR and (IMAGE_ID POINT2D_IDX) pairs, found " +
                  std::to_string(f.size()) + " fields");
    }
    const point3D_t id = FieldUint(reader, f[0], "POINT3D_ID", kInvalidPoint3DId - 1);
    Point3D point;
    point.xyz = Eigen::Vector3d(FieldDouble(reader, f[1], "X"), FieldDouble(reader, f[2], "Y"),
                                FieldDouble(reader, f[3], "Z"));
    point.color = Eigen::Matrix<uint8_t, 3, 1>(FieldUint(reader, f[4], "R", 255),
                                               FieldUint(reader, f[5], "G", 255),
                                               FieldUint(reader, f[6], "B", 255));
    point.error = FieldDouble(reader, f[7], "ERROR");
    for (size_t i = 8; i < f.size(); i += 2) {
      point.track.push_back({static_cast<image_t>(FieldUint(reader, f[i], "IMAGE_ID", UINT32_MAX)),
                             static_cast<point2D_t>(
                                 FieldUint(reader, f[i + 1], "POINT2D_IDX", UINT32_MAX))});
    }
    if (reconstruction->ExistsPoint3D(id)) reader.Fail("duplicate POINT3D_ID " + f[0]);
    reconstruction->InsertPoint3D(id, std::move(point));
  }
}

}  // namespace

void ReadModelText(const std::string& dir, Reconstruction* reconstruction) {
  ReadCameras(dir + "/cameras.txt", reconstruction);
  ReadImages(dir + "/images.txt", reconstruction);
  ReadPoints3D(dir + "/points3D.txt", reconstruction);
}

void WriteModelText(const std::string& dir, const Reconstruction& reconstruction) {
  {
    AtomicFile file(dir + "/cameras.txt", false);
    std::ostream& s = file.stream();
    SetPrecision(s);
    s << "# Camera list with one line of data per camera:\n"
      << "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
      << "# Number of cameras: " << reconstruction.Cameras().size() << "\n";
    for (const auto& [id, camera] : reconstruction.Cameras()) {
      s << id << " " << CameraModelName(camera.model_id) << " " << camera.width << " "
        << camera.height;
      for (double p : camera.params) s << " " << p;
      s << "\n";
    }
    file.Commit();
  }
  {
    AtomicFile file(dir + "/images.txt", false);
    std::ostream& s = file.stream();
    SetPrecision(s);
    s << "# Image list with two lines of data per image:\n"
      << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
      << "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
      << "# Number of images: " << reconstruction.Images().size()
      << ", mean observations per image: " << reconstruction.MeanObservationsPerImage() << "\n";
    for (const auto& [id, image] : reconstruction.Images()) {
      const Eigen::Quaterniond& q = image.cam_from_world.rotation;
      const Eigen::Vector3d& t = image.cam_from_world.translation;
      s << id << " " << q.w() << " " << q.x() << " " << q.y() << " " << q.z() << " " << t.x()
        << " " << t.y() << " " << t.z() << " " << image.camera_id << " " << image.name << "\n";
      for (size_t i = 0; i < image.points2D.size(); ++i) {
        const Point2D& p = image.points2D[i];
        if (i > 0) s << " ";
        s << p.xy.x() << " " << p.xy.y() << " ";
        if (p.HasPoint3D()) {
          s << p.point3D_id;
        } else {
          s << -1;
        }
      }
      s << "\n";
    }
    file.Commit();
  }
  {
    AtomicFile file(dir + "/points3D.txt", false);
    std::ostream& s = file.stream();
    SetPrecision(s);
    s << "# 3D point list with one line of data per point:\n"
      << "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
      << "# Number of points: " << reconstruction.Points3D().size()
      << ", mean track length: " << reconstruction.MeanTrackLength() << "\n";
    for (const auto& [id, point] : reconstruction.Points3D()) {
      s << id << " " << point.xyz.x() << " " << point.xyz.y() << " " << point.xyz.z() << " "
        << static_cast<int>(point.color[0]) << " " << static_cast<int>(point.color[1]) << " "
        << static_cast<int>(point.color[2]) << " " << point.error;
      for (const TrackElement& el : point.track) s << " " << el.image_id << " " << el.point2D_idx;
      s << "\n";
    }
    file.Commit();
  }
}

}  // namespace lvba
