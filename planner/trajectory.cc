#include "planner/trajectory.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mjbench::planner {

JointTrajectory JointTrajectory::FromPath(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& max_velocity,
                                          double max_acceleration, double corner_angle) {
  if (path.empty()) throw std::invalid_argument("JointTrajectory: empty path");
  if (!(max_acceleration > 0) || (max_velocity.array() <= 0).any()) {
    throw std::invalid_argument("JointTrajectory: velocity and acceleration limits must be positive");
  }
  JointTrajectory traj;
  // Drop repeated waypoints: they have no direction.
  traj.waypoints_.push_back(path.front());
  for (size_t i = 1; i < path.size(); ++i) {
    if ((path[i] - traj.waypoints_.back()).norm() > 1e-9) traj.waypoints_.push_back(path[i]);
  }
  const std::vector<Eigen::VectorXd>& w = traj.waypoints_;
  const int segments = static_cast<int>(w.size()) - 1;
  const double cos_corner = std::cos(corner_angle);
  double t = 0.0;
  int first = 0;
  while (first < segments) {
    // Grow the run while the direction turns by less than the corner angle.
    int last = first + 1;
    Eigen::VectorXd dir;
    double speed = 1e300, accel = 1e300;
    Run run;
    run.first = first;
    run.s.push_back(0.0);
    while (true) {
      const Eigen::VectorXd seg = w[last] - w[last - 1];
      const double len = seg.norm();
      dir = seg / len;
      for (int j = 0; j < dir.size(); ++j) {
        const double a = std::abs(dir[j]);
        if (a < 1e-12) continue;
        speed = std::min(speed, max_velocity[j] / a);
        accel = std::min(accel, max_acceleration / a);
      }
      run.s.push_back(run.s.back() + len);
      if (last == segments) break;
      const Eigen::VectorXd next = (w[last + 1] - w[last]).normalized();
      if (next.dot(dir) < cos_corner) break;
      ++last;
    }
    run.last = last;
    run.length = run.s.back();
    run.acceleration = accel;
    // Trapezoid (or triangle when the run is too short to reach the speed limit).
    if (run.length <= speed * speed / accel) {
      run.accel_time = std::sqrt(run.length / accel);
      run.cruise_time = 0.0;
      run.peak_speed = accel * run.accel_time;
    } else {
      run.accel_time = speed / accel;
      run.cruise_time = (run.length - speed * speed / accel) / speed;
      run.peak_speed = speed;
    }
    run.t0 = t;
    t += 2 * run.accel_time + run.cruise_time;
    traj.runs_.push_back(std::move(run));
    first = last;
  }
  traj.duration_ = t;
  return traj;
}

void JointTrajectory::Sample(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd) const {
  const Eigen::Index n = waypoints_.front().size();
  if (runs_.empty() || t <= 0.0) {
    *q = waypoints_.front();
    *qd = Eigen::VectorXd::Zero(n);
    return;
  }
  if (t >= duration_) {
    *q = waypoints_.back();
    *qd = Eigen::VectorXd::Zero(n);
    return;
  }
  // The run containing t (runs are few: linear search from the end).
  size_t k = runs_.size() - 1;
  while (k > 0 && runs_[k].t0 > t) --k;
  const Run& r = runs_[k];
  const double tau = t - r.t0;
  const double ta = r.accel_time, tc = r.cruise_time, a = r.acceleration, v = r.peak_speed;
  double s, sd;
  if (tau < ta) {
    s = 0.5 * a * tau * tau;
    sd = a * tau;
  } else if (tau < ta + tc) {
    s = 0.5 * a * ta * ta + v * (tau - ta);
    sd = v;
  } else {
    const double rem = std::max(0.0, 2 * ta + tc - tau);
    s = r.length - 0.5 * a * rem * rem;
    sd = a * rem;
  }
  s = std::clamp(s, 0.0, r.length);
  // Segment of the run containing s.
  const auto it = std::upper_bound(r.s.begin(), r.s.end(), s);
  int seg = static_cast<int>(it - r.s.begin()) - 1;
  seg = std::clamp(seg, 0, r.last - r.first - 1);
  const Eigen::VectorXd& a0 = waypoints_[r.first + seg];
  const Eigen::VectorXd& a1 = waypoints_[r.first + seg + 1];
  const double len = r.s[seg + 1] - r.s[seg];
  const Eigen::VectorXd dir = (a1 - a0) / len;
  *q = a0 + (s - r.s[seg]) * dir;
  *qd = sd * dir;
}

TrackingResult TrackTrajectory(sim::Simulation& sim, const JointTrajectory& trajectory, const TrackingOptions& options,
                               const sim::StepCallback& callback) {
  TrackingResult result;
  const double t0 = sim.time();
  const double dt = sim.timestep();
  const int interval = std::max(1, options.control_interval_steps);
  Eigen::VectorXd q, qd;
  auto tick = [&] {
    ++result.steps;
    return callback && result.steps % interval == 0 && callback(sim);
  };
  // Follow the trajectory: the target of each step is the trajectory at the step's end.
  const int steps = static_cast<int>(std::ceil(trajectory.duration() / dt - 1e-9));
  for (int k = 1; k <= steps; ++k) {
    trajectory.Sample(k * dt, &q, &qd);
    sim.SetArmTarget(q, qd);
    sim.Step(1);
    if (tick()) {
      sim.SetArmTarget(q);
      result.stopped_early = true;
      result.sim_seconds = sim.time() - t0;
      return result;
    }
  }
  // Hold the final target until the arm settles.
  const Eigen::VectorXd goal = trajectory.waypoints().back();
  sim.SetArmTarget(goal);
  const int hold_steps = static_cast<int>(std::ceil(options.settle_timeout_s / dt));
  for (int k = 0; k <= hold_steps; ++k) {
    const double error = (sim.ArmPositions() - goal).cwiseAbs().maxCoeff();
    if (error < options.settle_position && sim.ArmVelocities().norm() < options.settle_velocity) {
      result.settled = true;
      break;
    }
    if (k == hold_steps) break;
    sim.Step(1);
    if (tick()) {
      result.stopped_early = true;
      break;
    }
  }
  result.sim_seconds = sim.time() - t0;
  return result;
}

}  // namespace mjbench::planner
