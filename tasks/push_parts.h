// Small geometry and pose helpers shared by the pushing tasks (push_buttons,
// slide_block_to_color_target, reach_and_drag, sweep_to_dustpan_of_size).
#pragma once

#include <string>

#include "sim/mjcf.h"
#include "tasks/task.h"

namespace mjbench::tasks::parts {

// Friction of every free object of these tasks (sliding, torsional, rolling).
inline const sim::Vec3 kFriction(1.0, 0.005, 0.0001);
// Free objects are placed this far above what they rest on: a box exactly touching the table can
// get a deep contact in MuJoCo 2.2's box-box test, which launches it (tasks/README.md).
constexpr double kDrop = 0.0005;

// A box geom with half extents `half`; the default contact class (touches objects and the robot).
sim::Geom Box(const std::string& name, const sim::Vec3& half, const sim::Vec3& pos, const sim::Rgba& rgba);
// A z-aligned cylinder (radius, half length) unless `quat` turns it.
sim::Geom Cylinder(const std::string& name, double radius, double half_length, const sim::Vec3& pos,
                   const sim::Rgba& rgba, const sim::Quat& quat = sim::Quat::Identity());
// A geom that is only seen: no contact with anything, no mass.
sim::Geom Visual(sim::Geom geom);

// Rotation by `yaw` about the world z axis.
sim::Quat Yaw(double yaw);
// Angle wrapped into [-pi, pi).
double WrapAngle(double a);
// The yaw of a symmetric top-down grasp, yaw or yaw + pi, whichever lies in [-pi/2, pi/2).
double SymmetricYaw(double yaw);

// Throws PlacementError unless a tool target lies where the arm works comfortably from above:
// horizontally between `min_radius` and `max_radius` from the robot's base. Closer in, IK from
// above fails or folds the hand onto the base.
void RequireReach(const Episode& e, const sim::Vec3& p, double min_radius = 0.3, double max_radius = 0.8);

// Rough joint-7 angle of the Panda holding a top-down tool of this yaw at p (fitted to IK
// solutions over the workspace); to pick between tool yaws that are equivalent for a task. Its
// range is about +-2.9 rad.
double WristEstimate(const Episode& e, const sim::Vec3& p, double yaw);

}  // namespace mjbench::tasks::parts
