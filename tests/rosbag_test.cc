// --format rosbag on a simulated recording written as bags of every message kind, time convention
// and compression (tools/write_test_bag.cc, rosbag_storage's writer): the reader finds the folder
// format's frames and poses, undoes the sweep motion with the right per-point times, decodes every
// image encoding, selects frames while reading, and rejects bad bags with one clear line.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "dataset/dataset_loader.h"
#include "dataset/rosbag_dataset.h"
#include "geometry/timed_pose.h"
#include "image/image_io.h"
#include "lidar/scan_io.h"
#include "support/read_file.h"
#include "support/run_command.h"
#include "support/simulated_dataset.h"
#include "support/temp_dir.h"
#include "util/error.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;

// tools/write_test_bag.cc records simulated time 0 at this epoch.
constexpr double kEpoch = 1700000000.0;

class RosbagTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    SimulatorOptions street = testing::SmallStreet(7, 0, 0);
    street.frames = 12;
    spinning_ = new Dataset(testing::SimulateAndLoadAllFrames(street, *dir_ / "spinning"));
    street.lidar = "livox";
    livox_ = new Dataset(testing::SimulateAndLoadAllFrames(street, *dir_ / "livox"));
  }
  static void TearDownTestSuite() {
    delete spinning_, delete livox_, delete dir_;
  }

  // Writes `source` as a bag with the writer's `args`; returns the bag's path.
  static std::string WriteBag(const Dataset& source, const std::string& name, const std::string& args) {
    const std::string bag = *dir_ / (name + ".bag");
    const testing::CommandResult r =
        testing::RunCommand(std::string(LVBA_WRITE_TEST_BAG) + " --dataset " + source.root + " --out " + bag + " " + args);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return bag;
  }

  static DatasetLoadOptions BagOptions(const std::string& bag) {
    DatasetLoadOptions load;
    load.select_keyframes = false;
    load.rosbag.rig_path = bag + ".rig.yaml";
    return load;
  }

  // The bag's frames against the folder's: the same count, times and poses; scans (after motion
  // compensation) point for point within `scan_tolerance_m`.
  static void ExpectSameFrames(const Dataset& folder, const Dataset& bag, double scan_tolerance_m) {
    ASSERT_EQ(bag.camera_frames.size(), folder.camera_frames.size());
    for (size_t i = 0; i < folder.camera_frames.size(); ++i) {
      const CameraFrame& a = folder.camera_frames[i];
      const CameraFrame& b = bag.camera_frames[i];
      EXPECT_NEAR(a.timestamp + kEpoch, b.timestamp, 2e-6);
      EXPECT_LT(TranslationDifference(a.world_from_cam, b.world_from_cam), 1e-4) << i;
      EXPECT_LT(RotationDifferenceDeg(a.world_from_cam.rotation, b.world_from_cam.rotation), 1e-3) << i;
    }
    ASSERT_EQ(bag.lidar_frames.size(), folder.lidar_frames.size());
    double worst = 0;
    for (size_t i = 0; i < folder.lidar_frames.size(); ++i) {
      const LidarFrame& a = folder.lidar_frames[i];
      const LidarFrame& b = bag.lidar_frames[i];
      // Ouster and Livox stamp a sweep at its start, the others within it: the frame's time and
      // pose may differ by part of a sweep, its points in the world may not.
      EXPECT_NEAR(a.timestamp + kEpoch, b.timestamp, 0.06);
      EXPECT_EQ(b.keyframe, a.keyframe) << i;
      const Scan sa = ReadScan(a.scan_path).points;
      const Scan sb = ReadScan(b.scan_path).points;
      ASSERT_EQ(sa.size(), sb.size()) << i;
      for (size_t k = 0; k < sa.size(); k += 7) {
        const Eigen::Vector3d pa = a.world_from_lidar * sa[k].Position(), pb = b.world_from_lidar * sb[k].Position();
        worst = std::max(worst, (pa - pb).norm());
      }
    }
    EXPECT_LT(worst, scan_tolerance_m);
  }

  static double MeanImageDifference(const std::string& a, const std::string& b) {
    const ImageRgb8 x = ReadImageRgb8(a), y = ReadImageRgb8(b);
    EXPECT_EQ(x.width, y.width);
    EXPECT_EQ(x.height, y.height);
    if (x.data.size() != y.data.size()) return 1e9;
    double sum = 0;
    for (size_t i = 0; i < x.data.size(); ++i) sum += std::abs(int(x.data[i]) - int(y.data[i]));
    return sum / double(x.data.size());
  }

  static testing::TempDir* dir_;
  static Dataset* spinning_;
  static Dataset* livox_;
};

