// Helpers shared by the per-task wrong-action tests.
#pragma once

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "tasks/task_world.h"

namespace mjbench::tasks {

// Executes the keyframes, then ticks a little (RLBench's 10 steps after a demo); true if the task
// counted as solved at any point. Every action must have run; one that ran but did not settle
// (pushing, a handle threading onto a spoke) goes on, as in an evaluation and in RLBench.
inline bool RunKeys(TaskWorld& world, const std::vector<planner::KeyframeAction>& keys) {
  bool solved = false;
  for (const planner::KeyframeAction& k : keys) {
    const StepOutcome s = world.Step(k);
    EXPECT_TRUE(s.action.ran()) << s.action.message;
    solved = solved || s.success;
  }
  for (int tick = 0; tick < 10; ++tick) {
    world.sim().Step(world.options().action.tracking.control_interval_steps);
    solved = solved || world.Success();
  }
  return solved;
}

inline double Horizontal(const sim::Vec3& a, const sim::Vec3& b) { return std::hypot(a.x() - b.x(), a.y() - b.y()); }

}  // namespace mjbench::tasks
