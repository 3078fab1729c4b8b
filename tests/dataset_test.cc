#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dataset/dataset_loader.h"
#include "dataset/folder_format.h"
#include "image/image_io.h"
#include "lidar/scan_io.h"
#include "simulator/simulator.h"
#include "support/temp_dir.h"
#include "util/error.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

// One small simulated dataset shared by the tests of this file (read-only; tests that break it
// work on a copy).
class FolderDataset : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    SimulatorOptions o;
    o.frames = 8;
    o.width = 160;
    o.height = 120;
    o.lidar = "spinning32";
    o.pose_noise_m = 0, o.pose_noise_deg = 0, o.lidar_drift_m = 0, o.lidar_drift_deg = 0;
    Simulate(o, *dir_ / "sim");
  }
  static void TearDownTestSuite() { delete dir_; }

  static std::string Source() { return *dir_ / "sim"; }
  // A private copy (files copied, not linked) to corrupt.
  static std::string Copy(const TempDir& into) {
    fs::copy(Source(), into / "copy", fs::copy_options::recursive);
    return into / "copy";
  }
  static DatasetLoadOptions AllFrames() {
    DatasetLoadOptions o;
    o.select_keyframes = false;
    return o;
  }
  // The lvba::Error message of loading `dir`, or "" on success.
  static std::string LoadError(const std::string& dir, DatasetLoadOptions options = AllFrames()) {
    try {
      LoadDataset(dir, options);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }

  static TempDir* dir_;
};
TempDir* FolderDataset::dir_ = nullptr;

void Append(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::app) << text; }
void Replace(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::trunc) << text; }

TEST_F(FolderDataset, DetectsFormatAndLoads) {
  EXPECT_EQ(DetectDatasetFormat(Source()), "folder");
  const Dataset d = LoadDataset(Source(), AllFrames());
  EXPECT_EQ(d.camera_frames.size(), 8u);
  EXPECT_EQ(d.lidar_frames.size(), 8u);
  EXPECT_EQ(d.rig.cameras[0].camera.width, 160u);
  EXPECT_EQ(d.camera_frames[2].name, "000002.png");
  EXPECT_TRUE(d.warnings.empty());
}

TEST_F(FolderDataset, RoundTripThroughTheWriterWithLinkedFiles) {
  TempDir dir;
  const Dataset a = LoadDataset(Source(), AllFrames());
  WriteFolderDataset(dir / "again", a);
  EXPECT_TRUE(fs::is_symlink(dir / "again/lidar/scans/000000.bin"));
  EXPECT_TRUE(fs::is_symlink(dir / "again/camera/images/000000.png"));
  const Dataset b = LoadDataset(dir / "again", AllFrames());
  ASSERT_EQ(a.camera_frames.size(), b.camera_frames.size());
  ASSERT_EQ(a.lidar_frames.size(), b.lidar_frames.size());
  for (size_t i = 0; i < a.camera_frames.size(); ++i) {
    EXPECT_EQ(a.camera_frames[i].name, b.camera_frames[i].name);
    EXPECT_NEAR(a.camera_frames[i].timestamp, b.camera_frames[i].timestamp, 1e-12);
    EXPECT_EQ(a.camera_frames[i].world_from_cam.translation, b.camera_frames[i].world_from_cam.translation);
    EXPECT_EQ(a.ground_truth->world_from_cam[i].translation, b.ground_truth->world_from_cam[i].translation);
  }
  for (size_t i = 0; i < a.lidar_frames.size(); ++i) {
    EXPECT_EQ(a.lidar_frames[i].world_from_lidar.translation, b.lidar_frames[i].world_from_lidar.translation);
  }
  EXPECT_EQ(a.rig.cameras[0].camera.params, b.rig.cameras[0].camera.params);
  EXPECT_LT((a.rig.cameras[0].lidar_from_cam.ToMatrix4d() - b.rig.cameras[0].lidar_from_cam.ToMatrix4d()).norm(), 1e-15);
  EXPECT_EQ(a.ground_truth->exposures, b.ground_truth->exposures);
}

