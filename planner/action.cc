#include "planner/action.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "sim/mujoco_guard.h"
#include "sim/random.h"

namespace mjbench::planner {
namespace {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

// snprintf rather than string concatenation: GCC 12 warns spuriously (-Wrestrict) on "(" + s.
std::string Vec(const sim::Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "(%.6g, %.6g, %.6g)", v.x(), v.y(), v.z());
  return buf;
}

std::string QuatText(const sim::Quat& q) {
  char buf[128];
  std::snprintf(buf, sizeof(buf), "(%.6g, %.6g, %.6g, %.6g)", q.x(), q.y(), q.z(), q.w());
  return buf;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

KeyframeAction KeyframeAction::FromVector(std::span<const double> v) {
  if (v.size() != kVectorSize) {
    throw InvalidActionError("action has " + std::to_string(v.size()) +
                             " values; expected 9: [x, y, z, qx, qy, qz, qw, gripper_open, ignore_collisions]");
  }
  static const char* names[kVectorSize] = {"x", "y", "z", "qx", "qy", "qz", "qw", "gripper_open", "ignore_collisions"};
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw InvalidActionError("action value " + std::string(names[i]) + " is " + Num(v[i]) +
                               "; expected a finite number");
    }
  }
  KeyframeAction a;
  a.position = sim::Vec3(v[0], v[1], v[2]);
  a.orientation = sim::Quat(v[6], v[3], v[4], v[5]);  // Eigen's constructor takes w first
  const double norm = a.orientation.norm();
  if (std::abs(norm - 1.0) > kQuaternionTolerance) {
    throw InvalidActionError("action quaternion " + QuatText(a.orientation) + " has norm " + Num(norm) +
                             "; expected a unit quaternion (|norm - 1| <= " + Num(kQuaternionTolerance) + ")");
  }
  a.orientation.normalize();
  a.gripper_open = v[7] > 0.5;
  a.ignore_collisions = v[8] > 0.5;
  return a;
}

std::array<double, KeyframeAction::kVectorSize> KeyframeAction::ToVector() const {
  // w >= 0 (docs/conventions.md): q and -q are the same rotation.
  const double s = orientation.w() < 0 ? -1.0 : 1.0;
  return {position.x(),
          position.y(),
          position.z(),
          s * orientation.x(),
          s * orientation.y(),
          s * orientation.z(),
          s * orientation.w(),
          gripper_open ? 1.0 : 0.0,
          ignore_collisions ? 1.0 : 0.0};
}

std::string ValidateAction(const KeyframeAction& a, const sim::Bounds& bounds) {
  if (!a.position.allFinite())
    return "target position " + Vec(a.position) + " is not finite; expected three finite numbers";
  if (!a.orientation.coeffs().allFinite()) {
    return "target quaternion " + QuatText(a.orientation) + " is not finite; expected a unit quaternion";
  }
  const double norm = a.orientation.norm();
  if (std::abs(norm - 1.0) > KeyframeAction::kQuaternionTolerance) {
    return "target quaternion " + QuatText(a.orientation) + " has norm " + Num(norm) +
           "; expected a unit quaternion (|norm - 1| <= " + Num(KeyframeAction::kQuaternionTolerance) + ")";
  }
  if (!bounds.Contains(a.position)) {
    return "target position " + Vec(a.position) + " is outside the workspace bounds " + Vec(bounds.min) + " .. " +
           Vec(bounds.max);
  }
  return "";
}

const char* ActionStatusName(ActionStatus status) {
  switch (status) {
    case ActionStatus::kOk:
      return "ok";
    case ActionStatus::kInvalidAction:
      return "invalid_action";
    case ActionStatus::kIkFailed:
      return "ik_failed";
    case ActionStatus::kPlanningFailed:
      return "planning_failed";
    case ActionStatus::kPlanningTimeout:
      return "planning_timeout";
    case ActionStatus::kUnsettled:
      return "unsettled";
    case ActionStatus::kSimulationError:
      return "simulation_error";
  }
  return "unknown";
}

