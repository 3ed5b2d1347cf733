#include "sim/simulation.h"

#include <cmath>

#include "sim/mujoco_guard.h"

namespace mjbench::sim {

Simulation::Simulation(Scene& scene) : scene_(scene) {
  InstallMujocoHandlers();
  RunGuarded([&] { data_ = mj_makeData(scene_.model()); });
  ResetHome();
}

Simulation::~Simulation() {
  if (data_ != nullptr) mj_deleteData(data_);
}

void Simulation::ResetHome() {
  const mjModel* m = model();
  // Grasp welds are model-level switches in MuJoCo 2.2: a reset must also let go of everything.
  for (const auto& [body, weld] : scene_.grasp_welds()) scene_.DeactivateWeld(weld);
  mj_resetData(m, data_);
  for (const auto& [adr, q] : scene_.home_qpos()) data_->qpos[adr] = q;
  const RobotIndex& r = scene_.robot();
  arm_target_ = ArmPositions();
  arm_target_velocity_ = Eigen::VectorXd::Zero(arm_target_.size());
  for (size_t i = 0; i < r.arm_actuators.size(); ++i) data_->ctrl[r.arm_actuators[i]] = arm_target_[i];
  gripper_target_ = has_gripper() ? FingerOpening() : 0.0;
  if (has_gripper()) data_->ctrl[r.gripper_actuator] = gripper_target_;
  Forward();
  TakeMujocoWarnings();
}

void Simulation::Forward() {
  RunGuarded([&] { mj_forward(model(), data_); });
}

Eigen::VectorXd Simulation::ArmPositions() const {
  const RobotIndex& r = scene_.robot();
  Eigen::VectorXd q(r.arm_qpos.size());
  for (size_t i = 0; i < r.arm_qpos.size(); ++i) q[i] = data_->qpos[r.arm_qpos[i]];
  return q;
}

Eigen::VectorXd Simulation::ArmVelocities() const {
  const RobotIndex& r = scene_.robot();
  Eigen::VectorXd v(r.arm_dof.size());
  for (size_t i = 0; i < r.arm_dof.size(); ++i) v[i] = data_->qvel[r.arm_dof[i]];
  return v;
}

void Simulation::SetArmTarget(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  if (q.size() != arm_dof() || qd.size() != arm_dof()) {
    throw std::invalid_argument("arm target has " + std::to_string(q.size()) + " values; the arm has " +
                                std::to_string(arm_dof()) + " joints");
  }
  const RobotIndex& r = scene_.robot();
  arm_target_ = q;
  arm_target_velocity_ = qd;
  for (size_t i = 0; i < r.arm_actuators.size(); ++i) data_->ctrl[r.arm_actuators[i]] = q[i];
}

void Simulation::SetArmPositions(const Eigen::VectorXd& q) {
  const RobotIndex& r = scene_.robot();
  for (size_t i = 0; i < r.arm_qpos.size(); ++i) {
    data_->qpos[r.arm_qpos[i]] = q[i];
    data_->qvel[r.arm_dof[i]] = 0.0;
  }
  SetArmTarget(q);
  Forward();
}

double Simulation::FingerOpening() const {
  const RobotIndex& r = scene_.robot();
  return r.gripper_qpos.empty() ? 0.0 : data_->qpos[r.gripper_qpos[0]];
}

std::array<double, 2> Simulation::FingerPositions() const {
  const RobotIndex& r = scene_.robot();
  std::array<double, 2> f = {0, 0};
  for (size_t i = 0; i < r.gripper_qpos.size() && i < 2; ++i) f[i] = data_->qpos[r.gripper_qpos[i]];
  return f;
}

void Simulation::SetGripperTarget(double finger_opening) {
  if (!has_gripper()) return;
  gripper_target_ = finger_opening;
  data_->ctrl[scene_.robot().gripper_actuator] = finger_opening;
}

Pose Simulation::ToolPose() const {
  const int s = scene_.robot().tool_site;
  Pose p;
  p.position = Vec3(data_->site_xpos[3 * s], data_->site_xpos[3 * s + 1], data_->site_xpos[3 * s + 2]);
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R(i, j) = data_->site_xmat[9 * s + 3 * i + j];
  }
  p.orientation = Quat(R).normalized();
  return p;
}

Pose Simulation::BodyPose(int b) const {
  Pose p;
  p.position = Vec3(data_->xpos[3 * b], data_->xpos[3 * b + 1], data_->xpos[3 * b + 2]);
  p.orientation = Quat(data_->xquat[4 * b], data_->xquat[4 * b + 1], data_->xquat[4 * b + 2], data_->xquat[4 * b + 3]);
  return p;
}

void Simulation::Step(int n) {
  const mjModel* m = model();
  mjData* d = data_;
  const RobotIndex& r = scene_.robot();
  const int nrobot = static_cast<int>(r.robot_dof.size());
  const int narm = static_cast<int>(r.arm_dof.size());
  const int* robot_dof = r.robot_dof.data();
  const int* arm_dof = r.arm_dof.data();
  const double* arm_qd = arm_target_velocity_.data();
  const double* damping = r.robot_damping.data();
  // Map each arm dof to its damping once; damping is stored per robot dof.
  double arm_damping[64];
  for (int i = 0; i < narm && i < 64; ++i) {
    arm_damping[i] = 0.0;
    for (int k = 0; k < nrobot; ++k) {
      if (robot_dof[k] == arm_dof[i]) arm_damping[i] = damping[k];
    }
  }
  // Only plain data inside the guarded region: a MuJoCo error jumps straight back out of it.
  RunGuarded([&] {
    for (int s = 0; s < n; ++s) {
      mj_step1(m, d);
      for (int k = 0; k < nrobot; ++k) d->qfrc_applied[robot_dof[k]] = d->qfrc_bias[robot_dof[k]];
      // Joint damping acts on absolute velocity; feeding the target velocity forward turns it
      // into damping of the tracking error.
      for (int i = 0; i < narm; ++i) d->qfrc_applied[arm_dof[i]] += arm_damping[i] * arm_qd[i];
      mj_step2(m, d);
    }
  });
  CheckHealth();
}

void Simulation::CheckHealth() {
  const mjModel* m = model();
  for (int i = 0; i < m->nq; ++i) {
    if (!std::isfinite(data_->qpos[i])) throw SimulationError("simulation state became non-finite (qpos)");
  }
  for (int i = 0; i < m->nv; ++i) {
    if (!std::isfinite(data_->qvel[i]) || std::abs(data_->qvel[i]) > 1e4) {
      throw SimulationError("simulation diverged (joint velocity " + std::to_string(data_->qvel[i]) + ")");
    }
  }
  std::string message;
  if (data_->warning[mjWARN_BADQACC].number > 0 || data_->warning[mjWARN_BADQPOS].number > 0 ||
      data_->warning[mjWARN_BADQVEL].number > 0) {
    TakeMujocoWarnings(&message);
    data_->warning[mjWARN_BADQACC].number = 0;
    data_->warning[mjWARN_BADQPOS].number = 0;
    data_->warning[mjWARN_BADQVEL].number = 0;
    throw SimulationError("MuJoCo reported an unstable simulation: " + message);
  }
}

}  // namespace mjbench::sim
