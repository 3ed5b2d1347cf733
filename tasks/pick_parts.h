// Helpers shared by the pick-and-place tasks close_jar, meat_off_grill and stack_blocks: geoms
// composed into objects, and the choice of a top-down grasp that keeps the hand clear.
#pragma once

#include <string>
#include <vector>

#include "sim/mjcf.h"
#include "tasks/task.h"

namespace mjbench::tasks::pick {

// A geom of the default contact class (touches objects and the robot).
sim::Geom Part(const std::string& name, sim::GeomType type, const sim::Vec3& size, const sim::Vec3& pos,
               const sim::Rgba& rgba);
// Only seen: touches nothing.
sim::Geom Visual(sim::Geom geom);
// Only touched: hidden from the cameras (group 3).
sim::Geom Hidden(sim::Geom geom);

// The angle in {angle + k period} closest to `reference`.
double NearestTurn(double angle, double period, double reference);

// A vertical obstacle the hand must miss when it goes down to grasp: a column of `radius` around
// `centre` (x, y) that reaches higher than the hand's underside.
struct Column {
  sim::Vec3 centre;
  double radius;
};

// Of the candidate yaws of a top-down grasp (TopDownGrasp) at `grasp`, the one whose hand stays
// farthest from the columns: the Panda's hand is 0.2 m wide across the opening and sits ~6 cm
// above the tool point, low enough to hit anything taller than that next to a small object.
double ClearestGraspYaw(const sim::Vec3& grasp, const std::vector<double>& yaws, const std::vector<Column>& columns);

}  // namespace mjbench::tasks::pick
