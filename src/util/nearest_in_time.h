#pragma once
// Index of the element nearest in time in a time-sorted, non-empty sequence; ties go to the
// earlier element. `time_of(element)` gives an element's timestamp.

#include <algorithm>
#include <cassert>
#include <vector>

namespace lvba {

template <typename T, typename TimeOf>
size_t NearestInTime(const std::vector<T>& sorted, double t, TimeOf time_of) {
  assert(!sorted.empty());
  auto it = std::lower_bound(sorted.begin(), sorted.end(), t,
                             [&](const T& element, double time) { return time_of(element) < time; });
  if (it == sorted.end()) return sorted.size() - 1;
  const size_t i = static_cast<size_t>(it - sorted.begin());
  if (i == 0) return 0;
  return (t - time_of(sorted[i - 1]) <= time_of(*it) - t) ? i - 1 : i;
}

}  // namespace lvba
