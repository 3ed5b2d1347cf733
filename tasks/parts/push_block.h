// The block of RLBench's slide-block tasks and the expert's pushes that slide it across the table:
// slide_block_to_target and the PerAct fork's slide_block_to_color_target have the same block at
// the same place in their scene files and push it the same way (closed fingers lowered behind
// it, then a straight push through its centre).
#pragma once

#include <string>
#include <vector>

#include "planner/action.h"
#include "sim/mjcf.h"
#include "tasks/task.h"

namespace mjbench::tasks::parts {

// A 5.63 cm cube of 0.356 kg, standing at (0.025, -0.025) in the task base's frame.
inline constexpr double kPushBlockHalfSize = 0.05625 / 2;
inline constexpr double kPushBlockMass = 0.356;
inline constexpr double kPushBlockX = 0.025, kPushBlockY = -0.025;  // in the task base's frame
// The side of RLBench's flat target squares.
inline constexpr double kTargetSquareHalf = 0.05;

// The block, a free body named "block" (its geom "block_geom"), for builder.AddBody; its
// contacts have a friction of 0.7 (push_block.cc says why).
sim::Body PushBlockBody(const sim::Rgba& rgba);
// A flat square marker (no contact, no mass) named `name` lying on the table at `at` (base frame):
// a child of the task base.
sim::Body TargetSquare(const std::string& name, const sim::Vec3& at, const sim::Rgba& rgba);

// The block's half extents as scaled (COLOSSEUM's size factor).
sim::Vec3 PushBlockHalf(const Episode& e);
// Stands the block at its place; returns where it stands (world).
sim::Vec3 PlacePushBlock(Episode& e);

// One push, in the task base's frame: its direction (an axis) and where along that axis the tool
// point stops.
struct PushStroke {
  sim::Vec3 direction;
  double stop;
};
// The keyframes of the strokes for a block at `block` (world) with half extents `half`: per
// stroke, above its start, its start (`clearance` from the block's face to the fingers) and its
// stop (these two ignoring collisions: the fingers touch the block), with a lift between two
// strokes. Across each stroke the push goes through the block's centre.
std::vector<planner::KeyframeAction> PushKeyframes(const Episode& e, const sim::Vec3& block, const sim::Vec3& half,
                                                   const std::vector<PushStroke>& strokes, double clearance);
// Where along a stroke's direction the tool must stop for the block's centre to end up at
// `centre` (the closed fingers' front face against the block's back face).
double PushStopForBlockCentre(double centre, const sim::Vec3& half);

}  // namespace mjbench::tasks::parts
