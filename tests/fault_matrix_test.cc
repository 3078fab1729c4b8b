// Every input kind of every format, broken the ways a user's disk and tools break files, tried
// through the lvba binary as a user would run it. Each case asserts what the product promises for
// bad input: an exit code of 1, 2 or 3 (never a signal), an error line that names the broken file,
// the earlier output in OUT exactly as it was, and no temporary or lock file left anywhere. A fault
// that leaves a file valid (a text file cut at a line end, random bytes in a float array, NaN
// points in a scan: drivers write those for "no return") may instead succeed, but then completely
// (a committed output) and, for non-finite points, with the warning that counts them.
//
// The cases run in the order of kFaults for each kind; a count of all of them is printed at the
// end of each kind (BENCHMARKS.md sums them). bench/fault_matrix.sh runs the long matrix: the same
// with every file also cut at many more lengths (LVBA_FAULT_MATRIX_CUTS).

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <random>
#include <vector>

#include "support/data_dir.h"
#include "support/folder_snapshot.h"
#include "support/read_file.h"
#include "support/run_command.h"
#include "support/temp_dir.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;
const std::string kLvba = LVBA_BINARY;

enum class Fault {
  kMissing,
  kEmpty,
  kTruncatedTo1,
  kTruncatedTo1001,
  kTruncatedToHalf,
  kLastByteCut,
  kRandomBytes,
  kNan,
  kInf,
  kDirectory,
  kUnreadable,
  kSymlinkLoop,
  kCutAt,  // the long matrix only: cut at a fraction of the file (LVBA_FAULT_MATRIX_CUTS)
};

const Fault kFaults[] = {Fault::kMissing,        Fault::kEmpty,     Fault::kTruncatedTo1, Fault::kTruncatedTo1001,
                         Fault::kTruncatedToHalf, Fault::kLastByteCut, Fault::kRandomBytes, Fault::kNan,
                         Fault::kInf,            Fault::kDirectory, Fault::kUnreadable,   Fault::kSymlinkLoop};

const char* FaultName(Fault f) {
  switch (f) {
    case Fault::kMissing: return "missing";
    case Fault::kEmpty: return "empty";
    case Fault::kTruncatedTo1: return "truncated to 1 byte";
    case Fault::kTruncatedTo1001: return "truncated to 1001 bytes";
    case Fault::kTruncatedToHalf: return "truncated to half";
    case Fault::kLastByteCut: return "last byte cut";
    case Fault::kRandomBytes: return "random bytes";
    case Fault::kNan: return "NaN value";
    case Fault::kInf: return "Inf value";
    case Fault::kDirectory: return "a directory in its place";
    case Fault::kUnreadable: return "unreadable (mode 000)";
    case Fault::kSymlinkLoop: return "a symlink loop";
    case Fault::kCutAt: return "cut within";
  }
  return "?";
}

// The long matrix (bench/fault_matrix.sh) cuts every file at this many more lengths, evenly spaced.
int ExtraCuts() {
  const char* e = std::getenv("LVBA_FAULT_MATRIX_CUTS");
  return e == nullptr ? 0 : std::max(0, std::atoi(e));
}

// How a file holds numbers, for the NaN / Inf faults.
enum class Layout {
  kText,      // the first number after the header / comments is replaced by "nan" or "inf"
  kFloat32,   // a float32 array from `offset`: the first element
  kNone,      // no numbers to poison (images, bags, SQLite): the NaN / Inf faults are skipped
};

struct InputKind {
  std::string name;
  std::string file;     // the broken file, relative to the case folder
  std::string command;  // lvba arguments; "{D}" is the case folder; " --out {D}/out" is added
  std::string command_name;  // the output marker's command (the earlier OUT is one of its outputs)
  Layout layout = Layout::kText;
  size_t float_offset = 0;  // kFloat32: where the array starts (after a header)
  bool optional = false;     // a missing file is allowed (the run then does without it)
  bool tolerates_nan = false;  // non-finite values are dropped with a warning
  std::string missing_names;  // what the error for a missing file names, when not the file (a listed folder)
  bool empty_is_valid = false;  // an empty file means "all defaults" (a config) or "no frame" (a scan)
  std::string poison_after;     // kText: the NaN goes after this (a key the reader uses)
};

