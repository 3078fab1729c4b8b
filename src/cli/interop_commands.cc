#include "cli/interop_commands.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "cli/dataset_args.h"
#include "cli/output_args.h"
#include "colmap_io/model_io.h"
#include "geometry/timed_pose.h"
#include "interop/colmap_pcd_export.h"
#include "interop/colmap_pcd_import.h"
#include "util/atomic_directory.h"
#include "util/error.h"

namespace lvba {

void AddExportColmapPcd(CLI::App* app) {
  auto* cmd = app->add_subcommand("export-colmap-pcd",
                                  "Write what Colmap-PCD needs: the LiDAR map as PLY with normals in its frame, the "
                                  "images, an OPENCV camera and the first image's init pose");
  struct Options {
    DatasetArgs data;
    std::string out, lidar_poses;
    bool overwrite = false;
    ColmapPcdExportOptions exp;
  };
  auto opt = std::make_shared<Options>();
  AddDatasetOptions(cmd, &opt->data);
  cmd->add_option("--out", opt->out, "output folder (replaced atomically)")->required();
  AddOverwriteFlag(cmd, &opt->overwrite);
  cmd->add_option("--lidar-poses", opt->lidar_poses, "TUM world_from_lidar poses placing the scans (default: dataset's)");
  cmd->add_option("--voxel-size", opt->exp.voxel_size, "map voxel size (m)")->capture_default_str();
  cmd->callback([opt] {
    Dataset d = LoadFromArgs(&opt->data);
    if (!opt->lidar_poses.empty()) d.outside_files.push_back(opt->lidar_poses);
    std::vector<Rigid3d> lidar;
    for (const LidarFrame& f : d.lidar_frames) lidar.push_back(f.world_from_lidar);
    if (!opt->lidar_poses.empty()) {
      std::vector<double> times;
      for (const LidarFrame& f : d.lidar_frames) times.push_back(f.timestamp);
      lidar = PosesAtTimes(opt->lidar_poses, times, "LiDAR frame");
    }
    const ColmapPcdExportSummary s = ExportColmapPcd(d, lidar, opt->exp, opt->out, opt->overwrite);
    std::printf("export-colmap-pcd: %zu map points, %zu images -> %s\n", s.map_points, d.camera_frames.size(),
                opt->out.c_str());
    std::printf("  first image init pose: x %.3f y %.3f z %.3f m, roll %.3f pitch %.3f yaw %.3f deg (%s/mapper_options.txt)\n",
                s.init_position.x(), s.init_position.y(), s.init_position.z(), s.init_rotation.roll * 180 / M_PI,
                s.init_rotation.pitch * 180 / M_PI, s.init_rotation.yaw * 180 / M_PI, opt->out.c_str());
  });
}

void AddImportColmapPcd(CLI::App* app) {
  auto* cmd = app->add_subcommand("import-colmap-pcd",
                                  "Convert Colmap-PCD's model or GUI pose.ply into our world frame and image names "
                                  "(a model lvba eval judges)");
  struct Options {
    DatasetArgs data;
    std::string model, pose_ply, out;
    bool overwrite = false;
  };
  auto opt = std::make_shared<Options>();
  AddDatasetOptions(cmd, &opt->data);
  auto* model = cmd->add_option("--model", opt->model, "Colmap-PCD sparse model folder");
  auto* ply = cmd->add_option("--pose-ply", opt->pose_ply, "pose.ply saved by Colmap-PCD's GUI");
  model->excludes(ply);
  cmd->add_option("--out", opt->out, "sparse model folder to write (replaced atomically)")->required();
  AddOverwriteFlag(cmd, &opt->overwrite);
  cmd->callback([opt] {
    if (opt->model.empty() == opt->pose_ply.empty()) throw OptionError("import-colmap-pcd: give --model or --pose-ply");
    const Dataset d = LoadFromArgs(&opt->data);
    AtomicDirectory out(opt->out, {"import-colmap-pcd", opt->overwrite, InputsOf(d, {opt->model, opt->pose_ply})});
    const Reconstruction ours =
        opt->model.empty() ? ImportColmapPcdPosePly(opt->pose_ply, d) : ImportColmapPcdModel(ReadModel(opt->model), d);
    WriteModel(out.path(), ours, ModelFormat::kBoth);
    out.Commit();
    std::printf("import-colmap-pcd: %zu of %zu images registered -> %s\n", ours.Images().size(), d.camera_frames.size(),
                opt->out.c_str());
  });
}

}  // namespace lvba