ActionExecutor::ActionExecutor(const sim::Scene& scene, ActionOptions options)
    : scene_(scene), options_(std::move(options)), ik_(scene), checker_(scene, options_.collision) {
  // Joint speed limits: the URDF's, capped by options.max_velocity.
  const mjModel* m = scene.model();
  const sim::RobotIndex& r = scene.robot();
  max_velocity_.resize(static_cast<Eigen::Index>(r.arm_joints.size()));
  for (size_t i = 0; i < r.arm_joints.size(); ++i) {
    const char* name = mj_id2name(m, mjOBJ_JOINT, r.arm_joints[i]);
    double v = options_.max_velocity;
    for (const sim::RobotJoint& j : scene.robot_description().joints) {
      if (name != nullptr && j.name == name && j.velocity_limit > 0) v = std::min(v, j.velocity_limit);
    }
    max_velocity_[static_cast<Eigen::Index>(i)] = v;
  }
}

ActionResult ActionExecutor::Execute(sim::Simulation& sim, std::span<const double> vector,
                                     const sim::StepCallback& callback) {
  KeyframeAction action;
  try {
    action = KeyframeAction::FromVector(vector);
  } catch (const InvalidActionError& e) {
    ActionResult r;
    r.status = ActionStatus::kInvalidAction;
    r.message = e.what();
    return r;
  }
  return Execute(sim, action, callback);
}

