// Time parameterisation of piecewise-linear joint paths, and tracking them with the
// Simulation's servos.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "sim/gripper.h"
#include "sim/simulation.h"

namespace mjbench::planner {

// A joint path timed within per-joint velocity limits and one acceleration limit.
//
// The path is traversed without stopping at its waypoints, as RLBench's path following does:
// each segment has a trapezoidal speed profile between junction speeds, and at a junction the
// joint velocity vector may change direction by a bounded jump (corner_jump, rad/s), which the
// servos absorb within millimetres. Junction speeds come from a forward-backward pass so that
// the acceleration limit holds within every segment; the path starts and ends at rest. Every
// joint reaches its waypoints at the same time.
class JointTrajectory {
 public:
  JointTrajectory() = default;
  // path: at least one waypoint; max_velocity: one positive value per joint.
  static JointTrajectory FromPath(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& max_velocity,
                                  double max_acceleration, double corner_jump = 0.3);

  double duration() const { return duration_; }
  const std::vector<Eigen::VectorXd>& waypoints() const { return waypoints_; }
  int segments() const { return static_cast<int>(segments_.size()); }
  // Time at which waypoint i is passed.
  double WaypointTime(int i) const;
  // Position and velocity at time t (clamped to [0, duration]).
  void Sample(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd) const;

 private:
  struct Segment {
    double t0 = 0.0;                        // start time
    double length = 0.0;                    // joint-space Euclidean length
    double v0 = 0.0, v1 = 0.0, peak = 0.0;  // path speeds: start, end, cruise
    double acceleration = 0.0;
    double accel_time = 0.0, cruise_time = 0.0, decel_time = 0.0;
    Eigen::VectorXd direction;
  };

  std::vector<Eigen::VectorXd> waypoints_;
  std::vector<Segment> segments_;
  double duration_ = 0.0;
};

struct TrackingOptions {
  int control_interval_steps = 25;  // physics steps between callbacks (RLBench's 50 ms tick)
  double settle_timeout_s = 1.5;    // sim time allowed after the trajectory to settle
  double settle_velocity = 0.01;    // rad/s, joint velocity norm
  double settle_position = 2e-3;    // rad, largest joint error to the final target
};

struct TrackingResult {
  bool settled = false;
  bool stopped_early = false;
  double sim_seconds = 0.0;
  int steps = 0;
};

// Plays the trajectory into the arm servos, one physics step at a time (target q(t), qd(t)),
// then holds the final target until the arm settles or the timeout. The callback runs every
// control_interval_steps steps; when it returns true the arm holds its current target and
// tracking stops. Throws sim::SimulationError from Simulation::Step.
TrackingResult TrackTrajectory(sim::Simulation& sim, const JointTrajectory& trajectory, const TrackingOptions& options,
                               const sim::StepCallback& callback = {});

}  // namespace mjbench::planner
