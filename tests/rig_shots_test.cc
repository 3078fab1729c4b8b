// A rig's shots as groups of images, the rig's first camera leading whatever the time order.

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "visual/rig_shots.h"

namespace lvba {
namespace {

TEST(RigShotGroups, GroupsEachShotWithItsFirstCameraLeading) {
  // Image ids follow time: in shot 0 camera 2 fired first, in shot 1 camera 1.
  const std::vector<uint32_t> shots = {0, 0, 1, 1, 2};
  const std::vector<uint32_t> cameras = {2, 1, 1, 2, 1};
  const std::vector<std::vector<size_t>> groups = RigShotGroups(shots, cameras);
  ASSERT_EQ(groups.size(), 3u);
  EXPECT_EQ(groups[0], (std::vector<size_t>{1, 0}));
  EXPECT_EQ(groups[1], (std::vector<size_t>{2, 3}));
  EXPECT_EQ(groups[2], (std::vector<size_t>{4}));
  // Shot 1 lost camera 1's image: its images stay single.
  const std::vector<std::vector<size_t>> dropped = RigShotGroups({0, 0, 1, 1, 2}, {2, 1, 2, 3, 1});
  EXPECT_EQ(dropped, (std::vector<std::vector<size_t>>{{1, 0}, {2}, {3}, {4}}));
  // One camera: every image its own shot.
  EXPECT_EQ(RigShotGroups({0, 1, 2}, {1, 1, 1}).size(), 3u);
  EXPECT_THROW(RigShotGroups({0, 1}, {1}), std::invalid_argument);
}

}  // namespace
}  // namespace lvba
