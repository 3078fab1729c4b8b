#include "interop/colmap_pcd_import.h"

#include <algorithm>
#include <cmath>

#include "interop/colmap_pcd_frames.h"
#include "util/error.h"
#include "util/text_lines.h"

namespace lvba {

namespace {

Reconstruction EmptyModel(const Dataset& d) {
  Reconstruction model;
  Camera camera = d.rig.cameras[0].camera;
  camera.camera_id = 1;
  model.AddCamera(camera);
  return model;
}

void AddImage(size_t frame, const Rigid3d& world_from_cam, const Dataset& d, Reconstruction* model) {
  Image image;
  image.image_id = static_cast<image_t>(frame + 1);
  image.name = d.camera_frames[frame].name;
  image.camera_id = 1;
  image.cam_from_world = world_from_cam.Inverse();
  model->AddImage(image);
}

}  // namespace

Reconstruction ImportColmapPcdModel(const Reconstruction& theirs, const Dataset& d) {
  const Rigid3d map_from_world = ColmapPcdMapFromWorld(d);
  const Rigid3d int_from_map(Eigen::Quaterniond(ColmapPcdInternalFromMap()), Eigen::Vector3d::Zero());
  Reconstruction model = EmptyModel(d);
  for (size_t i = 0; i < d.camera_frames.size(); ++i) {
    const Image* image = theirs.FindImageWithName(d.camera_frames[i].name);
    if (image == nullptr) continue;
    const Rigid3d cam_from_world = image->cam_from_world * int_from_map * map_from_world;
    AddImage(i, cam_from_world.Inverse(), d, &model);
  }
  if (model.Images().empty()) throw FormatError("Colmap-PCD model: no image name matches the dataset's");
  return model;
}

Reconstruction ImportColmapPcdPosePly(const std::string& path, const Dataset& d) {
  TextLineReader reader(path);
  std::string line;
  if (!reader.NextLine(&line) || Trim(line) != "ply") reader.Fail("expected 'ply' on the first line");
  long long vertices = -1;
  std::vector<std::string> properties;
  while (reader.NextLine(&line)) {
    const std::vector<std::string> f = SplitFields(line);
    if (f.empty()) continue;
    if (f[0] == "end_header") break;
    if (f[0] == "format" && (f.size() < 2 || f[1] != "ascii")) reader.Fail("only ASCII pose files are supported");
    if (f[0] == "element" && f.size() == 3 && f[1] == "vertex" && !ParseInt64(f[2], &vertices)) {
      reader.Fail("bad vertex count '" + f[2] + "'");
    }
    if (f[0] == "property" && f.size() == 3) properties.push_back(f[2]);
  }
  const std::vector<std::string> expected = {"x", "y", "z", "roll", "pitch", "yaw"};
  if (properties != expected) reader.Fail("expected vertex properties x y z roll pitch yaw");
  if (vertices != static_cast<long long>(d.camera_frames.size())) {
    reader.Fail("has " + std::to_string(vertices) + " poses but the dataset has " +
                std::to_string(d.camera_frames.size()) + " images");
  }
  std::vector<size_t> by_name(d.camera_frames.size());
  for (size_t i = 0; i < by_name.size(); ++i) by_name[i] = i;
  std::sort(by_name.begin(), by_name.end(),
            [&](size_t a, size_t b) { return d.camera_frames[a].name < d.camera_frames[b].name; });
  const Rigid3d map_from_world = ColmapPcdMapFromWorld(d);
  Reconstruction model = EmptyModel(d);
  for (long long v = 0; v < vertices; ++v) {
    if (!reader.NextDataLine(&line)) reader.Fail("ends after " + std::to_string(v) + " of " + std::to_string(vertices) + " poses");
    const std::vector<std::string> f = SplitFields(line);
    if (f.size() != 6) reader.Fail("expected 6 numbers 'x y z roll pitch yaw'");
    if (f[0] == "nan" || f[0] == "-nan") continue;  // not registered by Colmap-PCD
    double x[6];
    for (int k = 0; k < 6; ++k) {
      if (!ParseDouble(f[k], &x[k])) reader.Fail("field " + expected[k] + " is not a finite number: '" + f[k] + "'");
    }
    const Eigen::Matrix3d map_from_body = RotationFromRollPitchYaw({x[3], x[4], x[5]});
    AddImage(by_name[v], WorldFromCamFromMapBody(map_from_world, map_from_body, Eigen::Vector3d(x[0], x[1], x[2])), d,
             &model);
  }
  if (model.Images().empty()) reader.Fail("no registered image (every pose is nan)");
  return model;
}

}  // namespace lvba
