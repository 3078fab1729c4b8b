#pragma once
// Fuzz targets for the readers of untrusted files: COLMAP models (.bin and .txt, with
// our side files), scans (KITTI .bin, PCD, PLY), the folder format (rig.yaml, TUM poses,
// images.txt, exposures), ROS message definitions and the messages they decode (a bag's
// livox CustomMsg), chunk plans (plan.json and its image lists) and chunk runs' report.json. Each takes raw bytes, puts them where a reader expects a file and reads
// it. lvba::Error is the expected answer to bad bytes; anything else (another exception, a crash,
// a sanitizer report) is a bug. The same functions run under libFuzzer (scripts/fuzz.sh) and, on
// the seeds, the regression inputs and deterministic mutations, in the normal test suite.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace lvba::fuzz {

struct Target {
  const char* name;
  // Bytes: first byte selects which file of the target receives the rest. True when the reader
  // accepted the file, false when it threw lvba::Error; any other exception propagates.
  bool (*run)(const uint8_t* data, size_t size);
};

const std::vector<Target>& Targets();
const Target& TargetNamed(const std::string& name);

// A seed corpus for `target` (valid files, one per selector) written into `dir`.
void WriteSeeds(const std::string& target, const std::string& dir);

}  // namespace lvba::fuzz
