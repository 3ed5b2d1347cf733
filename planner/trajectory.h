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
// Consecutive segments whose directions differ by less than `corner_angle` form a run that is
// traversed with one trapezoidal speed profile along its arc length (a densely sampled Cartesian
// line stays smooth); the arm comes to rest at the corners between runs. Every joint reaches its
// waypoints at the same time (the profile is synchronised across joints).
class JointTrajectory {
 public:
  JointTrajectory() = default;
  // path: at least one waypoint; max_velocity: one positive value per joint.
  static JointTrajectory FromPath(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& max_velocity,
                                  double max_acceleration, double corner_angle = 0.15);

  double duration() const { return duration_; }
  const std::vector<Eigen::VectorXd>& waypoints() const { return waypoints_; }
  int runs() const { return static_cast<int>(runs_.size()); }
  // Position and velocity at time t (clamped to [0, duration]).
  void Sample(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd) const;

 private:
  struct Run {
    double t0 = 0.0;       // start time
    double length = 0.0;   // arc length (joint-space Euclidean)
    double accel_time = 0.0;
    double cruise_time = 0.0;
    double peak_speed = 0.0;
    double acceleration = 0.0;
    int first = 0;         // waypoint indices first..last
    int last = 0;
    std::vector<double> s;  // arc length at each waypoint of the run, from 0
  };

  std::vector<Eigen::VectorXd> waypoints_;
  std::vector<Run> runs_;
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