testing::TempDir* RosbagTest::dir_ = nullptr;
Dataset* RosbagTest::spinning_ = nullptr;
Dataset* RosbagTest::livox_ = nullptr;

struct BagCase {
  std::string name, writer_args;
  bool livox_scene;
  double image_tolerance;  // mean absolute 8-bit difference to the folder's images
};

class RosbagKinds : public RosbagTest, public ::testing::WithParamInterface<BagCase> {};

// Every case skews the scans by the sensor's motion during the sweep (about 1 m at the end of a
// 0.1 s sweep here): only a reader that takes each point's time in the driver's own unit and
// reference gets the folder's scans back within 2 mm.
TEST_P(RosbagKinds, GivesTheFolderFormatsFramesPosesScansAndImages) {
  const BagCase& c = GetParam();
  const Dataset& folder = c.livox_scene ? *livox_ : *spinning_;
  const std::string bag = WriteBag(folder, c.name, c.writer_args + " --skew");
  const Dataset d = LoadDataset(bag, BagOptions(bag));
  EXPECT_EQ(d.format, "rosbag");
  ExpectSameFrames(folder, d, 2e-3);
  for (size_t i = 0; i < d.camera_frames.size(); i += 5) {
    EXPECT_LE(MeanImageDifference(folder.camera_frames[i].image_path, d.camera_frames[i].image_path), c.image_tolerance)
        << c.name << " image " << i;
  }
  for (const std::string& w : d.warnings) EXPECT_EQ(w.find("motion compensation"), std::string::npos) << w;
}

INSTANTIATE_TEST_SUITE_P(
    Bags, RosbagKinds,
    ::testing::Values(
        BagCase{"velodyne_rgb8_odometry_lz4", "--time velodyne --image rgb8 --pose odometry --compression lz4", false, 0},
        BagCase{"ouster_bgr8_posestamped_bz2", "--time ouster --image bgr8 --pose posestamped --compression bz2", false, 0},
        BagCase{"hesai_png_uncompressed", "--time hesai --image png --compression none", false, 0},
        BagCase{"livox_pointcloud2_jpeg", "--time livox --image jpeg", true, 4},
        BagCase{"livox_custom_msg_imu_poses", "--lidar livox --pose-frame imu", true, 0},
        BagCase{"livox2_custom_msg", "--lidar livox2 --image png", true, 0},
        BagCase{"velodyne_imu_poses_bayer", "--time velodyne --pose-frame imu --image bayer_rggb8", false, 25}),
    [](const ::testing::TestParamInfo<BagCase>& info) { return info.param.name; });

TEST_F(RosbagTest, WithoutPerPointTimesScansAreUsedAsTheyAreAndTheRunSaysSo) {
  const std::string bag = WriteBag(*spinning_, "no_times", "--time none");
  const Dataset d = LoadDataset(bag, BagOptions(bag));
  ExpectSameFrames(*spinning_, d, 1e-6);
  bool warned = false;
  for (const std::string& w : d.warnings) warned |= w.find("without motion compensation") != std::string::npos;
  EXPECT_TRUE(warned);
  // And a skewed sweep read without its times is off by decimetres: the 2 mm above means something.
  const std::string skewed = WriteBag(*spinning_, "skewed_no_times", "--time none --skew");
  const Dataset s = LoadDataset(skewed, BagOptions(skewed));
  const Scan a = ReadScan(spinning_->lidar_frames[5].scan_path).points, b = ReadScan(s.lidar_frames[5].scan_path).points;
  double worst = 0;
  for (size_t k = 0; k < a.size(); ++k) worst = std::max(worst, (a[k].Position() - b[k].Position()).norm());
  EXPECT_GT(worst, 0.1);
}

