// Where the arm works comfortably, and placing free objects so that MuJoCo 2.2 lets them rest.
#pragma once

#include "sim/mjcf.h"
#include "tasks/task.h"

namespace mjbench::tasks::parts {

// Free objects are placed this far above what they rest on: a box exactly touching the table can
// get a deep contact in MuJoCo 2.2's box-box test, which launches it (tasks/README.md).
inline constexpr double kRestGap = 0.0005;

// Throws PlacementError unless a tool target lies where the arm works comfortably from above:
// horizontally between `min_radius` and `max_radius` from the robot's base. Closer in, IK from
// above fails or folds the hand onto the base.
void RequireReach(const Episode& e, const sim::Vec3& p, double min_radius = 0.3, double max_radius = 0.8);

// Rough joint-7 angle of the Panda holding a top-down tool of this yaw at p (fitted to IK
// solutions over the workspace); to pick between tool yaws that are equivalent for a task. Its
// range is about +-2.9 rad.
double WristEstimate(const Episode& e, const sim::Vec3& p, double yaw);

}  // namespace mjbench::tasks::parts
