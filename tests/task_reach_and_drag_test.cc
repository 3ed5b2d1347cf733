// reach_and_drag: dragging the cube onto a distractor square does not solve the task.
#include <cmath>
#include <utility>

#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::tasks {
namespace {

// Swaps two static bodies' model poses (the squares are children of the task base).
void SwapPlaces(TaskWorld& world, const std::string& a, const std::string& b) {
  sim::Scene& scene = world.scene();
  const int ia = scene.BodyId(a), ib = scene.BodyId(b);
  auto pose = [&](int body) {
    const mjtNum* p = scene.model()->body_pos + 3 * body;
    const mjtNum* q = scene.model()->body_quat + 4 * body;
    return std::make_pair(sim::Vec3(p[0], p[1], p[2]), sim::Quat(q[0], q[1], q[2], q[3]));
  };
  const auto [pa, qa] = pose(ia);
  const auto [pb, qb] = pose(ib);
  scene.SetStaticBodyPose(ia, pb, qb);
  scene.SetStaticBodyPose(ib, pa, qa);
  world.sim().Forward();
}

TEST(ReachAndDragTest, DistractorSquareDoesNotSolve) {
  TaskWorld world(MakeTask("reach_and_drag"));
  int checked = 0;
  for (uint64_t k = 0; k < 6 && checked < 3; ++k) {
    const uint64_t seed = EpisodeSeed("reach_and_drag", Split::kTest, 40 + k);
    world.Reset(VariationForSeed(seed, 20), seed);
    // The expert's keyframes as if the first distractor were the target.
    SwapPlaces(world, "target", "distractor0");
    const auto keys = world.task().Expert(world.episode());
    SwapPlaces(world, "target", "distractor0");
    ASSERT_FALSE(world.Success());
    bool ran = true, solved = false;
    for (const auto& key : keys) {
      const StepOutcome s = world.Step(key);
      ran &= s.action.ok();
      solved |= s.success;
      if (!ran) break;
    }
    if (!ran) continue;  // that drag is out of reach in this scene; try another
    ++checked;
    EXPECT_FALSE(solved) << "seed " << seed;
    EXPECT_FALSE(world.Success());
    // The cube did end on the distractor.
    const sim::Vec3 d = world.episode().BodyPose("cube").position - world.episode().BodyPose("distractor0").position;
    EXPECT_LT(std::hypot(d.x(), d.y()), 0.05) << "seed " << seed;
  }
  EXPECT_GE(checked, 2);
}

}  // namespace
}  // namespace mjbench::tasks