TEST_F(RosbagTest, SelectsFramesWhileReadingAndReusesTheCache) {
  const std::string bag = WriteBag(*spinning_, "select", "--skew");
  DatasetLoadOptions load = BagOptions(bag);
  ParseFrameRange("3:8", &load);
  const Dataset d = LoadDataset(bag, load);
  ASSERT_EQ(d.camera_frames.size(), 5u);
  for (size_t i = 0; i < 5; ++i) EXPECT_NEAR(d.camera_frames[i].timestamp, spinning_->camera_frames[i + 3].timestamp + kEpoch, 2e-6);
  // LiDAR frames: those within the cameras' span and the nearest at each end, as for folders.
  DatasetLoadOptions folder_load;
  folder_load.select_keyframes = false;
  ParseFrameRange("3:8", &folder_load);
  const Dataset folder = LoadDataset(spinning_->root, folder_load);
  ExpectSameFrames(folder, d, 2e-3);
  // Only the selected images were unpacked.
  size_t unpacked = 0;
  for (const auto& e : fs::directory_iterator(fs::path(d.camera_frames[0].image_path).parent_path())) unpacked += e.is_regular_file();
  EXPECT_EQ(unpacked, 5u);
  // The same options again read the cache; a different range unpacks anew.
  const auto written = fs::last_write_time(d.camera_frames[0].image_path);
  const Dataset again = LoadDataset(bag, load);
  EXPECT_EQ(again.camera_frames[0].image_path, d.camera_frames[0].image_path);
  EXPECT_EQ(fs::last_write_time(again.camera_frames[0].image_path), written);
  ExpectSameFrames(folder, again, 2e-3);
  ParseFrameRange("0:4", &load);
  const Dataset other = LoadDataset(bag, load);
  EXPECT_NE(fs::path(other.camera_frames[0].image_path).parent_path(), fs::path(d.camera_frames[0].image_path).parent_path());
  // Keyframe selection while reading keeps what the folder loader keeps.
  DatasetLoadOptions key_bag = BagOptions(bag), key_folder;
  key_bag.select_keyframes = key_folder.select_keyframes = true;
  key_bag.keyframe_distance = key_folder.keyframe_distance = 2.5;
  const Dataset kb = LoadDataset(bag, key_bag), kf = LoadDataset(spinning_->root, key_folder);
  ASSERT_LT(kf.camera_frames.size(), spinning_->camera_frames.size());
  ExpectSameFrames(kf, kb, 2e-3);
}

// One line naming the bag and what was expected, and nothing left behind.
void ExpectLoadError(const std::string& bag, const DatasetLoadOptions& load, const std::vector<std::string>& parts) {
  try {
    LoadDataset(bag, load);
    ADD_FAILURE() << "loaded " << bag;
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    for (const std::string& p : parts) EXPECT_NE(m.find(p), std::string::npos) << "'" << p << "' not in: " << m;
  }
}

