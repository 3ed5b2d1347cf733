// The mutable half of the world: one mjData over a shared Scene, stepped with the robot's
// servo targets. Gravity and Coriolis forces of the robot are compensated (as Franka's controller
// does), so the position servos track without steady-state sag.
#pragma once

#include <stdexcept>
#include <string>

#include <mujoco/mujoco.h>
#include <Eigen/Core>

#include "sim/scene.h"

namespace mjbench::sim {

// NaN state, divergence or a MuJoCo warning that invalidates the episode.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Pose {
  Vec3 position = Vec3::Zero();
  Quat orientation = Quat::Identity();
};

class Simulation {
 public:
  // The scene is the worker's own (its per-episode edits and grasp welds are written through it).
  explicit Simulation(Scene& scene);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  const Scene& scene() const { return scene_; }
  Scene& scene() { return scene_; }
  const mjModel* model() const { return scene_.model(); }
  mjData* data() { return data_; }
  const mjData* data() const { return data_; }

  // Robot at home, servo targets at home, every object at its compiled pose, time zero.
  void ResetHome();
  // Recomputes derived quantities after qpos was written by hand.
  void Forward();

  int arm_dof() const { return static_cast<int>(scene_.robot().arm_joints.size()); }
  Eigen::VectorXd ArmPositions() const;
  Eigen::VectorXd ArmVelocities() const;
  Eigen::VectorXd ArmTarget() const { return arm_target_; }
  // Sets the arm's servo target (and the target velocity used as damping feed-forward).
  void SetArmTarget(const Eigen::VectorXd& q, const Eigen::VectorXd& qd);
  void SetArmTarget(const Eigen::VectorXd& q) { SetArmTarget(q, Eigen::VectorXd::Zero(q.size())); }
  // Writes the arm configuration directly (no dynamics), velocities zero, targets follow.
  void SetArmPositions(const Eigen::VectorXd& q);

  bool has_gripper() const { return scene_.robot().gripper_actuator >= 0; }
  // Opening of each finger in metres (0 closed .. gripper_open_width).
  double FingerOpening() const;
  std::array<double, 2> FingerPositions() const;
  void SetGripperTarget(double finger_opening);

  // Tool point pose in the world (the URDF tool link's origin).
  Pose ToolPose() const;
  // A body's world pose.
  Pose BodyPose(int body_id) const;

  // Advances n physics steps. Throws SimulationError when the state becomes non-finite or MuJoCo
  // reports an instability (it would silently reset the data otherwise).
  void Step(int n = 1);
  double time() const { return data_->time; }
  double timestep() const { return model()->opt.timestep; }

 private:
  void CheckHealth();

  Scene& scene_;
  mjData* data_ = nullptr;
  Eigen::VectorXd arm_target_;
  Eigen::VectorXd arm_target_velocity_;
  double gripper_target_ = 0.0;
};

}  // namespace mjbench::sim
