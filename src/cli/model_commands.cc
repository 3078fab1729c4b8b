#include "cli/model_commands.h"

#include <CLI/CLI.hpp>

#include <Eigen/Geometry>

#include <cstdio>
#include <map>
#include <memory>
#include <set>

#include "cli/dataset_args.h"
#include "cli/output_args.h"
#include "colmap_io/database.h"
#include "colmap_io/model_io.h"
#include "util/atomic_directory.h"
#include "util/error.h"

namespace lvba {

void AddModelFromPoses(CLI::App* app) {
  auto* cmd = app->add_subcommand("model-from-poses",
                                  "Write the dataset's input camera poses as a COLMAP model (no points), e.g. as the "
                                  "known poses of colmap point_triangulator");
  struct Options {
    DatasetArgs data;
    std::string database, out;
    bool overwrite = false;
  };
  auto opt = std::make_shared<Options>();
  AddDatasetOptions(cmd, &opt->data);
  cmd->add_option("--database", opt->database, "take image and camera ids from this COLMAP database (by image name)");
  cmd->add_option("--out", opt->out, "sparse model folder (replaced atomically)")->required();
  AddOverwriteFlag(cmd, &opt->overwrite);
  cmd->callback([opt] {
    const Dataset d = LoadFromArgs(&opt->data);
    AtomicDirectory out(opt->out, {"model-from-poses", opt->overwrite, InputsOf(d, {opt->database})});
    std::map<std::string, std::pair<image_t, camera_t>> ids;
    if (!opt->database.empty()) {
      const Database db = Database::Open(opt->database);
      for (const DatabaseImage& image : db.ReadAllImages()) ids[image.name] = {image.image_id, image.camera_id};
    }
    Reconstruction model;
    std::set<camera_t> cameras;
    for (size_t i = 0; i < d.camera_frames.size(); ++i) {
      const CameraFrame& f = d.camera_frames[i];
      Image image;
      image.name = f.name;
      image.image_id = static_cast<image_t>(i + 1);
      image.camera_id = d.CameraOf(i).camera.camera_id;
      if (!opt->database.empty()) {
        auto it = ids.find(f.name);
        if (it == ids.end()) throw FormatError(opt->database + ": has no image named " + f.name);
        std::tie(image.image_id, image.camera_id) = it->second;
      }
      image.cam_from_world = f.world_from_cam.Inverse();
      if (cameras.insert(image.camera_id).second) {
        Camera camera = d.CameraOf(i).camera;
        camera.camera_id = image.camera_id;
        model.AddCamera(camera);
      }
      model.AddImage(image);
    }
    WriteModel(out.path(), model, ModelFormat::kBoth);
    out.Commit();
    std::printf("model-from-poses: %zu images -> %s\n", model.Images().size(), opt->out.c_str());
  });
}

void AddAlignModel(CLI::App* app) {
  auto* cmd = app->add_subcommand("align-model",
                                  "Move a model by the similarity (scale, rotation, translation) that best fits its "
                                  "camera centres to the dataset's input poses, matched by image name");
  struct Options {
    DatasetArgs data;
    std::string model, out;
    bool overwrite = false;
  };
  auto opt = std::make_shared<Options>();
  AddDatasetOptions(cmd, &opt->data);
  cmd->add_option("--model", opt->model, "sparse model folder to align")->required();
  cmd->add_option("--out", opt->out, "aligned model folder (replaced atomically)")->required();
  AddOverwriteFlag(cmd, &opt->overwrite);
  cmd->callback([opt] {
    const Dataset d = LoadFromArgs(&opt->data);
    AtomicDirectory out(opt->out, {"align-model", opt->overwrite, InputsOf(d, {opt->model})});
    Reconstruction model = ReadModel(opt->model);
    std::vector<Eigen::Vector3d> src, dst;
    for (const CameraFrame& f : d.camera_frames) {
      const Image* image = model.FindImageWithName(f.name);
      if (image == nullptr) continue;
      src.push_back(image->ProjectionCenter());
      dst.push_back(f.world_from_cam.translation);
    }
    if (src.size() < 3) throw FormatError(opt->model + ": fewer than 3 images match the dataset's by name");
    Eigen::Matrix3Xd a(3, src.size()), b(3, dst.size());
    for (size_t k = 0; k < src.size(); ++k) a.col(k) = src[k], b.col(k) = dst[k];
    const Eigen::Matrix4d sim = Eigen::umeyama(a, b, /*with_scaling=*/true);
    const double scale = sim.topLeftCorner<3, 3>().col(0).norm();
    const Eigen::Matrix3d rotation = sim.topLeftCorner<3, 3>() / scale;
    const Eigen::Vector3d translation = sim.topRightCorner<3, 1>();
    for (const auto& [id, image] : model.Images()) {
      Image& im = model.GetImage(id);
      const Rigid3d world_from_cam = im.cam_from_world.Inverse();
      const Rigid3d aligned(Eigen::Quaterniond(rotation * world_from_cam.rotation.toRotationMatrix()).normalized(),
                            scale * rotation * world_from_cam.translation + translation);
      im.cam_from_world = aligned.Inverse();
    }
    for (const auto& [id, point] : model.Points3D()) {
      model.GetPoint3D(id).xyz = scale * rotation * point.xyz + translation;
    }
    WriteModel(out.path(), model, ModelFormat::kBoth);
    out.Commit();
    std::printf("align-model: %zu images matched, scale %.6f -> %s\n", src.size(), scale, opt->out.c_str());
  });
}

}  // namespace lvba