ActionResult ActionExecutor::Execute(sim::Simulation& sim, const KeyframeAction& action,
                                     const sim::StepCallback& callback) {
  if (&sim.scene() != &scene_) throw std::invalid_argument("ActionExecutor: the simulation runs a different scene");
  ActionResult r;
  auto fail = [&r](ActionStatus status, std::string message) {
    r.status = status;
    r.message = std::move(message);
    return r;
  };

  // 1. Validate.
  KeyframeAction a = action;
  if (std::string why = ValidateAction(a, options_.bounds); !why.empty())
    return fail(ActionStatus::kInvalidAction, why);
  a.orientation.normalize();
  const sim::Pose target{a.position, a.orientation};
  const Eigen::VectorXd q0 = sim.ArmPositions();
  sim::Rng seeds(options_.seed);
  const uint64_t ik_seed = seeds.Fork();
  const uint64_t plan_seed = seeds.Fork();

  // 2. IK (collision-free solutions only, unless collisions are ignored).
  bool ignore = a.ignore_collisions;
  r.collisions_ignored = ignore;
  auto began = std::chrono::steady_clock::now();
  CollisionQuery query;
  query.ignored_bodies = options_.ignored_bodies;
  query.attached_bodies = sim::GraspedBodies(scene_);
  query.ignore_start_contacts = options_.ignore_start_contacts;
  checker_.SetWorld(sim.data(), query);
  Eigen::VectorXd rejected;
  const ConfigurationFilter collision_free = [&](const Eigen::VectorXd& q) {
    if (checker_.IsCollisionFree(q)) return true;
    rejected = q;
    return false;
  };
  IkResult ik = ik_.Solve(target, q0, options_.ik, ik_seed, ignore ? ConfigurationFilter() : collision_free);
  if (!ik.converged && ik.rejected > 0 && options_.retry_ignoring_collisions) {
    ignore = true;
    r.collisions_ignored = true;
    ik = ik_.Solve(target, q0, options_.ik, ik_seed);
  }
  r.ik_seconds = Seconds(began);
  if (!ik.converged) {
    if (ik.rejected > 0) {
      return fail(ActionStatus::kPlanningFailed, "every IK solution for " + Vec(target.position) + " collides (" +
                                                     checker_.DescribeCollision(rejected) + ")");
    }
    return fail(ActionStatus::kIkFailed, "no IK solution for the tool pose " + Vec(target.position) + " " +
                                             QuatText(target.orientation) + " within " +
                                             Num(options_.ik.position_tolerance) + " m / " +
                                             Num(options_.ik.orientation_tolerance_deg) + " deg; best attempt off by " +
                                             Num(ik.position_error) + " m / " + Num(ik.orientation_error_deg) + " deg");
  }

  // 3. Path.
  began = std::chrono::steady_clock::now();
  if (!ignore) {
    // MuJoCo's soft joint limits let a servo pressing on a limit end slightly past it; OMPL
    // rejects such a start, so plan from the nearest configuration within the limits.
    const Eigen::VectorXd start = q0.cwiseMax(ik_.lower()).cwiseMin(ik_.upper());
    const PlanResult plan =
        PlanJointPath(checker_, ik_.lower(), ik_.upper(), start, ik.q, options_.planning, plan_seed);
    r.collision_checks = plan.collision_checks;
    if (plan.ok()) {
      r.path = plan.path;
      if (start != q0) r.path.insert(r.path.begin(), q0);
    } else if (options_.retry_ignoring_collisions) {
      ignore = true;
      r.collisions_ignored = true;
    } else {
      r.planning_seconds = Seconds(began);
      return fail(plan.status == PlanStatus::kTimeout ? ActionStatus::kPlanningTimeout : ActionStatus::kPlanningFailed,
                  plan.message);
    }
  }
  if (ignore) {
    r.path = LinearToolPath(ik_, q0, target, options_.linear_steps, options_.ik);
    if (r.path.empty()) r.path = {q0, ik.q};  // the line is not feasible: interpolate joints
    r.straight_path = true;
  }
  r.planning_seconds = Seconds(began);

  // 4. Execute, then 5. the gripper (MoveArmThenGripper).
  const JointTrajectory trajectory = JointTrajectory::FromPath(r.path, max_velocity_, options_.max_acceleration);
  const double t0 = sim.time();
  try {
    const TrackingResult track = TrackTrajectory(sim, trajectory, options_.tracking, callback);
    IkSolver::PoseError(target, sim.ToolPose(), &r.position_error, &r.orientation_error_deg);
    r.stopped_early = track.stopped_early;
    if (!track.settled && !track.stopped_early) {
      r.status = ActionStatus::kUnsettled;
      r.message = "the arm did not settle within " + Num(options_.tracking.settle_timeout_s) +
                  " s after the trajectory: largest joint error " +
                  Num((sim.ArmPositions() - r.path.back()).cwiseAbs().maxCoeff()) + " rad, speed " +
                  Num(sim.ArmVelocities().norm()) + " rad/s";
    }
    if (!r.stopped_early) {
      sim::GripperOptions gripper_options = options_.gripper;
      gripper_options.steps_per_tick = options_.tracking.control_interval_steps;
      sim::Gripper gripper(sim, gripper_options);
      // RLBench reads the discrete gripper as open when its fingers are nearly fully apart; so do
      // we, except that fingers held apart by an object they grasp are closed on it: an object
      // nearly as wide as the opening (a ball scaled up by COLOSSEUM's MO_Size) is let go when an
      // action opens the gripper, where RLBench's reading keeps it in the hand.
      const bool open = gripper.IsOpen() && gripper.NothingGrasped();
      if (a.gripper_open != open) {
        r.stopped_early = a.gripper_open ? gripper.Open(callback) : gripper.Close(callback);
      }
    }
    // An action that asks for the pose and gripper state the robot already has moves nothing and
    // would pass no time (or less than a control tick, and no callback). RLBench's step runs the
    // simulation at least once whatever the action, so a policy that holds still (the oracle past
    // its last keyframe) lets the world go on: a ball rolls on to its goal, a task's per-tick hook
    // runs. Here too: every action lasts at least one control tick, which ends with the callback.
    const int tick_steps = std::max(1, options_.tracking.control_interval_steps);
    const int stepped = static_cast<int>(std::lround((sim.time() - t0) / sim.timestep()));
    if (stepped < tick_steps && !r.stopped_early) {
      sim.Step(tick_steps - stepped);
      r.stopped_early = callback && callback(sim);
    }
  } catch (const sim::SimulationError& e) {
    r.status = ActionStatus::kSimulationError;
    r.message = e.what();
  } catch (const sim::MujocoError& e) {
    r.status = ActionStatus::kSimulationError;
    r.message = e.what();
  }
  r.sim_seconds = sim.time() - t0;
  return r;
}

ActionResult ExecuteAction(sim::Simulation& sim, const KeyframeAction& action, const ActionOptions& options,
                           const sim::StepCallback& callback) {
  ActionExecutor executor(sim.scene(), options);
  return executor.Execute(sim, action, callback);
}

}  // namespace mjbench::planner
