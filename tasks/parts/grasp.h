// Choosing a grasp that keeps the hand clear of what stands around the object.
#pragma once

#include <vector>

#include "sim/mjcf.h"

namespace mjbench::tasks::parts {

// A vertical obstacle the hand must miss when it goes down to grasp: a column of `radius` around
// `centre` (x, y) that reaches higher than the hand's underside.
struct Column {
  sim::Vec3 centre;
  double radius;
};

// Of the candidate yaws of a top-down grasp (TopDownGrasp) at `grasp`, the one whose hand stays
// farthest from the columns: the Panda's hand is 0.2 m wide across the opening and sits ~6 cm
// above the tool point (hand.h), low enough to hit anything taller than that next to a small object.
double ClearestGraspYaw(const sim::Vec3& grasp, const std::vector<double>& yaws, const std::vector<Column>& columns);
// How far the hand of a top-down grasp of this yaw at `grasp` stays from the nearest column
// (metres; negative: it would hit one).
double GraspClearance(const sim::Vec3& grasp, double yaw, const std::vector<Column>& columns);

}  // namespace mjbench::tasks::parts
