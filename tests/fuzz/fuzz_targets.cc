#include "fuzz/fuzz_targets.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>

#include "colmap_io/model_io.h"
#include "dataset/folder_format.h"
#include "dataset/ros_message_definition.h"
#include "lidar/scan_io.h"
#include "pipeline/chunk_plan.h"
#include "pipeline/chunked_run.h"
#include "support/random_reconstruction.h"
#include "util/error.h"

namespace lvba::fuzz {
namespace {

namespace fs = std::filesystem;

void WriteBytes(const std::string& path, const void* data, size_t size) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
}
void WriteText(const std::string& path, const std::string& text) { WriteBytes(path, text.data(), text.size()); }
std::string ReadBytes(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

// One scratch folder per process, removed at exit; libFuzzer runs millions of inputs in it.
const std::string& Scratch() {
  static const std::string dir = [] {
    std::string pattern = (fs::temp_directory_path() / "lvba-fuzz-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("fuzz: cannot create a scratch folder");
    static std::string to_remove = pattern;
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(to_remove, ec);
    });
    return pattern;
  }();
  return dir;
}

// A small valid model with side files, in one format; the fuzzer replaces one file of it.
const std::string& BaseModel(ModelFormat format) {
  static std::map<ModelFormat, std::string> dirs;
  auto it = dirs.find(format);
  if (it == dirs.end()) {
    const std::string dir = Scratch() + (format == ModelFormat::kBinary ? "/model_bin" : "/model_txt");
    testing::RandomReconstructionOptions o;
    o.num_cameras = 2, o.num_images = 3, o.num_points = 6, o.keypoints_per_image = 5;
    WriteModel(dir, testing::MakeRandomReconstruction(11, o), format);
    it = dirs.emplace(format, dir).first;
  }
  return it->second;
}

std::vector<std::string> ModelFiles(ModelFormat format) {
  const std::string ext = format == ModelFormat::kBinary ? ".bin" : ".txt";
  return {"cameras" + ext, "images" + ext, "points3D" + ext, "points3D_normals.txt", "exposures.txt"};
}

// A minimal valid folder dataset: three frames, tiny scans, empty image files (the folder reader
// checks that images exist; decoding is the dataset loader's job).
const std::string& BaseFolderDataset() {
  static const std::string dir = [] {
    const std::string d = Scratch() + "/folder";
    for (const char* sub : {"lidar/scans", "camera/images", "gt"}) fs::create_directories(d + "/" + sub);
    WriteText(d + "/rig.yaml",
              "camera: {model: PINHOLE, width: 64, height: 48, params: [50, 50, 32, 24]}\n"
              "lidar_from_cam: [0,0,1,0.1, -1,0,0,0, 0,-1,0,-0.05, 0,0,0,1]\ntime_offset: 0.0\n");
    std::string poses, images;
    for (int i = 0; i < 3; ++i) {
      const std::string t = std::to_string(0.1 * i);
      poses += t + " " + std::to_string(0.5 * i) + " 0 0 0 0 0 1\n";
      images += t + " 00000" + std::to_string(i) + ".png\n";
      WriteScanBin(d + "/lidar/scans/00000" + std::to_string(i) + ".bin", {{1, 2, 3, 4}, {5, 6, 7, 8}});
      WriteText(d + "/camera/images/00000" + std::to_string(i) + ".png", "");
    }
    WriteText(d + "/lidar/poses.txt", poses);
    WriteText(d + "/camera/images.txt", images);
    WriteText(d + "/camera/poses.txt", poses);
    WriteText(d + "/gt/lidar_poses.txt", poses);
    WriteText(d + "/gt/camera_poses.txt", poses);
    WriteText(d + "/gt/exposures.txt", "000000.png 1.0\n000001.png 0.8\n000002.png 1.25\n");
    return d;
  }();
  return dir;
}

const std::vector<std::string> kFolderFiles = {"rig.yaml",           "lidar/poses.txt",        "camera/images.txt",
                                               "camera/poses.txt",   "gt/lidar_poses.txt",     "gt/camera_poses.txt",
                                               "gt/exposures.txt"};
const std::vector<std::string> kScanExtensions = {".bin", ".pcd", ".ply"};

// Bad bytes must end in lvba::Error; every other exception escapes and is reported as a bug.
template <typename F>
bool ReadsCleanly(F&& read) {
  try {
    read();
    return true;
  } catch (const Error&) {
    return false;
  }
}

// Replaces file `name` of `base` with the bytes, runs `read`, puts the original back.
template <typename F>
bool WithFileReplaced(const std::string& base, const std::string& name, const uint8_t* data, size_t size, F&& read) {
  const std::string path = base + "/" + name;
  const bool existed = fs::exists(path);
  const std::string original = existed ? ReadBytes(path) : std::string();
  WriteBytes(path, data, size);
  const bool accepted = ReadsCleanly(read);
  if (existed) {
    WriteText(path, original);
  } else {
    fs::remove(path);
  }
  return accepted;
}

bool RunModel(ModelFormat format, const uint8_t* data, size_t size) {
  if (size == 0) return false;
  const std::vector<std::string> files = ModelFiles(format);
  const std::string& base = BaseModel(format);
  return WithFileReplaced(base, files[data[0] % files.size()], data + 1, size - 1, [&] { ReadModel(base); });
}

bool RunColmapBinary(const uint8_t* data, size_t size) { return RunModel(ModelFormat::kBinary, data, size); }
bool RunColmapText(const uint8_t* data, size_t size) { return RunModel(ModelFormat::kText, data, size); }

bool RunScans(const uint8_t* data, size_t size) {
  if (size == 0) return false;
  const std::string path = Scratch() + "/scan" + kScanExtensions[data[0] % kScanExtensions.size()];
  WriteBytes(path, data + 1, size - 1);
  return ReadsCleanly([&] { ReadScan(path); });
}

bool RunFolderFormat(const uint8_t* data, size_t size) {
  if (size == 0) return false;
  const std::string& base = BaseFolderDataset();
  return WithFileReplaced(base, kFolderFiles[data[0] % kFolderFiles.size()], data + 1, size - 1,
                   [&] { ReadFolderDataset(base); });
}

// Livox's CustomMsg as a bag stores it: what the definition decoder reads without generated headers.
const char* kCustomMsgDefinition =
    "std_msgs/Header header\nuint64 timebase\nuint32 point_num\nuint8 lidar_id\nuint8[3] rsvd\n"
    "CustomPoint[] points\n"
    "================================================================================\n"
    "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n"
    "================================================================================\n"
    "MSG: livox_ros_driver/CustomPoint\nuint32 offset_time\nfloat32 x\nfloat32 y\nfloat32 z\nuint8 reflectivity\n"
    "uint8 tag\nuint8 line\n";

// Even selectors: the bytes are a definition text to parse; odd ones: a CustomMsg to decode.
bool RunRosMessages(const uint8_t* data, size_t size) {
  if (size == 0) return false;
  return ReadsCleanly([&] {
    if (data[0] % 2 == 0) {
      RosMessageDefinition("livox_ros_driver/CustomMsg", std::string(reinterpret_cast<const char*>(data + 1), size - 1));
    } else {
      static const RosMessageDefinition custom("livox_ros_driver/CustomMsg", kCustomMsgDefinition);
      custom.Decode(data + 1, size - 1);
    }
  });
}

// A plan of two chunks as `lvba chunk-plan` writes it.
const std::string& BaseChunkPlan() {
  static const std::string dir = [] {
    const std::string d = Scratch() + "/plan";
    ChunkPlan plan;
    plan.dataset = "/data/street", plan.format = "folder", plan.overlap_frames = 1;
    plan.chunks = {{0, 3, {"000000.png", "000001.png", "000002.png"}}, {2, 4, {"000002.png", "000003.png"}}};
    WriteChunkPlan(d, plan);
    return d;
  }();
  return dir;
}

const std::vector<std::string> kChunkPlanFiles = {"plan.json", "chunk_000.images", "chunk_001.images"};

bool RunChunkPlan(const uint8_t* data, size_t size) {
  if (size == 0) return false;
  const std::string& base = BaseChunkPlan();
  return WithFileReplaced(base, kChunkPlanFiles[data[0] % kChunkPlanFiles.size()], data + 1, size - 1,
                          [&] { ReadChunkPlan(base); });
}

// A chunk run's report.json as the merge reads it back.
bool RunChunkReport(const uint8_t* data, size_t size) {
  if (size == 0) return false;
  const std::string dir = Scratch() + "/chunk_run";
  fs::create_directories(dir);
  WriteBytes(dir + "/report.json", data + 1, size - 1);
  RunResult result;
  return ReadsCleanly([&] { AddChunkReport(dir, data[0] % 3, &result); });
}

const char* kChunkReportSeed =
    R"({"counts": {"plane_voxels": 120, "plane_points": 5000, "plane_point_fraction": 0.6, "scene_points": 800,)"
    R"( "global_scene_points": 40, "residual_blocks": 3000, "lidar_lm_iterations": 7, "visual_lm_iterations": 12},)"
    R"( "degraded": [], "warnings": ["3 non-finite scan points dropped"]})";

void WriteSeed(const std::string& dir, size_t index, size_t selector, const std::string& content) {
  fs::create_directories(dir);
  WriteText(dir + "/seed_" + std::to_string(index), std::string(1, static_cast<char>(selector)) + content);
}

// Small valid scans in every format and encoding the readers support.
std::vector<std::pair<size_t, std::string>> ScanSeeds() {
  std::string bin;
  const float points[] = {1, 2, 3, 10, 4, 5, 6, 20, -1, 0.5f, 2, 0};
  bin.assign(reinterpret_cast<const char*>(points), sizeof(points));
  const std::string pcd_header = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\n"
                                 "COUNT 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\n";
  const std::string ply_header = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                                 "property float intensity\nend_header\n";
  return {{0, bin},
          {1, pcd_header + "DATA ascii\n1 2 3 10\n4 5 6 20\n-1 0.5 2 0\n"},
          {1, pcd_header + "DATA binary\n" + bin},
          {2, "ply\nformat ascii 1.0\n" + ply_header + "1 2 3 10\n4 5 6 20\n-1 0.5 2 0\n"},
          {2, "ply\nformat binary_little_endian 1.0\n" + ply_header + bin}};
}

}  // namespace