// Everything the kinds read, made once: a simulated recording (and its scans as .pcd and .ply), a
// run's COLMAP model and database, a config, a chunk plan, a bag and a KITTI drive of four frames.
class FaultMatrix : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fixture_ = new testing::TempDir();
    const std::string f = fixture_->path();
    Check(kLvba + " simulate --out " + f + "/sim --frames 4 --width 160 --height 120 --seed 3");
    // The same recording with .pcd and with .ply scans (written from the .bin ones).
    for (const char* ext : {"pcd", "ply"}) {
      const std::string dir = f + "/sim_" + ext;
      fs::copy(f + "/sim", dir, fs::copy_options::recursive);
      for (const auto& e : fs::directory_iterator(dir + "/lidar/scans")) {
        const std::string bin = e.path().string();
        const std::string out = fs::path(bin).replace_extension(ext).string();
        WriteAsText(bin, out, ext);
        fs::remove(bin);
      }
    }
    Check(kLvba + " run --dataset " + f + "/sim --no-keyframes --no-eval --no-trainer-outputs --quiet --threads 1 --out " +
          f + "/run");
    fs::create_directories(f + "/model_bin"), fs::create_directories(f + "/model_txt");
    for (const char* name : {"cameras", "images", "points3D"}) {
      fs::copy_file(f + "/run/sparse/0/" + name + ".bin", f + "/model_bin/" + name + ".bin");
      fs::copy_file(f + "/run/sparse/0/" + name + ".txt", f + "/model_txt/" + name + ".txt");
    }
    fs::create_directories(f + "/db");
    fs::copy_file(f + "/run/database.db", f + "/db/database.db");
    fs::create_directories(f + "/cfg");
    Check(kLvba + " default-config > " + f + "/cfg/config.yaml");
    Check(kLvba + " run --dataset " + f + "/sim --no-keyframes --no-eval --no-trainer-outputs --quiet --threads 1 " +
          "--chunk 3 --overlap 2 --jobs 1 --out " + f + "/chunked");
    fs::create_directories(f + "/bag");
    Check(std::string(LVBA_WRITE_TEST_BAG) + " --dataset " + f + "/sim --out " + f + "/bag/rec.bag");
    MakeKittiDrive(f + "/kitti");
  }
  static void TearDownTestSuite() {
    delete fixture_;
    fixture_ = nullptr;
  }

  static void Check(const std::string& command) {
    const testing::CommandResult r = testing::RunCommand(command);
    ASSERT_EQ(r.exit_code, 0) << command << "\n" << r.output;
  }

  // A scan as binary little-endian .pcd or .ply with x y z intensity (the readers' own tests cover
  // the other encodings).
  static void WriteAsText(const std::string& bin, const std::string& out, const std::string& ext) {
    const std::string data = testing::ReadText(bin);
    const size_t n = data.size() / 16;
    std::ofstream s(out, std::ios::binary);
    if (ext == "pcd") {
      s << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH " << n
        << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA binary\n";
    } else {
      s << "ply\nformat binary_little_endian 1.0\nelement vertex " << n
        << "\nproperty float x\nproperty float y\nproperty float z\nproperty float intensity\nend_header\n";
    }
    s.write(data.data(), static_cast<std::streamsize>(n * 16));
  }

  // KITTI raw frames 0-3 of the shared drive: the text files copied (and cut to four frames), the
  // images and scans linked. Left empty without the drive (the KITTI kinds then skip).
  static void MakeKittiDrive(const std::string& root) {
    const fs::path source = testing::KittiRawDrive();
    if (!fs::is_directory(source)) return;
    const fs::path day = fs::path(root) / source.parent_path().filename();
    const fs::path drive = day / source.filename();
    for (const char* calib : {"calib_cam_to_cam.txt", "calib_velo_to_cam.txt", "calib_imu_to_velo.txt"}) {
      fs::create_directories(day);
      fs::copy_file(source.parent_path() / calib, day / calib);
    }
    const std::map<std::string, std::string> folders = {
        {"image_02", ".png"}, {"velodyne_points", ".bin"}, {"oxts", ".txt"}};
    for (const auto& [folder, ext] : folders) {
      fs::create_directories(drive / folder / "data");
      for (const auto& e : fs::directory_iterator(source / folder)) {
        if (e.path().extension() != ".txt") continue;
        std::ifstream in(e.path());
        std::ofstream out(drive / folder / e.path().filename());
        std::string line;
        for (int k = 0; k < 4 && std::getline(in, line); ++k) out << line << "\n";
      }
      if (folder == "oxts") fs::copy_file(source / folder / "dataformat.txt", drive / folder / "dataformat.txt",
                                          fs::copy_options::overwrite_existing);
      for (int k = 0; k < 4; ++k) {
        char name[32];
        std::snprintf(name, sizeof(name), "%010d%s", k, ext.c_str());
        const fs::path from = source / folder / "data" / name;
        if (folder == "oxts") {
          fs::copy_file(from, drive / folder / "data" / name);
        } else {
          fs::create_symlink(from, drive / folder / "data" / name);
        }
      }
    }
  }

  static std::vector<InputKind> Kinds() {
    const std::string sim = " --dataset {D}/sim --no-keyframes --no-eval --no-trainer-outputs --quiet --threads 1";
    const std::string kitti = " --dataset {D}/kitti/2011_09_26/2011_09_26_drive_0009_sync --no-keyframes";
    std::vector<InputKind> k;
    auto add = [&k](InputKind kind) { k.push_back(std::move(kind)); };
    add({"scan_bin", "sim/lidar/scans/000002.bin", "run" + sim, "run", Layout::kFloat32, 0, false, true, "lidar/scans", true});
    add({"scan_pcd", "sim_pcd/lidar/scans/000002.pcd", "run" + Replace(sim, "{D}/sim", "{D}/sim_pcd"), "run",
         Layout::kFloat32, 0, false, true, "lidar/scans", true});
    add({"scan_ply", "sim_ply/lidar/scans/000002.ply", "run" + Replace(sim, "{D}/sim", "{D}/sim_ply"), "run",
         Layout::kFloat32, 0, false, true, "lidar/scans", true});
    add({"image", "sim/camera/images/000002.png", "run" + sim, "run", Layout::kNone});
    add({"lidar_poses_tum", "sim/lidar/poses.txt", "run" + sim, "run"});
    add({"image_list", "sim/camera/images.txt", "run" + sim, "run"});
    add({"camera_poses_tum", "sim/camera/poses.txt", "run" + sim, "run", Layout::kText, 0, true});
    add({"rig_yaml", "sim/rig.yaml", "run" + sim, "run"});
    add({"config_yaml", "cfg/config.yaml", "run" + sim + " --config {D}/cfg/config.yaml", "run", Layout::kText, 0, false,
         false, "", true});
    add({"kitti_calib_cam_to_cam", "kitti/2011_09_26/calib_cam_to_cam.txt", "lidar-ba" + kitti, "lidar-ba",
         Layout::kText, 0, false, false, "", false, "P_rect_02:"});
    add({"kitti_calib_velo_to_cam", "kitti/2011_09_26/calib_velo_to_cam.txt", "lidar-ba" + kitti, "lidar-ba"});
    add({"kitti_calib_imu_to_velo", "kitti/2011_09_26/calib_imu_to_velo.txt", "lidar-ba" + kitti, "lidar-ba"});
    add({"kitti_oxts", "kitti/2011_09_26/2011_09_26_drive_0009_sync/oxts/data/0000000002.txt", "lidar-ba" + kitti,
         "lidar-ba", Layout::kText, 0, false, false, "oxts/data"});
    add({"kitti_timestamps", "kitti/2011_09_26/2011_09_26_drive_0009_sync/velodyne_points/timestamps.txt",
         "lidar-ba" + kitti, "lidar-ba"});
    add({"ros_bag", "bag/rec.bag", "run --dataset {D}/bag/rec.bag --no-keyframes --no-eval --no-trainer-outputs --quiet "
                                   "--threads 1 --rig {D}/bag/rec.bag.rig.yaml --bag-cache {D}/bag_cache", "run", Layout::kNone});
    for (const char* name : {"cameras", "images", "points3D"}) {
      const std::string n = name;
      add({"colmap_" + n + "_bin", "model_bin/" + n + ".bin", "convert-model --input {D}/model_bin --output-type BIN", "convert-model",
           Layout::kNone});
      add({"colmap_" + n + "_txt", "model_txt/" + n + ".txt", "convert-model --input {D}/model_txt --output-type BIN", "convert-model"});
    }
    add({"colmap_database", "db/database.db", "model-from-poses --dataset {D}/sim --no-keyframes --database {D}/db/database.db",
         "model-from-poses", Layout::kNone});
    add({"chunk_plan", "chunked/chunks/plan.json",
         "merge-chunks --plan {D}/chunked/chunks --quiet", "merge-chunks"});
    return k;
  }

  static std::string Replace(std::string s, const std::string& from, const std::string& to) {
    for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
    return s;
  }

  static int TryKind(const InputKind& kind);

  static testing::TempDir* fixture_;
};

