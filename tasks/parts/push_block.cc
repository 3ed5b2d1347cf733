#include "tasks/parts/push_block.h"

#include <cmath>

#include "tasks/parts/geometry.h"
#include "tasks/parts/hand.h"
#include "tasks/parts/reach.h"

namespace mjbench::tasks::parts {
namespace {

constexpr double kToolHeight = 0.02;  // tool point above the table while pushing (fingertips 7 mm up)
constexpr double kLift = 0.1;         // above a push's start, and after each push but the last
// The block's contacts have a friction of 0.7 (its geom takes priority). With MuJoCo's default of
// 1 the cube, pushed by the fingers' 5 cm tall faces, tips forward onto its front edge (measured:
// 14 degrees) and is carried rather than slid; at 0.5 it slides on by a centimetre after the push,
// and the second stroke of an L-shaped push misses it. Compiled into the scene, so that COLOSSEUM's
// friction factor, which sets it before the task's set-up, replaces it.
constexpr double kBlockFriction = 0.7;

// From the block's centre to the tool point with the fingers against its face.
double Behind(const sim::Vec3& half) { return half.x() + kClosedFingerHalfDepth; }

}  // namespace

sim::Body PushBlockBody(const sim::Rgba& rgba) {
  sim::Body block;
  block.name = "block";
  block.joints.push_back(sim::FreeJoint("block_joint"));
  sim::Geom box = parts::Box(
      {.name = "block_geom", .half = sim::Vec3::Constant(kPushBlockHalfSize), .rgba = rgba, .mass = kPushBlockMass});
  box.friction.x() = kBlockFriction;
  box.priority = 1;
  block.geoms.push_back(box);
  return block;
}

sim::Body TargetSquare(const std::string& name, const sim::Vec3& at, const sim::Rgba& rgba) {
  sim::Body t;
  t.name = name;
  t.pos = at;
  t.geoms.push_back(parts::VisualOnly(parts::Box({.name = name + "_geom",
                                                  .half = {kTargetSquareHalf, kTargetSquareHalf, 0.0005},
                                                  .pos = {0, 0, 0.0006},
                                                  .rgba = rgba})));
  return t;
}

sim::Vec3 PushBlockHalf(const Episode& e) {
  return e.scene().BodyScale(e.scene().BodyId("block")) * sim::Vec3::Constant(kPushBlockHalfSize);
}

sim::Vec3 PlacePushBlock(Episode& e) {
  const sim::Vec3 half = PushBlockHalf(e);
  const sim::Vec3 at = e.ToWorld(sim::Vec3(kPushBlockX, kPushBlockY, half.z() + kRestGap));
  e.PlaceFree("block", at, e.ToWorld(sim::Quat::Identity()));
  return at;
}

std::vector<planner::KeyframeAction> PushKeyframes(const Episode& e, const sim::Vec3& block, const sim::Vec3& half,
                                                   const std::vector<PushStroke>& strokes, double clearance) {
  const sim::Vec3 to_base = e.base().orientation.conjugate() * (block - e.base().position);
  sim::Vec3 at(to_base.x(), to_base.y(), kToolHeight);  // the block's centre at tool height
  const double behind = Behind(half);
  std::vector<planner::KeyframeAction> out;
  for (size_t i = 0; i < strokes.size(); ++i) {
    const sim::Vec3& d = strokes[i].direction;
    // The fingers' opening direction (tool y) along the push: turned the other way, the closed
    // fingers drove the block sideways by up to 5 cm over a 15 cm push (measured; 1.5 cm so).
    const sim::Vec3 d_world = e.base().orientation * d;
    const sim::Quat down = TopDownGrasp(SymmetricYaw(std::atan2(d_world.y(), d_world.x()) + M_PI / 2));
    const sim::Vec3 start = at - (behind + clearance) * d;
    // The stop along d; across d, the line through the block's centre.
    const sim::Vec3 stop = at + (strokes[i].stop - d.dot(at)) * d;
    const sim::Vec3 lift(0, 0, kLift);
    out.push_back(Keyframe(e.ToWorld(start + lift), down, false));
    out.push_back(Keyframe(e.ToWorld(start), down, false, true));
    out.push_back(Keyframe(e.ToWorld(stop), down, false, true));
    if (i + 1 < strokes.size()) out.push_back(Keyframe(e.ToWorld(stop + lift), down, false, true));
    at = stop + behind * d;  // where the block is left
  }
  return out;
}

double PushStopForBlockCentre(double centre, const sim::Vec3& half) { return centre - Behind(half); }

}  // namespace mjbench::tasks::parts