const std::vector<Target>& Targets() {
  static const std::vector<Target> targets = {{"colmap_binary", RunColmapBinary},
                                              {"colmap_text", RunColmapText},
                                              {"scans", RunScans},
                                              {"folder_format", RunFolderFormat},
                                              {"ros_messages", RunRosMessages},
                                              {"chunk_plan", RunChunkPlan},
                                              {"chunk_report", RunChunkReport}};
  return targets;
}

const Target& TargetNamed(const std::string& name) {
  for (const Target& t : Targets()) {
    if (name == t.name) return t;
  }
  throw std::invalid_argument("fuzz: no target named '" + name + "'");
}

void WriteSeeds(const std::string& target, const std::string& dir) {
  const std::string& name = TargetNamed(target).name;
  if (name == std::string("colmap_binary") || name == std::string("colmap_text")) {
    const ModelFormat format = name == std::string("colmap_binary") ? ModelFormat::kBinary : ModelFormat::kText;
    const std::vector<std::string> files = ModelFiles(format);
    for (size_t i = 0; i < files.size(); ++i) WriteSeed(dir, i, i, ReadBytes(BaseModel(format) + "/" + files[i]));
  } else if (name == std::string("scans")) {
    const auto seeds = ScanSeeds();
    for (size_t i = 0; i < seeds.size(); ++i) WriteSeed(dir, i, seeds[i].first, seeds[i].second);
  } else if (name == std::string("ros_messages")) {
    WriteSeed(dir, 0, 0, kCustomMsgDefinition);
    WriteSeed(dir, 1, 2, "Header header\nfloat64[] values\nstring name\nint8 KIND=3\n"
                         "================================================================================\n"
                         "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n");
    // header (seq, stamp, "livox"), timebase, point_num 2, lidar_id, rsvd[3], two points.
    std::string m;
    auto put = [&m](const void* p, size_t n) { m.append(static_cast<const char*>(p), n); };
    const uint32_t seq = 7, sec = 1600000000, nsec = 5000, len = 5, count = 2;
    const uint64_t timebase = 1600000000000005000ull;
    put(&seq, 4), put(&sec, 4), put(&nsec, 4), put(&len, 4), m += "livox";
    put(&timebase, 8), put(&count, 4), m += std::string(4, '\0'), put(&count, 4);
    for (uint32_t k = 0; k < count; ++k) {
      const uint32_t offset = 1000 * k;
      const float xyz[3] = {1.0f + k, 2.0f, 3.0f};
      put(&offset, 4), put(xyz, 12), m += std::string("\x10\x00\x01", 3);
    }
    WriteSeed(dir, 2, 1, m);
  } else if (name == std::string("chunk_plan")) {
    for (size_t i = 0; i < kChunkPlanFiles.size(); ++i) {
      WriteSeed(dir, i, i, ReadBytes(BaseChunkPlan() + "/" + kChunkPlanFiles[i]));
    }
  } else if (name == std::string("chunk_report")) {
    for (size_t i = 0; i < 3; ++i) WriteSeed(dir, i, i, kChunkReportSeed);
  } else {
    for (size_t i = 0; i < kFolderFiles.size(); ++i) {
      WriteSeed(dir, i, i, ReadBytes(BaseFolderDataset() + "/" + kFolderFiles[i]));
    }
  }
}

}  // namespace lvba::fuzz