// Without camera/poses.txt the camera rides on the LiDAR trajectory: interpolated at the image
// time and composed with the extrinsic. The simulated camera fires 20 ms after its LiDAR frame, so
// this checks the time handling and the direction of lidar_from_cam against ground truth.
TEST_F(FolderDataset, CameraPosesDerivedFromLidarPosesMatchGroundTruth) {
  TempDir dir;
  const std::string copy = Copy(dir);
  fs::remove(copy + "/camera/poses.txt");
  const Dataset d = LoadDataset(copy, AllFrames());
  for (size_t i = 0; i < d.camera_frames.size() - 1; ++i) {
    EXPECT_LT(TranslationDifference(d.camera_frames[i].world_from_cam, d.ground_truth->world_from_cam[i]), 0.01) << i;
    EXPECT_LT(RotationDifferenceDeg(d.camera_frames[i].world_from_cam.rotation, d.ground_truth->world_from_cam[i].rotation), 0.1) << i;
  }
}

TEST_F(FolderDataset, FrameRangeAndKeyframes) {
  DatasetLoadOptions o = AllFrames();
  ParseFrameRange("2:5", &o);
  const Dataset d = LoadDataset(Source(), o);
  ASSERT_EQ(d.camera_frames.size(), 3u);
  EXPECT_EQ(d.camera_frames[0].name, "000002.png");
  EXPECT_EQ(d.ground_truth->world_from_cam.size(), 3u);
  // LiDAR frames span the kept camera frames.
  EXPECT_EQ(d.lidar_frames.size(), 3u);
  EXPECT_EQ(d.ground_truth->world_from_lidar.size(), 3u);
  EXPECT_NE(d.lidar_frames.front().scan_path.find("000002.bin"), std::string::npos);

  DatasetLoadOptions k;
  k.keyframe_distance = 1.2;  // the street car moves 0.5 m per frame
  k.keyframe_rotation_deg = 90;
  const Dataset kd = LoadDataset(Source(), k);
  EXPECT_EQ(kd.camera_frames.size(), 3u);  // frames 0, 3, 6
  EXPECT_EQ(kd.camera_frames[1].name, "000003.png");
  // All LiDAR frames between keyframes stay for the map; three of them are keyframes.
  EXPECT_EQ(kd.lidar_frames.size(), 7u);
  int keyframes = 0;
  for (const LidarFrame& f : kd.lidar_frames) keyframes += f.keyframe;
  EXPECT_EQ(keyframes, 3);

  EXPECT_THROW(ParseFrameRange("5:2", &o), OptionError);
  EXPECT_THROW(ParseFrameRange("x:3", &o), OptionError);
  ParseFrameRange("4", &o);
  EXPECT_EQ(o.first_frame, 4);
  EXPECT_EQ(o.last_frame, 5);
  ParseFrameRange("3:", &o);
  EXPECT_EQ(o.last_frame, -1);
  o.first_frame = 50, o.last_frame = 60;
  EXPECT_THROW(LoadDataset(Source(), o), OptionError);
}

TEST_F(FolderDataset, PerturbedCamerasGetTheSimulatorsNoiseTheSameForAChunk) {
  DatasetLoadOptions o = AllFrames();
  const Dataset clean = LoadDataset(Source(), o);
  o.perturb_cameras_m = 0.1, o.perturb_cameras_deg = 1.0;
  const Dataset noisy = LoadDataset(Source(), o);
  ASSERT_EQ(noisy.camera_frames.size(), clean.camera_frames.size());
  double moved = 0, turned = 0;
  for (size_t i = 0; i < clean.camera_frames.size(); ++i) {
    const Rigid3d& a = clean.camera_frames[i].world_from_cam;
    const Rigid3d& b = noisy.camera_frames[i].world_from_cam;
    moved += TranslationDifference(a, b) / clean.camera_frames.size();
    turned += RotationDifferenceDeg(a.rotation, b.rotation) / clean.camera_frames.size();
    EXPECT_GT(TranslationDifference(a, b), 1e-4) << i;
  }
  // Each axis N(0, s / sqrt(3)): the norms average about 0.92 s.
  EXPECT_GT(moved, 0.04);
  EXPECT_LT(moved, 0.16);
  EXPECT_GT(turned, 0.4);
  EXPECT_LT(turned, 1.6);
  EXPECT_EQ(clean.lidar_frames[3].world_from_lidar.translation, noisy.lidar_frames[3].world_from_lidar.translation);
  // A chunk (frames 2-4) draws the same errors for its images as the whole recording.
  ParseFrameRange("2:5", &o);
  const Dataset chunk = LoadDataset(Source(), o);
  ASSERT_EQ(chunk.camera_frames.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(chunk.camera_frames[i].world_from_cam.translation, noisy.camera_frames[2 + i].world_from_cam.translation);
  }
  o.perturb_cameras_m = -1;
  EXPECT_THROW(LoadDataset(Source(), o), OptionError);
}

