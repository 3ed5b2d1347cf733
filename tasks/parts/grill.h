// The grill of RLBench's meat_off_grill and meat_on_grill (their scene files could not be read:
// this is our grill, built from primitives) and its two meats, the chicken leg and the steak.
// Positions are in the grill's frame: the task base's, origin on the table under the grill's
// centre.
#pragma once

#include <string>

#include "sim/mjcf.h"
#include "tasks/task.h"

namespace mjbench::tasks::parts {

// A firebox on four legs, 0.24 x 0.16 m, with a grate of seven bars on top, 0.136 m high.
inline constexpr double kGrillLegHeight = 0.06;
inline constexpr double kGrillBoxHalfX = 0.12;
inline constexpr double kGrillBoxHalfY = 0.08;
inline constexpr double kGrillBoxHalfZ = 0.035;
inline constexpr double kGrillBoxTop = kGrillLegHeight + 2 * kGrillBoxHalfZ;
inline constexpr double kGrillBarHalfZ = 0.003;
inline constexpr double kGrateTop = kGrillBoxTop + 2 * kGrillBarHalfZ;  // where meat lies on the grill

inline constexpr double kMeatMass = 0.1;
// Tool point above the meat's bottom when grasping it (the fingertips just clear what it lies on).
inline constexpr double kMeatGraspHeight = 0.022;
// The meats, by variation: 0 the chicken, 1 the steak (RLBench's order).
inline constexpr const char* kMeats[] = {"chicken", "steak"};

// The grill, a static body named "grill" (a child of the task base).
sim::Body Grill();
// The meats, free bodies named "chicken" and "steak" with their origins under their middles on
// the surface they rest on: the drumstick lies along its y axis, the steak is long along its x.
sim::Body Chicken();
sim::Body Steak();

// A body's scale (COLOSSEUM's size factors).
double Scale(const Episode& e, const std::string& body);
// A top-down grasp of the meat as it lies: the fingers open across the drumstick's axis (along
// its x) and across the steak's width (its y), turned the way closest to RLBench's home yaw.
sim::Quat MeatGrasp(const Episode& e, const std::string& meat);

}  // namespace mjbench::tasks::parts
