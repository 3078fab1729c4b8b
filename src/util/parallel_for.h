#pragma once
// Parallel loops whose bodies may throw. An exception that leaves an OpenMP region calls
// std::terminate: the process aborts (SIGABRT) with the temporaries of its output left behind and
// no clean message. Every parallel loop whose body can throw (it reads a file, allocates, calls
// code that validates) runs through ParallelFor instead: each index's exception is caught, indices
// above the lowest failure so far are skipped, and after the region the exception of the lowest
// failing index is rethrown. Every index below it still runs, so the error reported for a given
// input is the same whatever the thread count and timing.

#include <atomic>
#include <exception>
#include <limits>
#include <mutex>

namespace lvba {

// The first failure of a parallel loop, by index (not by time).
class LoopFailure {
 public:
  // True when an index below `i` has already failed: `i` cannot change what is reported.
  bool Skip(long i) const { return i > first_.load(std::memory_order_relaxed); }
  void Record(long i, std::exception_ptr error);
  // Rethrows the lowest failing index's exception, if any index failed.
  void RethrowIfAny() const;

 private:
  std::atomic<long> first_{std::numeric_limits<long>::max()};
  std::mutex mutex_;
  std::exception_ptr error_;
};

// The calling thread's number inside a parallel region (0 outside one).
int LoopThread();
// How many threads a parallel region started now has.
int LoopThreads();

// body(i) for i in [0, n), dynamically scheduled in chunks of `chunk` indices.
template <typename Body>
void ParallelFor(long n, const Body& body, int chunk = 1) {
  LoopFailure failure;
#pragma omp parallel for schedule(dynamic, chunk)
  for (long i = 0; i < n; ++i) {
    if (failure.Skip(i)) continue;
    try {
      body(i);
    } catch (...) {
      failure.Record(i, std::current_exception());
    }
  }
  failure.RethrowIfAny();
}

// body(i, thread) for i in [0, n), statically scheduled: each thread gets the same indices on
// every call, so per-thread accumulators (indexed by `thread`, sized LoopThreads()) sum the same
// way for a given thread count.
template <typename Body>
void ParallelForStatic(long n, const Body& body) {
  LoopFailure failure;
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i) {
    if (failure.Skip(i)) continue;
    try {
      body(i, LoopThread());
    } catch (...) {
      failure.Record(i, std::current_exception());
    }
  }
  failure.RethrowIfAny();
}

}  // namespace lvba
