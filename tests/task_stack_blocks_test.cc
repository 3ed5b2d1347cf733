// stack_blocks: a stack of the distractor colour, or one block short, is not a success.
#include <cmath>

#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

// How many of the blocks stand in a column over the platform's centre.
int OnThePlatform(const Episode& e, const std::string& prefix) {
  const sim::Vec3 platform = e.BodyPose("stack_platform").position;
  int n = 0;
  for (int k = 0; k < 4; ++k) {
    const sim::Vec3 p = e.BodyPose(prefix + std::to_string(k)).position;
    n += std::hypot(p.x() - platform.x(), p.y() - platform.y()) < 0.02 ? 1 : 0;
  }
  return n;
}

TEST(StackBlocksTest, DistractorStackDoesNotSolve) {
  TaskWorld world(MakeTask("stack_blocks"));
  world.Reset(0, EpisodeSeed("stack_blocks", Split::kTest, 3));  // variation 0: two red blocks
  Episode& e = world.episode();
  // The expert's pattern on two distractor blocks: above, grasp, lift, above the stack, let go.
  const sim::Vec3 platform = e.BodyPose("stack_platform").position;
  std::vector<planner::KeyframeAction> keys;
  for (int k = 0; k < 2; ++k) {
    const sim::Pose b = e.BodyPose("distractor_block" + std::to_string(k));
    const sim::Vec3 x = b.orientation * sim::Vec3::UnitX();
    const sim::Quat down = TopDownGrasp(std::remainder(std::atan2(x.y(), x.x()), M_PI / 2));
    // On the 0.05 m platform, 5 cm blocks, let go 4 mm above the one below.
    const sim::Vec3 place(platform.x(), platform.y(), platform.z() + 0.05 + 0.025 + 0.05 * k + 0.004);
    const sim::Vec3 up(0, 0, 0.1);
    keys.push_back(Keyframe(b.position + up, down, true));
    keys.push_back(Keyframe(b.position, down, false, true));
    keys.push_back(Keyframe(b.position + up, down, false, true));
    keys.push_back(Keyframe(place + sim::Vec3(0, 0, 0.06), down, false));
    keys.push_back(Keyframe(place, down, true, true));
  }
  EXPECT_FALSE(RunKeys(world, keys));
  EXPECT_EQ(OnThePlatform(e, "distractor_block"), 2);  // the stack was built, of the wrong colour
}

TEST(StackBlocksTest, OneBlockShortDoesNotSolve) {
  TaskWorld world(MakeTask("stack_blocks"));
  world.Reset(4, EpisodeSeed("stack_blocks", Split::kTest, 6));  // variation 4: three maroon blocks
  std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  ASSERT_EQ(keys.size(), 15u);
  const std::vector<planner::KeyframeAction> last(keys.begin() + 10, keys.end());
  keys.resize(10);
  EXPECT_FALSE(RunKeys(world, keys));
  EXPECT_EQ(OnThePlatform(world.episode(), "target_block"), 2);
  EXPECT_TRUE(RunKeys(world, last));  // the third block finishes it
}

}  // namespace
}  // namespace mjbench::tasks
