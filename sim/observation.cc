#include "sim/observation.h"

#include "sim/renderer.h"
#include "sim/simulation.h"

namespace mjbench::sim {

LowDimState ReadLowDim(const Simulation& sim) {
  LowDimState s;
  s.joint_positions = sim.ArmPositions();
  s.joint_velocities = sim.ArmVelocities();
  const Pose tool = sim.ToolPose();
  s.gripper_position = tool.position;
  s.gripper_orientation = tool.orientation.w() < 0 ? Quat(-tool.orientation.coeffs()) : tool.orientation;
  s.finger_positions = sim.FingerPositions();
  const double open_width = sim.scene().robot().gripper_open_width;
  s.gripper_open = !sim.has_gripper() || sim.FingerOpening() > 0.95 * open_width;
  return s;
}

Observation Observe(Simulation& sim, Renderer& renderer) {
  Observation o;
  o.time = sim.time();
  o.cameras = renderer.Render(sim.data());
  o.low_dim = ReadLowDim(sim);
  return o;
}

}  // namespace mjbench::sim