TEST_F(FolderDataset, CountMismatchesNameBothFiles) {
  TempDir dir;
  const std::string copy = Copy(dir);
  fs::remove(copy + "/lidar/scans/000003.bin");
  const std::string error = LoadError(copy);
  EXPECT_NE(error.find("lidar/scans: has 7 scan files"), std::string::npos) << error;
  EXPECT_NE(error.find("poses.txt has 8 poses"), std::string::npos) << error;

  TempDir dir2;
  const std::string copy2 = Copy(dir2);
  Append(copy2 + "/camera/poses.txt", "9.9 0 0 0 0 0 0 1\n");
  const std::string error2 = LoadError(copy2);
  EXPECT_NE(error2.find("camera/poses.txt: has 9 poses but there are 8 images"), std::string::npos) << error2;
}

TEST_F(FolderDataset, BadLinesNameFileAndLine) {
  struct Case {
    std::string file, content, expected;
  };
  const std::vector<Case> cases = {
      {"lidar/poses.txt", "0 0 0 0 0 0 0 1\n0.1 nan 0 0 0 0 0 1\n", "lidar/poses.txt:2: field tx"},
      {"lidar/poses.txt", "0 0 0 0 0 0 0 1\n0 0 0 0 0 0 0 1\n", "timestamps must increase strictly"},
      {"camera/images.txt", "0.02 000000.png\n0.01 000001.png\n", "camera/images.txt:2: timestamps must increase"},
      {"camera/images.txt", "0.02 000000.png\n0.12 000000.png\n", "camera/images.txt:2: duplicate image name"},
      {"camera/images.txt", "0.02 missing.png\n", "camera/images.txt:1: image file"},
      {"camera/images.txt", "0.02\n", "camera/images.txt:1: expected 't name'"},
      {"rig.yaml", "camera: {model: PINHOLE, width: 160, height: 120, params: [1, 1, 1]}\nlidar_from_cam: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n",
       "camera: PINHOLE takes 4 parameters"},
      {"rig.yaml", "camera: {model: FISHEYE, width: 160, height: 120, params: [1, 1, 1, 1]}\nlidar_from_cam: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n",
       "unknown camera model 'FISHEYE'"},
      {"rig.yaml", "camera: {model: PINHOLE, width: 160, height: 120, params: [1, 1, 1, 1]}\nlidar_from_cam: [1,0,0,0, 0,1,0,0, 0,0,1,0]\n",
       "lidar_from_cam needs 16 numbers"},
      {"rig.yaml", "camera: {model: PINHOLE, width: 160, height: 120, params: [1, 1, 1, 1]}\nlidar_from_cam: [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n",
       "not a rigid transform"},
      {"rig.yaml", "camera: {model: PINHOLE, width: 160, height: 120, params: [1, 1, 1, 1]}\nlidar_from_cam: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\ntime_ofset: 0.1\n",
       "rig.yaml:3: unknown key 'time_ofset' (did you mean 'time_offset'?)"},
      {"rig.yaml", "camera: [unclosed\n", "rig.yaml"},
      {"gt/exposures.txt", "nope.png 1.0\n", "gt/exposures.txt:1: image nope.png is not in"},
  };
  for (const Case& c : cases) {
    TempDir dir;
    const std::string copy = Copy(dir);
    Replace(copy + "/" + c.file, c.content);
    const std::string error = LoadError(copy);
    EXPECT_NE(error.find(c.expected), std::string::npos) << c.file << ": got '" << error << "'";
  }
}

