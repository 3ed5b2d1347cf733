// Inverse kinematics of the arm for a tool pose: damped least squares on MuJoCo's site Jacobian,
// joint limits by clamping, deterministic random restarts.
//
// The solver owns a private mjData, so it never disturbs a Simulation. Only the arm joints
// (sim::RobotIndex::arm_*) move; the target is the tool pose in Simulation::ToolPose's
// convention (the URDF tool link frame at the tool site).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <mujoco/mujoco.h>
#include <Eigen/Core>

#include "planner/scratch.h"
#include "sim/simulation.h"

namespace mjbench::planner {

struct IkOptions {
  double position_tolerance = 1e-3;  // metres
  double orientation_tolerance_deg = 1.0;
  int max_iterations = 100;   // per seed
  int stall_iterations = 15;  // a seed is dropped after this many without progress
  // Random seeds tried after the current configuration; while none has converged, the search goes
  // on to four times as many (a pose reachable only near a joint limit).
  int restarts = 40;
  // When the solve from the current configuration fails, restarts go on until this many distinct
  // solutions were found (or the restarts run out) and the nearest is returned.
  int wanted_solutions = 3;
  double damping = 0.02;  // DLS damping (lambda, in the units of the error)
  double max_step = 0.4;  // largest joint step per iteration (rad, Euclidean norm)
};

struct IkResult {
  bool converged = false;
  Eigen::VectorXd q;                       // nearest solution; the best attempt when none converged
  std::vector<Eigen::VectorXd> solutions;  // distinct accepted solutions, nearest the current first
  double position_error = 0.0;             // of q
  double orientation_error_deg = 0.0;
  int seeds_tried = 0;
  int rejected = 0;  // converged solutions the acceptance test refused
};

// Extra acceptance test for a converged solution (for example: collision-free).
using ConfigurationFilter = std::function<bool(const Eigen::VectorXd&)>;

class IkSolver {
 public:
  explicit IkSolver(const sim::Scene& scene);
  IkSolver(const IkSolver&) = delete;
  IkSolver& operator=(const IkSolver&) = delete;

  int dof() const { return static_cast<int>(lower_.size()); }
  // Arm joint limits (MuJoCo joint ranges; +-pi for unlimited joints).
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }

  // Tool pose for an arm configuration.
  sim::Pose ToolPose(const Eigen::VectorXd& q);

  // Solves from `current` first, then from up to options.restarts configurations drawn from
  // sim::Rng(seed). Returns the accepted solution nearest `current` (Euclidean joint distance);
  // a solution reached from `current` itself is taken as the nearest without further restarts.
  IkResult Solve(const sim::Pose& target, const Eigen::VectorXd& current, const IkOptions& options, uint64_t seed,
                 const ConfigurationFilter& accept = {});

  // One local solve from q (updated in place). True when within tolerance; a configuration within
  // it is then refined towards the target itself, to 10 um and 0.01 degrees where it gets there
  // (straight tool paths rely on this: their steps are shorter than the tolerance).
  bool SolveFrom(const sim::Pose& target, Eigen::VectorXd& q, const IkOptions& options);

  // Position (m) and orientation (deg) error of a pose relative to a target.
  static void PoseError(const sim::Pose& target, const sim::Pose& pose, double* position, double* orientation_deg);

 private:
  void SetArm(const Eigen::VectorXd& q);

  const sim::Scene& scene_;
  ScratchData scratch_;
  mjData* data_;
  Eigen::VectorXd lower_, upper_;
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jacp_, jacr_;  // 3 x nv, as MuJoCo writes them
};

}  // namespace mjbench::planner