testing::TempDir* FaultMatrix::fixture_ = nullptr;

// Where the data of a scan file starts: after its header (a .bin has none).
size_t DataOffset(const std::string& bytes, const std::string& file) {
  const std::string ext = fs::path(file).extension().string();
  const std::string marker = ext == ".pcd" ? "DATA binary\n" : ext == ".ply" ? "end_header\n" : "";
  if (marker.empty()) return 0;
  const size_t p = bytes.find(marker);
  return p == std::string::npos ? 0 : p + marker.size();
}

// Replaces a number of a text file outside comments: a whole token (between white space, the
// punctuation of YAML flow lists and the colon of "key: value" lines) that parses as a number. The first one on
// the first line holding three or more (a pose, a matrix, a list of parameters: what a reader
// surely uses; a date in a header line is not), else the first one at all; with `after`, only
// those after its first occurrence.
bool PoisonText(std::string* text, const char* value, const std::string& after) {
  const size_t from = after.empty() ? 0 : text->find(after);
  // A colon ends a token only as YAML's and KITTI's "key: value" separator, not inside "11:37:16".
  auto is_boundary_at = [text](size_t i) {
    const char c = (*text)[i];
    if (c == ':') return i + 1 == text->size() || std::isspace(static_cast<unsigned char>((*text)[i + 1]));
    return std::isspace(static_cast<unsigned char>(c)) || std::strchr("[]{},", c) != nullptr;
  };
  struct Number {
    size_t line, begin, end;
  };
  std::vector<Number> numbers;
  size_t line = 0;
  bool comment = false;
  for (size_t i = 0; i < text->size();) {
    const char c = (*text)[i];
    if (c == '\n') {
      comment = false, ++line, ++i;
    } else if (c == '#') {
      comment = true, ++i;
    } else if (comment || is_boundary_at(i)) {
      ++i;
    } else {
      size_t end = i;
      while (end < text->size() && !is_boundary_at(end) && (*text)[end] != '#') ++end;
      const std::string token = text->substr(i, end - i);
      char* stop = nullptr;
      std::strtod(token.c_str(), &stop);
      if (stop == token.c_str() + token.size() && std::isdigit(static_cast<unsigned char>(token.back())) && (after.empty() || i > from)) {
        numbers.push_back({line, i, end});
      }
      i = end;
    }
  }
  if (numbers.empty()) return false;
  const Number* chosen = &numbers.front();
  for (size_t k = 0; k + 2 < numbers.size(); ++k) {
    if (numbers[k].line == numbers[k + 2].line) {
      chosen = &numbers[k];
      break;
    }
  }
  text->replace(chosen->begin, chosen->end - chosen->begin, value);
  return true;
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Applies `fault` to `path` (a hard link into the fixture: it is replaced, never written through).
// Returns false when the fault does not apply to this kind (no numbers to poison).
bool Break(const std::string& path, const std::string& bytes, Fault fault, const InputKind& kind, double cut_fraction) {
  fs::remove(path);
  switch (fault) {
    case Fault::kMissing:
      return true;
    case Fault::kEmpty:
      WriteBytes(path, "");
      return true;
    case Fault::kTruncatedTo1:
      WriteBytes(path, bytes.substr(0, 1));
      return true;
    case Fault::kTruncatedTo1001:
      WriteBytes(path, bytes.substr(0, std::min<size_t>(1001, bytes.size() - 1)));
      return true;
    case Fault::kTruncatedToHalf:
      WriteBytes(path, bytes.substr(0, bytes.size() / 2 + 1));  // +1: off a 16-byte point boundary
      return true;
    case Fault::kLastByteCut:
      WriteBytes(path, bytes.substr(0, bytes.size() - 1));
      return true;
    case Fault::kCutAt:
      WriteBytes(path, bytes.substr(0, static_cast<size_t>(cut_fraction * bytes.size()) + 1));
      return true;
    case Fault::kRandomBytes: {
      std::mt19937 rng(7);
      std::string noise(bytes.size(), '\0');
      for (char& c : noise) c = static_cast<char>(rng() & 0xff);
      WriteBytes(path, noise);
      return true;
    }
    case Fault::kNan:
    case Fault::kInf: {
      std::string poisoned = bytes;
      if (kind.layout == Layout::kNone) {
        WriteBytes(path, bytes);
        return false;
      }
      if (kind.layout == Layout::kFloat32) {
        const float v = fault == Fault::kNan ? std::nanf("") : INFINITY;
        std::memcpy(&poisoned[DataOffset(bytes, path)], &v, sizeof(v));
      } else if (!PoisonText(&poisoned, fault == Fault::kNan ? "nan" : "inf", kind.poison_after)) {
        WriteBytes(path, bytes);
        return false;
      }
      WriteBytes(path, poisoned);
      return true;
    }
    case Fault::kDirectory:
      fs::create_directory(path);
      return true;
    case Fault::kUnreadable:
      WriteBytes(path, bytes);
      ::chmod(path.c_str(), 0);
      return true;
    case Fault::kSymlinkLoop:
      fs::create_symlink(fs::path(path).filename().string() + ".loop", path);
      fs::create_symlink(fs::path(path).filename(), path + ".loop");
      return true;
  }
  return false;
}


// Runs as root without the capabilities that read any file: mode 000 then means unreadable, as for
// a user. Empty when setpriv cannot drop them here.
std::string WithoutFileCapabilities() {
  static const std::string prefix = [] {
    const std::string p = "setpriv --bounding-set -dac_override,-dac_read_search -- ";
    return testing::RunCommand(p + "true").exit_code == 0 ? p : std::string();
  }();
  return prefix;
}

// One test, not one per kind: each test process would make the fixture again.
TEST_F(FaultMatrix, EveryFaultOfEveryInputIsACleanErrorOrACompleteRun) {
  int all = 0;
  for (const InputKind& kind : Kinds()) all += TryKind(kind);
  std::printf("fault matrix: %d cases in all\n", all);
}

int FaultMatrix::TryKind(const InputKind& kind) {
  SCOPED_TRACE(kind.name);
  const std::string source = fixture_->path() + "/" + kind.file;
  if (!fs::exists(source)) {
    std::printf("fault matrix %s: skipped, %s is missing (no KITTI drive: set LVBA_DATA_DIR)\n", kind.name.c_str(),
                source.c_str());
    return 0;
  }

  int tried = 0, failed_cleanly = 0, completed = 0;
  std::string passed_faults;
  std::map<int, int> codes;
  const size_t fixed = std::size(kFaults), cuts = static_cast<size_t>(ExtraCuts());
  for (size_t c = 0; c < fixed + cuts; ++c) {
    const Fault fault = c < fixed ? kFaults[c] : Fault::kCutAt;
    const double cut_fraction = c < fixed ? 0.0 : double(c - fixed + 1) / double(cuts + 1);
    SCOPED_TRACE(kind.name + ": " + FaultName(fault) + (c < fixed ? "" : " " + std::to_string(cut_fraction)));
    if (fault == Fault::kUnreadable && WithoutFileCapabilities().empty()) continue;
    testing::TempDir dir;
    const std::string top = fs::path(kind.file).begin()->string();
    fs::copy(fixture_->path() + "/" + top, dir / top, fs::copy_options::recursive | fs::copy_options::create_hard_links |
                                                          fs::copy_options::copy_symlinks);
    if (kind.command.find("{D}/sim ") != std::string::npos && top != "sim") {
      fs::copy(fixture_->path() + "/sim", dir / "sim", fs::copy_options::recursive | fs::copy_options::create_hard_links);
    }
    const std::string broken = dir / kind.file;
    const std::string original = testing::ReadText(broken);
    const char first_byte = original.empty() ? '\0' : original[0];
    if (!Break(broken, original, fault, kind, cut_fraction)) continue;
    // The earlier output of this command, which no failed run may touch.
    const std::string out = dir / "out";
    fs::create_directories(out);
    WriteBytes(out + "/.lvba-output.json",
               "{\"format\":\"lvba-output\",\"version\":1,\"command\":\"" + kind.command_name + "\"}\n");
    WriteBytes(out + "/earlier.txt", "an earlier good output\n");
    const auto before = testing::FolderSnapshot(out);

    const std::string prefix = fault == Fault::kUnreadable ? WithoutFileCapabilities() : "";
    const std::string out_flag = kind.command_name == "convert-model" ? " --output " : " --out ";
    const std::string command = prefix + kLvba + " " + Replace(kind.command, "{D}", dir.path()) + out_flag + out;
    const testing::CommandResult r = testing::RunCommand("( " + command + " 2> " + dir / "stderr.txt > /dev/null )");
    const std::string err = testing::ReadText(dir / "stderr.txt");
    ++tried, ++codes[r.exit_code];
    const std::string name = fault == Fault::kMissing && !kind.missing_names.empty() ? kind.missing_names
                                                                                     : fs::path(kind.file).filename().string();
    const bool may_pass = fault == Fault::kTruncatedTo1001 || fault == Fault::kTruncatedToHalf || fault == Fault::kCutAt ||
                          fault == Fault::kLastByteCut || fault == Fault::kRandomBytes ||
                          (kind.optional && fault == Fault::kMissing) ||
                          (kind.empty_is_valid && fault == Fault::kEmpty) ||
                          (fault == Fault::kTruncatedTo1 && first_byte == '#') ||  // a file of one comment
                          (kind.tolerates_nan && (fault == Fault::kNan || fault == Fault::kInf));
    if (r.exit_code == 0) {
      ++completed;
      passed_faults += std::string(passed_faults.empty() ? "" : ", ") + FaultName(fault);
      EXPECT_TRUE(may_pass) << "a run with this fault succeeded: " << err;
      EXPECT_TRUE(fs::exists(out + "/report.json") || fs::exists(out + "/cameras.bin")) << "no complete output";
      if (kind.tolerates_nan && fault == Fault::kEmpty) {
        EXPECT_NE(testing::ReadText(out + "/report.json").find("empty scan"), std::string::npos)
            << "no warning of the skipped frame";
      }
      if (kind.tolerates_nan && (fault == Fault::kNan || fault == Fault::kInf)) {
        // --quiet keeps warnings out of stderr; the report has them.
        EXPECT_NE(testing::ReadText(out + "/report.json").find("non-finite"), std::string::npos)
            << "no warning of the dropped points";
      }
    } else {
      ++failed_cleanly;
      EXPECT_TRUE(r.exit_code >= 1 && r.exit_code <= 3) << "exit code " << r.exit_code << ": " << err;
      EXPECT_NE(err.find(name), std::string::npos) << "the error does not name " << name << ": " << err;
      EXPECT_EQ(err.find("internal error"), std::string::npos) << err;
      EXPECT_TRUE(testing::FolderSnapshot(out) == before) << "the earlier output changed";
    }
    for (const std::string& left : testing::TemporariesBelow(dir.path())) ADD_FAILURE() << "left behind: " << left;
    ::chmod(broken.c_str(), 0644);
  }
  std::string seen;
  for (const auto& [code, count] : codes) seen += " exit " + std::to_string(code) + ": " + std::to_string(count) + ";";
  std::printf("fault matrix %s: %d cases, %d clean errors, %d complete runs (%s);%s\n", kind.name.c_str(), tried,
              failed_cleanly, completed, passed_faults.c_str(), seen.c_str());
  return tried;
}

}  // namespace
}  // namespace lvba
