// libFuzzer entry point of one target (LVBA_FUZZ_TARGET, set by tests/fuzz/CMakeLists.txt).
// With LVBA_FUZZ_WRITE_SEEDS=DIR in the environment it writes the target's seed corpus and exits.

#include <cstdlib>
#include <string>

#include "fuzz/fuzz_targets.h"

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  if (const char* dir = std::getenv("LVBA_FUZZ_WRITE_SEEDS")) {
    lvba::fuzz::WriteSeeds(LVBA_FUZZ_TARGET, dir);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const lvba::fuzz::Target& target = lvba::fuzz::TargetNamed(LVBA_FUZZ_TARGET);
  target.run(data, size);
  return 0;
}
