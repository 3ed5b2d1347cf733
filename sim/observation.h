// One observation: every configured camera plus the robot's low-dimensional state, as RLBench's
// Observation holds them (rlbench/backend/observation.py in RLBench's repository).
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/camera_frame.h"
#include "sim/mjcf.h"

namespace mjbench::sim {

class Simulation;
class Renderer;

struct LowDimState {
  Eigen::VectorXd joint_positions;
  Eigen::VectorXd joint_velocities;
  Vec3 gripper_position = Vec3::Zero();         // tool point, world frame
  Quat gripper_orientation = Quat::Identity();  // as a vector: x y z w with w >= 0
  bool gripper_open = true;                     // RLBench: opening > 95% of the maximum
  std::array<double, 2> finger_positions = {0, 0};
};

struct Observation {
  double time = 0.0;
  std::vector<CameraFrame> cameras;
  LowDimState low_dim;

  const CameraFrame& camera(const std::string& name) const {
    for (const CameraFrame& c : cameras) {
      if (c.camera.name == name) return c;
    }
    throw std::invalid_argument("observation has no camera '" + name + "'");
  }
};

LowDimState ReadLowDim(const Simulation& sim);
// Renders the renderer's cameras and reads the low-dimensional state.
Observation Observe(Simulation& sim, Renderer& renderer);

}  // namespace mjbench::sim
