#include "util/parallel_for.h"

#include <omp.h>

namespace lvba {

void LoopFailure::Record(long i, std::exception_ptr error) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (i < first_.load(std::memory_order_relaxed)) {
    first_.store(i, std::memory_order_relaxed);
    error_ = std::move(error);
  }
}

void LoopFailure::RethrowIfAny() const {
  if (error_) std::rethrow_exception(error_);
}

int LoopThread() { return omp_get_thread_num(); }

int LoopThreads() { return omp_get_max_threads(); }

}  // namespace lvba