// Runs that unpack the same bag into the same cache at once each end with a whole cache, and none
// removes, as stale, the unpacking another has just put in place.
TEST_F(RosbagTest, RunsUnpackingTheSameBagAtOnceAllSucceed) {
  const std::string bag = WriteBag(*spinning_, "concurrent", "");
  const std::string lvba = LVBA_BINARY;
  for (int round = 0; round < 3; ++round) {
    const std::string cache = *dir_ / ("concurrent_cache_" + std::to_string(round));
    const std::string inspect = lvba + " inspect --dataset " + bag + " --rig " + bag + ".rig.yaml --no-keyframes --bag-cache " + cache;
    std::string both;
    for (const char* run : {"a", "b", "c"}) {
      const std::string log = cache + "." + run;
      both += "(" + inspect + " > " + log + ".log 2>&1; echo $? > " + log + ".rc) & ";
    }
    ASSERT_EQ(testing::RunCommand(both + "wait").exit_code, 0);
    for (const char* run : {"a", "b", "c"}) {
      const std::string log = cache + "." + run;
      EXPECT_EQ(testing::ReadText(log + ".rc"), "0\n") << testing::ReadText(log + ".log");
    }
    size_t unpacked = 0;
    for (const auto& e : fs::directory_iterator(cache)) {
      const std::string name = e.path().filename().string();
      EXPECT_EQ(name.find(".tmp-"), std::string::npos) << name;
      unpacked += e.is_directory() ? 1 : 0;
    }
    EXPECT_EQ(unpacked, 1u);
    // The cache in place is whole: a later run reads it.
    const testing::CommandResult later = testing::RunCommand(inspect);
    EXPECT_EQ(later.exit_code, 0) << later.output;
    EXPECT_NE(later.output.find("camera frames: 12"), std::string::npos) << later.output;
  }
}

TEST_F(RosbagTest, BadBagsGetOneClearLine) {
  const std::string bag = WriteBag(*spinning_, "good", "--second-camera-topic");
  DatasetLoadOptions load = BagOptions(bag);
  // Two image topics: the error lists them; choosing one works.
  ExpectLoadError(bag, load, {bag, "several image", "/camera/image", "/camera2/image", "--image-topic"});
  load.rosbag.image_topic = "/nope";
  ExpectLoadError(bag, load, {bag, "no topic /nope", "/points (sensor_msgs/PointCloud2)"});
  load.rosbag.image_topic = "/points";
  ExpectLoadError(bag, load, {"has type sensor_msgs/PointCloud2", "sensor_msgs/Image"});
  load.rosbag.image_topic = "/camera2/image";
  EXPECT_EQ(LoadDataset(bag, load).camera_frames.size(), spinning_->camera_frames.size());

  // A cut-off bag (no index at its end).
  const std::string cut = *dir_ / "cut.bag";
  fs::copy_file(bag, cut);
  fs::resize_file(cut, fs::file_size(bag) / 2);
  DatasetLoadOptions cut_load = BagOptions(bag);
  ExpectLoadError(cut, cut_load, {cut, "rosbag reindex"});
  EXPECT_FALSE(fs::exists(cut + ".lvba"));

  // An unknown encoding.
  const std::string yuv = WriteBag(*spinning_, "yuv", "--image yuv422");
  ExpectLoadError(yuv, BagOptions(yuv), {yuv, "/camera/image", "'yuv422' is not supported"});
  EXPECT_FALSE(fs::exists(yuv + ".lvba"));

  // Poses with a hole: a TUM file without the middle second.
  const std::string tum = *dir_ / "gap.tum";
  {
    std::vector<TimedPose> poses;
    for (const LidarFrame& f : spinning_->lidar_frames) {
      if (f.timestamp - spinning_->lidar_frames[0].timestamp > 0.35 && f.timestamp - spinning_->lidar_frames[0].timestamp < 0.75) continue;
      poses.push_back({f.timestamp + kEpoch, f.world_from_lidar});
    }
    WriteTumFile(tum, poses);
  }
  DatasetLoadOptions gap = BagOptions(bag);
  gap.rosbag.image_topic = "/camera/image";
  gap.rosbag.max_pose_gap = 0.3;
  gap.initial_poses = tum;
  ExpectLoadError(bag, gap, {tum, "no pose near", "jump from"});

  // Poses that cover only part of the recording: the rest is skipped with a warning naming the stamp.
  const std::string part = *dir_ / "part.tum";
  {
    std::vector<TimedPose> poses;
    for (size_t i = 4; i < spinning_->lidar_frames.size(); ++i) poses.push_back({spinning_->lidar_frames[i].timestamp + kEpoch, spinning_->lidar_frames[i].world_from_lidar});
    WriteTumFile(part, poses);
  }
  DatasetLoadOptions partial = gap;
  partial.rosbag.max_pose_gap = 1.0;
  partial.initial_poses = part;
  const Dataset p = LoadDataset(bag, partial);
  EXPECT_LT(p.camera_frames.size(), spinning_->camera_frames.size());
  EXPECT_GE(p.camera_frames.front().timestamp, spinning_->lidar_frames[4].timestamp + kEpoch);
  bool warned = false;
  for (const std::string& w : p.warnings) warned |= w.find("images outside the poses' time span skipped (first at") != std::string::npos;
  EXPECT_TRUE(warned);

  // A pose frame lvba does not know.
  const std::string body_rig = *dir_ / "body_rig.yaml";
  fs::copy_file(bag + ".rig.yaml", body_rig);
  std::ofstream(body_rig, std::ios::app) << "pose_frame: body\n";
  DatasetLoadOptions body = BagOptions(bag);
  body.rosbag.rig_path = body_rig;
  ExpectLoadError(bag, body, {"body_rig.yaml", "pose_frame must be lidar or imu, not 'body'"});

  // No rig.
  DatasetLoadOptions no_rig = BagOptions(bag);
  no_rig.rosbag.rig_path = *dir_ / "missing.yaml";
  ExpectLoadError(bag, no_rig, {"missing.yaml", "--rig"});
}

