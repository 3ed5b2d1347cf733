// RLBench's keyframe action (MoveArmThenGripper(EndEffectorPoseViaPlanning, Discrete), in
// rlbench/action_modes/ of RLBench's repository) on a Simulation: validate -> IK -> plan ->
// execute with the servos -> gripper.
//
//   planner::ActionExecutor executor(scene);
//   planner::ActionResult r = executor.Execute(sim, planner::KeyframeAction::FromVector(v));
//   if (!r.ok()) ... r.status, r.message ...
//
// An action that fails before execution (invalid, IK, planning) leaves the world untouched: no
// step is taken and no state is written. The same state, action and options.seed give the same
// motion, bit for bit.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planner/collision.h"
#include "planner/ik.h"
#include "planner/motion.h"
#include "planner/trajectory.h"
#include "sim/gripper.h"
#include "sim/simulation.h"

namespace mjbench::planner {

// RLBench's InvalidActionError: the message names the value and what was expected.
class InvalidActionError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct KeyframeAction {
  static constexpr int kVectorSize = 9;
  // Largest |norm - 1| of a quaternion accepted (and normalised).
  static constexpr double kQuaternionTolerance = 1e-3;

  sim::Vec3 position = sim::Vec3::Zero();
  sim::Quat orientation = sim::Quat::Identity();  // tool orientation (Simulation::ToolPose frame)
  bool gripper_open = true;
  bool ignore_collisions = false;

  // RLBench's 9 values [x, y, z, qx, qy, qz, qw, open (> 0.5), ignore_collisions (> 0.5)].
  // Throws InvalidActionError on a wrong size, a non-finite value or a non-unit quaternion.
  static KeyframeAction FromVector(std::span<const double> v);
  // The same form, quaternion with w >= 0.
  std::array<double, kVectorSize> ToVector() const;
};

// Empty when the action is valid; otherwise the reason (non-finite position or orientation,
// non-unit quaternion, target outside the bounds).
std::string ValidateAction(const KeyframeAction& action, const sim::Bounds& bounds);

// Outcome of an action. The first four failures happen before anything moves.
enum class ActionStatus {
  kOk,
  kInvalidAction,    // malformed or outside the bounds (RLBench's InvalidActionError)
  kIkFailed,         // no IK solution for the tool pose (RLBench's IKError)
  kPlanningFailed,   // IK solutions all collide, or the start collides
  kPlanningTimeout,  // RRTConnect used its iteration budget on every attempt (ConfigurationPathError)
  kUnsettled,        // executed, but the arm had not settled at the end (blocked, pushing); the
                     // gripper was still actuated, as RLBench would
  kSimulationError,  // MuJoCo diverged during execution: the episode is invalid
};
const char* ActionStatusName(ActionStatus status);

struct ActionOptions {
  uint64_t seed = 0;  // IK restarts and planning draw from it (e.g. episode seed + step)
  sim::Bounds bounds = sim::ActionBounds();
  IkOptions ik;
  CollisionOptions collision;
  PlanningOptions planning;
  TrackingOptions tracking;
  sim::GripperOptions gripper;    // its steps_per_tick follows tracking.control_interval_steps
  double max_velocity = 1.0;      // rad/s cap on every joint (PyRep's Panda), with the URDF limits
  double max_acceleration = 4.0;  // rad/s^2 (PyRep's Panda)
  int linear_steps = 50;          // steps of the straight tool path (PyRep)
  // World bodies that are not obstacles for planning (e.g. the object about to be grasped).
  std::vector<int> ignored_bodies;
  bool ignore_start_contacts = true;  // see planner/collision.h
  // RLBench retries a failed collision-aware plan ignoring collisions; off by default here.
  bool retry_ignoring_collisions = false;
};

struct ActionResult {
  ActionStatus status = ActionStatus::kOk;
  std::string message;
  double ik_seconds = 0.0;                                           // wall clock
  double planning_seconds = 0.0;                                     // wall clock
  double sim_seconds = 0.0;                                          // simulated time the action took (arm and gripper)
  double position_error = std::numeric_limits<double>::quiet_NaN();  // reached tool pose vs target (m)
  double orientation_error_deg = std::numeric_limits<double>::quiet_NaN();
  bool stopped_early = false;         // the callback ended the action
  bool straight_path = false;         // executed the linear tool path (or its joint fallback)
  bool collisions_ignored = false;    // asked for, or the retry_ignoring_collisions fallback
  uint64_t collision_checks = 0;      // configurations the planner checked
  std::vector<Eigen::VectorXd> path;  // joint waypoints executed
  bool ok() const { return status == ActionStatus::kOk; }
  // The arm executed it: ok, or unsettled at the end. An episode (and the expert) goes on after it.
  bool ran() const { return status == ActionStatus::kOk || status == ActionStatus::kUnsettled; }
};

// Executes keyframe actions on Simulations of one Scene, reusing its IK solver and collision
// checker between actions. Single-threaded.
class ActionExecutor {
 public:
  explicit ActionExecutor(const sim::Scene& scene, ActionOptions options = {});

  ActionOptions& options() { return options_; }
  const ActionOptions& options() const { return options_; }
  IkSolver& ik() { return ik_; }
  FclCollisionChecker& checker() { return checker_; }

  // The callback runs every options.tracking.control_interval_steps physics steps; returning
  // true ends the action there (the gripper is then not actuated).
  ActionResult Execute(sim::Simulation& sim, const KeyframeAction& action, const sim::StepCallback& callback = {});
  // The 9-value form; a malformed vector comes back as kInvalidAction.
  ActionResult Execute(sim::Simulation& sim, std::span<const double> action, const sim::StepCallback& callback = {});

 private:
  const sim::Scene& scene_;
  ActionOptions options_;
  IkSolver ik_;
  FclCollisionChecker checker_;
  Eigen::VectorXd max_velocity_;
};

// One-off convenience: builds an ActionExecutor for sim's scene and executes one action.
ActionResult ExecuteAction(sim::Simulation& sim, const KeyframeAction& action, const ActionOptions& options = {},
                           const sim::StepCallback& callback = {});

}  // namespace mjbench::planner