TEST_F(FolderDataset, UnreadableOrWrongSizeImagesAreErrors) {
  TempDir dir;
  const std::string copy = Copy(dir);
  Replace(copy + "/camera/images/000004.png", "not a png");
  std::string error = LoadError(copy);
  EXPECT_NE(error.find("000004.png: not a decodable image"), std::string::npos) << error;
  fs::copy_file(Source() + "/camera/images/000000.png", copy + "/camera/images/000004.png", fs::copy_options::overwrite_existing);
  Replace(copy + "/rig.yaml", "camera: {model: PINHOLE, width: 200, height: 120, params: [100, 100, 100, 60]}\n"
                              "lidar_from_cam: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n");
  error = LoadError(copy);
  EXPECT_NE(error.find("image is 160x120 but the camera is 200x120"), std::string::npos) << error;
}

// Rewrites `path` (a colour PNG) as grey and/or 16-bit, or at another size.
void RewritePng(const std::string& path, bool grey, bool sixteen_bit, cv::Size size = {}) {
  cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  if (grey) cv::cvtColor(image, image, cv::COLOR_BGR2GRAY);
  if (sixteen_bit) image.convertTo(image, CV_16U, 257.0);
  if (size.width > 0) cv::resize(image, image, size);
  ASSERT_TRUE(cv::imwrite(path, image)) << path;
}

TEST_F(FolderDataset, MixedImageSizesOrPixelFormatsNameTheOddImage) {
  struct Case {
    bool grey, sixteen_bit;
    cv::Size size;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {false, false, {200, 150}, "000003.png: image is 200x150 but the camera is 160x120"},
      {true, false, {}, "000003.png: 8-bit grey image, but"},
      {false, true, {}, "000003.png: 16-bit colour image, but"},
  };
  for (const Case& c : cases) {
    TempDir dir;
    const std::string copy = Copy(dir);
    RewritePng(copy + "/camera/images/000003.png", c.grey, c.sixteen_bit, c.size);
    const std::string error = LoadError(copy);
    EXPECT_NE(error.find(c.expected), std::string::npos) << error;
    if (c.size.width == 0) EXPECT_NE(error.find("000000.png is 8-bit colour"), std::string::npos) << error;
  }
}

TEST_F(FolderDataset, GreyAndSixteenBitRecordingsLoadWithAWarning) {
  TempDir dir;
  const std::string copy = Copy(dir);
  for (const auto& entry : fs::directory_iterator(copy + "/camera/images")) RewritePng(entry.path(), true, true);
  const Dataset d = LoadDataset(copy, AllFrames());
  EXPECT_EQ(d.camera_frames.size(), 8u);
  std::string all;
  for (const std::string& w : d.warnings) all += w + "\n";
  EXPECT_NE(all.find("grey images; read as three equal channels"), std::string::npos) << all;
  EXPECT_NE(all.find("16-bit images; scaled to 8 bits"), std::string::npos) << all;
  // Scaled, not clipped: a 16-bit grey value v*257 reads back as v in every channel.
  const ImageRgb8 colour = ReadImageRgb8(Source() + "/camera/images/000002.png");
  const ImageRgb8 grey = ReadImageRgb8(copy + "/camera/images/000002.png");
  const uint8_t* c = colour.At(40, 30);
  const uint8_t* g = grey.At(40, 30);
  EXPECT_EQ(g[0], g[1]);
  EXPECT_EQ(g[1], g[2]);
  EXPECT_NEAR(g[0], 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2], 1.5);
}

TEST_F(FolderDataset, TruncatedImagesAndScansNameTheFile) {
  TempDir dir;
  const std::string copy = Copy(dir);
  const std::string png = copy + "/camera/images/000005.png";
  const auto png_size = fs::file_size(png);
  fs::resize_file(png, png_size / 2);
  EXPECT_NE(LoadError(copy).find("000005.png: not a decodable image"), std::string::npos) << LoadError(copy);
  fs::copy_file(Source() + "/camera/images/000005.png", png, fs::copy_options::overwrite_existing);
  const std::string bin = copy + "/lidar/scans/000002.bin";
  fs::resize_file(bin, fs::file_size(bin) - 5);
  try {
    ReadScan(bin);
    ADD_FAILURE() << "a truncated .bin was read";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("000002.bin: KITTI .bin size"), std::string::npos) << e.what();
  }
}

