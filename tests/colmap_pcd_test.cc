// Colmap-PCD interop: the export's files, and the import of a hand-made pose.ply and of a model in
// Colmap-PCD's internal frame whose conversions are known (written here from the frame
// definitions, independently of the implementation).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>

#include "colmap_io/model_io.h"
#include "interop/colmap_pcd_export.h"
#include "interop/colmap_pcd_frames.h"
#include "interop/colmap_pcd_import.h"
#include "simulator/simulator.h"
#include "support/run_command.h"
#include "support/simulated_dataset.h"
#include "support/temp_dir.h"
#include "util/error.h"

namespace lvba {
namespace {

class ColmapPcd : public ::testing::Test {
 protected:
  void SetUp() override {
    SimulatorOptions o;
    o.frames = 6;
    o.width = 96, o.height = 72;
    o.trajectory = "loop";  // turning and swaying: every angle is non-zero
    o.seed = 6;
    dataset_ = testing::SimulateAndLoadAllFrames(o, dir_ / "sim");
    std::vector<Rigid3d> lidar;
    for (const LidarFrame& f : dataset_.lidar_frames) lidar.push_back(f.world_from_lidar);
    summary_ = ExportColmapPcd(dataset_, lidar, ColmapPcdExportOptions(), dir_ / "export");
    std::ifstream m(dir_ / "export/map_from_world.txt");
    Eigen::Matrix4d matrix;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m >> matrix(r, c);
    map_from_world_ = Rigid3d::FromMatrix4d(matrix);
  }
  // Camera axes (x right, y down, z forward) of the body axes (x front, y left, z up).
  static Eigen::Matrix3d CamFromBody() {
    Eigen::Matrix3d c;
    c.col(0) = Eigen::Vector3d(0, 0, 1);   // front = optical axis
    c.col(1) = Eigen::Vector3d(-1, 0, 0);  // left = -right
    c.col(2) = Eigen::Vector3d(0, -1, 0);  // up = -down
    return c;
  }
  testing::TempDir dir_;
  Dataset dataset_;
  ColmapPcdExportSummary summary_;
  Rigid3d map_from_world_;
};

TEST_F(ColmapPcd, ExportWritesMapCameraAndInitPose) {
  const std::string e = dir_ / "export";
  for (const char* f : {"map.ply", "camera.txt", "mapper_options.txt", "map_from_world.txt"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(e + "/" + f)) << f;
  }
  EXPECT_TRUE(std::filesystem::exists(e + "/images/" + dataset_.camera_frames[0].name));
  std::ifstream camera(e + "/camera.txt");
  std::string model;
  double w, h, fx, fy, cx, cy, k1, k2, p1, p2;
  camera >> model >> w >> h >> fx >> fy >> cx >> cy >> k1 >> k2 >> p1 >> p2;
  EXPECT_EQ(model, "OPENCV");
  EXPECT_EQ(k1, 0.0);
  EXPECT_EQ(p2, 0.0);
  EXPECT_EQ(fx, dataset_.rig.cameras[0].camera.params[0]);
  // The map PLY: the header Colmap-PCD reads, then float records.
  std::ifstream ply(e + "/map.ply", std::ios::binary);
  std::string header, line;
  while (std::getline(ply, line) && line != "end_header") header += line + "\n";
  EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(header.find("property float normal_x"), std::string::npos);
  EXPECT_NE(header.find("element vertex " + std::to_string(summary_.map_points)), std::string::npos);
  EXPECT_GT(summary_.map_points, 10000u);
  float v[6];
  ply.read(reinterpret_cast<char*>(v), sizeof(v));
  EXPECT_NEAR(Eigen::Vector3f(v[3], v[4], v[5]).norm(), 1.0f, 1e-4f);
  // The init pose is the first camera's, in the map frame.
  Eigen::Matrix3d r = map_from_world_.rotation.toRotationMatrix() *
                      dataset_.camera_frames[0].world_from_cam.rotation.toRotationMatrix() * CamFromBody();
  EXPECT_NEAR(summary_.init_rotation.yaw, std::atan2(r(1, 0), r(0, 0)), 1e-9);
  EXPECT_NEAR(summary_.init_rotation.pitch, std::asin(-r(2, 0)), 1e-9);
  EXPECT_NEAR(summary_.init_rotation.roll, std::atan2(r(2, 1), r(2, 2)), 1e-9);
  // The init pose belongs to image 1 (the mapper's init_image_id1), both init ids written out.
  std::ifstream options(e + "/mapper_options.txt");
  std::string first, second;
  std::getline(options, first), std::getline(options, second);
  EXPECT_EQ(first, "--Mapper.init_image_id1 1");
  EXPECT_EQ(second, "--Mapper.init_image_id2 2");
  // Image 1 at the map origin, all angles zero (Colmap-PCD's pair initialisation assumes it): the
  // map's x is the first camera's view, z its up (minus the image y axis).
  EXPECT_LT(summary_.init_position.norm(), 1e-9);
  EXPECT_LT(std::abs(summary_.init_rotation.roll) + std::abs(summary_.init_rotation.pitch) +
                std::abs(summary_.init_rotation.yaw), 1e-9);
  const Eigen::Quaterniond& first_rotation = dataset_.camera_frames[0].world_from_cam.rotation;
  EXPECT_GT((map_from_world_.rotation * (first_rotation * Eigen::Vector3d::UnitZ())).x(), 1 - 1e-12);
  EXPECT_GT((map_from_world_.rotation * -(first_rotation * Eigen::Vector3d::UnitY())).z(), 1 - 1e-12);
  EXPECT_LT((map_from_world_ * dataset_.camera_frames[0].world_from_cam.translation).norm(), 1e-9);
}

// Colmap-PCD's own code for the first image's pose, transcribed (commit 9cd7d9b):
//   src/sfm/incremental_mapper.cc, IncrementalMapper::RegisterInitialImagePairByDepthProj:
//     roll = DegToRad(init_image_roll); pitch = -DegToRad(init_image_pitch);
//     yaw = -DegToRad(init_image_yaw);
//     R_wc = AngleAxis(yaw, UnitY) * AngleAxis(pitch, UnitX) * AngleAxis(roll, UnitZ);
//     t_wc = (-init_image_y, -init_image_z, init_image_x);
//     image1.Qvec = R_wc^T, image1.Tvec = -R_wc^T t_wc   (cam_from_world of its internal world)
//   src/lidar/ply.cc, PointCloudProcess::PointCloudDirectionTrans: the map's (x, y, z) becomes
//     (-y, -z, x) in that internal world.
// Our export must produce those six numbers for the camera they place, and our import of the model
// must give back that camera, with the map frame as our world.
TEST(ColmapPcdConvention, ExportAndImportMatchColmapPcdsInitPoseCode) {
  struct Init { double x, y, z, roll_deg, pitch_deg, yaw_deg; };
  for (const Init& in : {Init{0.10, 0.02, 1.71, 0, 0, 30}, Init{2.0, -1.0, 0.5, 0.798, -0.390, 0.0},
                         Init{-3.0, 4.0, 1.2, 12.0, -7.5, -135.0}}) {
    const double d = M_PI / 180;
    const Eigen::Matrix3d r_wc = (Eigen::AngleAxisd(-in.yaw_deg * d, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(-in.pitch_deg * d, Eigen::Vector3d::UnitX()) *
                                  Eigen::AngleAxisd(in.roll_deg * d, Eigen::Vector3d::UnitZ()))
                                     .toRotationMatrix();
    const Eigen::Vector3d t_wc(-in.y, -in.z, in.x);
    const Rigid3d int_from_cam(Eigen::Quaterniond(r_wc), t_wc);
    Eigen::Matrix3d int_from_map;
    int_from_map << 0, -1, 0, 0, 0, -1, 1, 0, 0;
    const Rigid3d world_from_cam = Rigid3d(Eigen::Quaterniond(int_from_map.transpose()), Eigen::Vector3d::Zero()) * int_from_cam;

    // Export: the init options for this camera (map frame = world).
    Eigen::Matrix3d map_from_body;
    Eigen::Vector3d position;
    MapBodyFromWorldFromCam(Rigid3d(), world_from_cam, &map_from_body, &position);
    const RollPitchYaw rpy = RollPitchYawFromRotation(map_from_body);
    EXPECT_NEAR(position.x(), in.x, 1e-9);
    EXPECT_NEAR(position.y(), in.y, 1e-9);
    EXPECT_NEAR(position.z(), in.z, 1e-9);
    EXPECT_NEAR(rpy.roll / d, in.roll_deg, 1e-7);
    EXPECT_NEAR(rpy.pitch / d, in.pitch_deg, 1e-7);
    EXPECT_NEAR(rpy.yaw / d, in.yaw_deg, 1e-7);
    // Import: the angles back to the camera.
    const Rigid3d back = WorldFromCamFromMapBody(Rigid3d(), RotationFromRollPitchYaw(rpy), position);
    EXPECT_LT(TranslationDifference(back, world_from_cam), 1e-9);
    EXPECT_LT(RotationDifferenceDeg(back.rotation, world_from_cam.rotation), 1e-7);
    // A camera level and looking along the map's +x with yaw 30 deg looks 30 deg to the left (+y).
    if (in.yaw_deg == 30) {
      const Eigen::Vector3d view = world_from_cam.rotation * Eigen::Vector3d::UnitZ();
      EXPECT_NEAR(view.x(), std::cos(30 * d), 1e-9);
      EXPECT_NEAR(view.y(), std::sin(30 * d), 1e-9);
      EXPECT_NEAR(view.z(), 0, 1e-9);
    }
  }
}

TEST_F(ColmapPcd, ImportsAHandMadePosePly) {
  const std::string path = dir_ / "pose.ply";
  {
    std::ofstream f(path);
    f << "ply\nformat ascii 1.0\nelement vertex " << dataset_.camera_frames.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nproperty float roll\nproperty float pitch\n"
         "property float yaw\nend_header\n"
      << std::setprecision(12);
    for (size_t i = 0; i < dataset_.camera_frames.size(); ++i) {
      if (i == 3) {
        f << "nan nan nan nan nan nan\n";  // not registered
        continue;
      }
      const Rigid3d& wc = dataset_.ground_truth->world_from_cam[i];
      const Eigen::Vector3d p = map_from_world_ * wc.translation;
      const Eigen::Matrix3d r =
          map_from_world_.rotation.toRotationMatrix() * wc.rotation.toRotationMatrix() * CamFromBody();
      f << p.x() << " " << p.y() << " " << p.z() << " " << std::atan2(r(2, 1), r(2, 2)) << " " << std::asin(-r(2, 0))
        << " " << std::atan2(r(1, 0), r(0, 0)) << "\n";
    }
  }
  const Reconstruction model = ImportColmapPcdPosePly(path, dataset_);
  EXPECT_EQ(model.Images().size(), dataset_.camera_frames.size() - 1);
  EXPECT_FALSE(model.ExistsImage(4));
  for (size_t i = 0; i < dataset_.camera_frames.size(); ++i) {
    if (i == 3) continue;
    const Image& image = model.GetImage(static_cast<image_t>(i + 1));
    EXPECT_EQ(image.name, dataset_.camera_frames[i].name);
    const Rigid3d& truth = dataset_.ground_truth->world_from_cam[i];
    EXPECT_LT(TranslationDifference(image.cam_from_world.Inverse(), truth), 1e-6) << i;
    EXPECT_LT(RotationDifferenceDeg(image.cam_from_world.Inverse().rotation, truth.rotation), 1e-5) << i;
  }
  // Bad files name the file and line.
  std::ofstream(dir_ / "bad.ply") << "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nend_header\n";
  EXPECT_THROW(ImportColmapPcdPosePly(dir_ / "bad.ply", dataset_), FormatError);
}

TEST_F(ColmapPcd, ImportsAModelInItsInternalFrame) {
  // x_int = -y_map, y_int = -z_map, z_int = x_map.
  Eigen::Matrix3d int_from_map;
  int_from_map.row(0) = -Eigen::Vector3d::UnitY().transpose();
  int_from_map.row(1) = -Eigen::Vector3d::UnitZ().transpose();
  int_from_map.row(2) = Eigen::Vector3d::UnitX().transpose();
  const Rigid3d int_from_world = Rigid3d(Eigen::Quaterniond(int_from_map), Eigen::Vector3d::Zero()) * map_from_world_;
  Reconstruction theirs;
  Camera camera = dataset_.rig.cameras[0].camera;
  camera.camera_id = 1;
  theirs.AddCamera(camera);
  for (size_t i = 0; i < dataset_.camera_frames.size(); ++i) {
    Image image;
    image.image_id = static_cast<image_t>(10 + i);  // their ids, not ours
    image.name = dataset_.camera_frames[i].name;
    image.camera_id = 1;
    image.cam_from_world = dataset_.ground_truth->world_from_cam[i].Inverse() * int_from_world.Inverse();
    theirs.AddImage(image);
  }
  WriteModel(dir_ / "theirs", theirs, ModelFormat::kBinary);
  const auto cli = testing::RunCommand(std::string(LVBA_BINARY) + " import-colmap-pcd --dataset " + dir_ / "sim" +
                                       " --no-keyframes --model " + dir_ / "theirs" + " --out " + dir_ / "ours");
  ASSERT_EQ(cli.exit_code, 0) << cli.output;
  const Reconstruction ours = ReadModel(dir_ / "ours");
  ASSERT_EQ(ours.Images().size(), dataset_.camera_frames.size());
  for (size_t i = 0; i < dataset_.camera_frames.size(); ++i) {
    const Rigid3d& truth = dataset_.ground_truth->world_from_cam[i];
    const Rigid3d got = ours.GetImage(static_cast<image_t>(i + 1)).cam_from_world.Inverse();
    EXPECT_LT(TranslationDifference(got, truth), 1e-6) << i;
    EXPECT_LT(RotationDifferenceDeg(got.rotation, truth.rotation), 1e-5) << i;
  }
  // lvba eval judges the imported model on the same frames.
  const auto eval = testing::RunCommand(std::string(LVBA_BINARY) + " eval --dataset " + dir_ / "sim" +
                                        " --no-keyframes --model " + dir_ / "ours" + " --out " + dir_ / "eval");
  EXPECT_EQ(eval.exit_code, 0) << eval.output;
}

}  // namespace
}  // namespace lvba
