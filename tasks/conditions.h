// Success conditions as small composable pieces, mirroring RLBench's (rlbench/backend/conditions.py):
// JointCondition, DetectedCondition, DetectedSeveralCondition, NothingGrasped, GraspedCondition,
// ConditionSet (optionally ordered) and OrConditions.
//
// A condition is Reset() when the episode starts (joint baselines, ordered progress) and then
// queried with Met() at every control tick.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/mjcf.h"
#include "sim/simulation.h"

namespace mjbench::tasks {

class Condition {
 public:
  virtual ~Condition() = default;
  virtual void Reset(const sim::Simulation& sim) { (void)sim; }
  virtual bool Met(const sim::Simulation& sim) = 0;
  virtual std::string Describe() const = 0;
};
using ConditionPtr = std::shared_ptr<Condition>;

// RLBench's proximity-sensor volume, fixed to a body ("world" for a fixed volume): an oriented box
// or a cylinder, with its centre, orientation and half extents in the body's frame. A cylinder's
// axis is the volume's z; its radius is half_extents.x() and its half height half_extents.z().
struct Volume {
  enum class Shape { kBox, kCylinder };
  std::string body = "world";
  sim::Vec3 centre = sim::Vec3::Zero();
  sim::Vec3 half_extents = sim::Vec3::Constant(0.01);
  sim::Quat orientation = sim::Quat::Identity();
  Shape shape = Shape::kBox;
};
Volume Cylinder(const std::string& body, const sim::Vec3& centre, double radius, double half_height,
                const sim::Quat& orientation = sim::Quat::Identity());

// |q - q_at_reset| > threshold for a hinge (rad) or slide (m) joint.
ConditionPtr JointMoved(const std::string& joint, double threshold);
// RLBench's DetectedCondition: some part of the body's collision geometry (its own geoms and those
// of the bodies fixed to it) is inside the volume (overlapping it by any amount). A body without
// collision geoms (a frame, such as the tool point) counts by its origin.
ConditionPtr Detected(const std::string& body, const Volume& volume, bool negated = false);
// At least n of the bodies are detected in the volume, each as Detected() says.
ConditionPtr DetectedSeveral(const std::vector<std::string>& bodies, const Volume& volume, int n);
ConditionPtr NothingGrasped();
ConditionPtr Grasped(const std::string& body);
// All of them; with order_matters, each must become true after the previous one did (and the
// earlier ones are then considered met for good, as in RLBench).
ConditionPtr AllOf(std::vector<ConditionPtr> conditions, bool order_matters = false);
ConditionPtr AnyOf(std::vector<ConditionPtr> conditions);

}  // namespace mjbench::tasks
