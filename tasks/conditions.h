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

// An oriented box fixed to a body (RLBench's proximity sensor volume): centre and half extents in
// the body's frame ("world" for a fixed volume).
struct Volume {
  std::string body = "world";
  sim::Vec3 centre = sim::Vec3::Zero();
  sim::Vec3 half_extents = sim::Vec3::Constant(0.01);
};

// True when a world point lies in the volume at the simulation's current state.
bool VolumeContains(const sim::Simulation& sim, const Volume& volume, const sim::Vec3& point);

// |q - q_at_reset| > threshold for a hinge (rad) or slide (m) joint.
ConditionPtr JointMoved(const std::string& joint, double threshold);
// The body's origin is inside the volume.
ConditionPtr Detected(const std::string& body, const Volume& volume, bool negated = false);
// At least n of the bodies' origins are inside the volume.
ConditionPtr DetectedSeveral(const std::vector<std::string>& bodies, const Volume& volume, int n);
ConditionPtr NothingGrasped();
ConditionPtr Grasped(const std::string& body);
// All of them; with order_matters, each must become true after the previous one did (and the
// earlier ones are then considered met for good, as in RLBench).
ConditionPtr AllOf(std::vector<ConditionPtr> conditions, bool order_matters = false);
ConditionPtr AnyOf(std::vector<ConditionPtr> conditions);

}  // namespace mjbench::tasks
