// ParallelFor carries a body's exception out of the parallel region (an escaping one would call
// std::terminate) and reports the lowest failing index's, whatever the threads and timing.

#include <gtest/gtest.h>

#include <omp.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include "util/parallel_for.h"

namespace lvba {
namespace {

TEST(ParallelFor, RunsEveryIndexOnce) {
  std::vector<std::atomic<int>> seen(1000);
  ParallelFor(1000, [&](long i) { ++seen[i]; }, 7);
  for (const auto& s : seen) EXPECT_EQ(s.load(), 1);
}

TEST(ParallelFor, RethrowsTheLowestFailingIndexAfterRunningEveryIndexBelowIt) {
  omp_set_num_threads(2);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<std::atomic<int>> ran(400);
    try {
      // Indices 390 and 123 fail; 390 is usually reached first by the second thread.
      ParallelFor(400, [&](long i) {
        ++ran[i];
        if (i == 123 || i == 390) throw std::runtime_error("index " + std::to_string(i));
      });
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "index 123");
    }
    for (long i = 0; i <= 123; ++i) EXPECT_EQ(ran[i].load(), 1) << i;
  }
}

TEST(ParallelFor, StaticScheduleGivesEachThreadItsOwnIndices) {
  omp_set_num_threads(2);
  std::vector<int> first(400, -1), second(400, -1);
  ParallelForStatic(400, [&](long i, int t) { first[i] = t; });
  ParallelForStatic(400, [&](long i, int t) { second[i] = t; });
  EXPECT_EQ(first, second);
  EXPECT_THROW(ParallelForStatic(10, [](long i, int) {
                 if (i == 3) throw std::invalid_argument("three");
               }),
               std::invalid_argument);
}

}  // namespace
}  // namespace lvba