TEST_F(FolderDataset, EmptyScansAreSkippedWithAWarning) {
  TempDir dir;
  const std::string copy = Copy(dir);
  Replace(copy + "/lidar/scans/000005.bin", "");
  const Dataset d = LoadDataset(copy, AllFrames());
  EXPECT_EQ(d.lidar_frames.size(), 7u);
  EXPECT_EQ(d.ground_truth->world_from_lidar.size(), 7u);
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_NE(d.warnings[0].find("000005.bin: empty scan"), std::string::npos);
}

TEST_F(FolderDataset, MissingFolderOrUnknownLayout) {
  TempDir dir;
  EXPECT_NE(LoadError(dir / "nope").find("dataset folder not found"), std::string::npos);
  fs::create_directories(dir / "empty");
  EXPECT_NE(LoadError(dir / "empty").find("unknown dataset layout"), std::string::npos);
  DatasetLoadOptions o = AllFrames();
  o.format = "rosbag2";
  EXPECT_NE(LoadError(Source(), o).find("format must be"), std::string::npos);
  // A ROS 2 bag is named as such.
  std::ofstream(dir / "rec.db3") << "x";
  EXPECT_NE(LoadError(dir / "rec.db3").find("ROS 2 bag"), std::string::npos);
}

TEST(ScanIo, ReadsBinPcdAndPlyAndDropsNonFinitePoints) {
  TempDir dir;
  Scan scan = {{1, 2, 3, 10}, {4, 5, 6, 20}, {std::nanf(""), 0, 0, 0}, {7, 8, INFINITY, 1}};
  WriteScanBin(dir / "s.bin", scan);
  const ScanReadResult bin = ReadScan(dir / "s.bin");
  ASSERT_EQ(bin.points.size(), 2u);
  EXPECT_EQ(bin.num_non_finite_dropped, 2u);
  EXPECT_EQ(bin.points[1].intensity, 20.0f);
  std::ofstream(dir / "s.pcd") << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\n"
                                   "COUNT 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
                                   "1 2 3 9\n4 5 6 8\nnan nan nan 0\n";
  const ScanReadResult pcd = ReadScan(dir / "s.pcd");
  ASSERT_EQ(pcd.points.size(), 2u);
  EXPECT_EQ(pcd.points[0].intensity, 9.0f);
  EXPECT_EQ(pcd.num_non_finite_dropped, 1u);
  std::ofstream(dir / "s.ply") << "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                                   "property float z\nend_header\n1 2 3\n4 5 6\n";
  const ScanReadResult ply = ReadScan(dir / "s.ply");
  ASSERT_EQ(ply.points.size(), 2u);
  EXPECT_EQ(ply.points[1].z, 6.0f);
  std::ofstream(dir / "bad.bin") << "123";
  EXPECT_THROW(ReadScan(dir / "bad.bin"), FormatError);
  std::ofstream(dir / "bad.pcd") << "garbage";
  EXPECT_THROW(ReadScan(dir / "bad.pcd"), FormatError);
  EXPECT_THROW(ReadScan(dir / "s.xyz"), Error);
}

}  // namespace
}  // namespace lvba

namespace lvba {
namespace {

// A simulated stereo rig written in the folder format: two cameras from rig.yaml's `cameras:`,
// images named by their camera's folder, paired into shots; selection keeps a shot's images together.
class RigDataset : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    SimulatorOptions o;
    o.frames = 6;
    o.width = 96, o.height = 72;
    o.lidar = "spinning32";
    o.cameras = "stereo";
    Simulate(o, *dir_ / "sim");
  }
  static void TearDownTestSuite() { delete dir_; }
  static testing::TempDir* dir_;
};
testing::TempDir* RigDataset::dir_ = nullptr;

