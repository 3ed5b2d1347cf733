// slide_block_to_color_target: pushing the block onto a square of another colour does not solve.
#include <cmath>

#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::tasks {
namespace {

TEST(SlideBlockToColorTargetTest, WrongSquareDoesNotSolve) {
  TaskWorld world(MakeTask("slide_block_to_color_target"));
  int checked = 0;
  for (int k = 0; k < 16; ++k) {
    const int variation = k % 4;
    const uint64_t seed = EpisodeSeed("slide_block_to_color_target", Split::kTest, 10 + k);
    world.Reset(variation, seed);
    // The expert of another variation, in this very scene, pushes the block onto another square.
    const int wrong = (variation + 1 + k % 3) % 4;
    Episode other(world.task(), world.sim(), wrong, seed);
    other.set_base(world.episode().base());
    bool ran = true, solved = false;
    for (const auto& key : world.task().Expert(other)) {
      const StepOutcome s = world.Step(key);
      ran &= s.action.ran();  // pushing a block may end unsettled
      solved |= s.success;
      if (!ran) break;
    }
    if (!ran) continue;  // that push is out of reach in this scene (only the asked one is checked at reset)
    EXPECT_FALSE(solved) << "variation " << variation << " pushed to " << wrong;
    EXPECT_FALSE(world.Success());
    // Counted where the block did reach the wrong square (another variation's L-shaped push,
    // planned for its own scene, can miss the block's second side).
    const ConditionPtr there = world.task().Success(other);
    there->Reset(world.sim());
    checked += there->Met(world.sim()) ? 1 : 0;
  }
  EXPECT_GE(checked, 6);
}

}  // namespace
}  // namespace mjbench::tasks