TEST_F(RosbagTest, ListsTopicsFromTheIndex) {
  const std::string bag = WriteBag(*spinning_, "list", "--pose posestamped");
  const std::vector<BagTopic> topics = ListBagTopics(bag);
  ASSERT_EQ(topics.size(), 3u);
  EXPECT_EQ(topics[0].topic, "/camera/image");
  EXPECT_EQ(topics[0].count, spinning_->camera_frames.size());
  EXPECT_EQ(topics[1].type, "sensor_msgs/PointCloud2");
  EXPECT_EQ(topics[1].count, spinning_->lidar_frames.size());
  EXPECT_EQ(topics[2].type, "geometry_msgs/PoseStamped");
  EXPECT_EQ(topics[2].count, spinning_->lidar_frames.size() + 2);  // the writer adds one beyond each end
  const testing::CommandResult r = testing::RunCommand(std::string(LVBA_BINARY) + " inspect --dataset " + bag);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("/points  sensor_msgs/PointCloud2  12 messages  10.0 Hz"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("pass --rig"), std::string::npos) << r.output;
}

// The whole pipeline from a bag, as a user runs it, and a bad bag leaves no output behind.
TEST_F(RosbagTest, LvbaRunReadsABag) {
  const std::string bag = WriteBag(*spinning_, "run", "--time ouster --skew");
  const std::string out = *dir_ / "run_out";
  const std::string lvba = LVBA_BINARY;
  const testing::CommandResult r = testing::RunCommand(lvba + " run --dataset " + bag + " --rig " + bag +
                                                       ".rig.yaml --no-keyframes --quiet --no-trainer-outputs --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream images(out + "/sparse/0/images.txt");
  size_t image_lines = 0;
  for (std::string line; std::getline(images, line);) image_lines += !line.empty() && line[0] != '#';
  EXPECT_EQ(image_lines, 2 * spinning_->camera_frames.size());  // pose line + points line each
  const testing::CommandResult bad = testing::RunCommand(lvba + " run --dataset " + bag + " --rig " + bag +
                                                         ".rig.yaml --image-topic /nope --quiet --out " + *dir_ / "bad_out");
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("no topic /nope"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(*dir_ / "bad_out"));
}

}  // namespace
}  // namespace lvba