TEST_F(RigDataset, LoadsEveryCameraWithItsImagesAndShots) {
  DatasetLoadOptions o;
  o.select_keyframes = false;
  const Dataset d = LoadDataset(*dir_ / "sim", o);
  ASSERT_EQ(d.rig.cameras.size(), 2u);
  EXPECT_EQ(d.rig.cameras[0].name, "left");
  EXPECT_EQ(d.rig.cameras[1].name, "right");
  EXPECT_EQ(d.rig.cameras[1].camera.camera_id, 2u);
  // The right camera 0.5 m along the left one's x axis.
  const Rigid3d left_from_right = d.rig.cameras[0].lidar_from_cam.Inverse() * d.rig.cameras[1].lidar_from_cam;
  EXPECT_NEAR((left_from_right.translation - Eigen::Vector3d(0.5, 0, 0)).norm(), 0, 0.05);  // extrinsic error
  ASSERT_EQ(d.camera_frames.size(), 12u);
  for (size_t i = 0; i < d.camera_frames.size(); ++i) {
    const CameraFrame& f = d.camera_frames[i];
    EXPECT_EQ(f.shot, i / 2) << f.name;
    EXPECT_EQ(f.camera, i % 2) << f.name;
    EXPECT_EQ(f.name.substr(0, f.name.find('/')), d.rig.cameras[f.camera].name);
    // Ground truth per image: the pair's true poses are 0.5 m apart.
    if (f.camera == 1) {
      EXPECT_NEAR(TranslationDifference(d.ground_truth->world_from_cam[i], d.ground_truth->world_from_cam[i - 1]), 0.5, 1e-9);
    }
  }
  // --frames and keyframes count shots.
  o.first_frame = 1, o.last_frame = 3;
  const Dataset two = LoadDataset(*dir_ / "sim", o);
  ASSERT_EQ(two.camera_frames.size(), 4u);
  EXPECT_EQ(two.camera_frames[0].name, "left/000001.png");
  EXPECT_EQ(two.camera_frames[3].name, "right/000002.png");
  EXPECT_EQ(two.camera_frames[3].shot, 1u);
}

TEST_F(RigDataset, RigYamlMistakesNameTheKeyAndLine) {
  const std::string rig = *dir_ / "sim/rig.yaml";
  std::ifstream in(rig);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_NE(text.find("cameras:"), std::string::npos) << text;
  struct Case {
    std::string from, to, expected;
  };
  for (const Case& c : std::vector<Case>{
           {"name: right", "name: left", "two cameras are named 'left'"},
           {"name: right", "name: my/right", "must be a folder name"},
           {"cameras:", "camera: {model: PINHOLE, width: 96, height: 72, params: [1, 1, 1, 1]}\ncameras:",
            "camera belongs inside each entry of cameras"},
           {"    time_offset: 0\n", "    time_offset: 0\n    rate: 10\n", "unknown key 'rate' in cameras["}}) {
    testing::TempDir dir;
    fs::copy(*dir_ / "sim", dir / "copy", fs::copy_options::recursive);
    std::string changed = text;
    const size_t at = changed.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    changed.replace(at, c.from.size(), c.to);
    std::ofstream(dir / "copy/rig.yaml") << changed;
    try {
      LoadDataset(dir / "copy");
      ADD_FAILURE() << "loaded despite " << c.to;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("rig.yaml:"), std::string::npos) << e.what();
    }
  }
  // An image outside every camera's folder.
  testing::TempDir dir;
  fs::copy(*dir_ / "sim", dir / "copy", fs::copy_options::recursive);
  fs::copy_file(dir / "copy/camera/images/left/000000.png", dir / "copy/camera/images/stray.png");
  std::ofstream(dir / "copy/camera/images.txt", std::ios::app) << "9.0 stray.png\n";
  try {
    LoadDataset(dir / "copy");
    ADD_FAILURE() << "loaded an image of no camera";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("images.txt:14: image stray.png is not in a camera's folder"), std::string::npos)
        << e.what();
  }
}

// Formats that carry one camera's images refuse a rig file with several cameras, in one line.
TEST_F(RigDataset, OneCameraFormatsRefuseARigFile) {
  testing::TempDir dir;
  fs::create_directories(dir / "livo/all_image");
  fs::create_directories(dir / "livo/all_pcd_body");
  fs::copy_file(*dir_ / "sim/rig.yaml", dir / "livo/rig.yaml");
  try {
    LoadDataset(dir / "livo");
    ADD_FAILURE() << "a FAST-LIVO2 folder took a two-camera rig";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("rig.yaml: lists 2 cameras"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lvba
