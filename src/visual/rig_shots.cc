#include "visual/rig_shots.h"

#include <algorithm>
#include <map>
#include <stdexcept>

namespace lvba {

std::vector<std::vector<size_t>> RigShotGroups(const std::vector<uint32_t>& shots, const std::vector<uint32_t>& cameras) {
  if (shots.size() != cameras.size()) throw std::invalid_argument("RigShotGroups: one shot and one camera per image");
  std::vector<std::vector<size_t>> groups;
  std::map<uint32_t, size_t> group_of_shot;
  for (size_t i = 0; i < shots.size(); ++i) {
    auto [it, added] = group_of_shot.emplace(shots[i], groups.size());
    if (added) groups.emplace_back();
    groups[it->second].push_back(i);
  }
  const uint32_t first = cameras.empty() ? 0 : *std::min_element(cameras.begin(), cameras.end());
  std::vector<std::vector<size_t>> led;
  for (std::vector<size_t>& group : groups) {
    std::stable_sort(group.begin(), group.end(), [&](size_t a, size_t b) { return cameras[a] < cameras[b]; });
    if (cameras[group[0]] == first) {
      led.push_back(std::move(group));
    } else {
      for (size_t i : group) led.push_back({i});
    }
  }
  return led;
}

}  // namespace lvba
