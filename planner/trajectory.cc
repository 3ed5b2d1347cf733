#include "planner/trajectory.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <mujoco/mujoco.h>

#include "sim/mujoco_guard.h"

namespace mjbench::planner {
namespace {

// The arm's servos (sim::Simulation::Step) compensate gravity and Coriolis forces and feed the
// target velocity forward, but not the inertia's share of the torque, M(q) qdd: while the arm
// speeds up or slows down, each joint lags its target by (M qdd)_i / kp_i, a few milliradians at
// the trajectories' 4 rad/s^2, which put the tool up to 1.5 mm off its straight line across the
// path at the start and end of every move (plug_charger_in_power_supply's prongs, 0.25 mm of
// clearance, struck the holes' mouths). The servo's target is moved by that lag, which gives the
// servo exactly the missing torque (a position servo's force is kp (target - q)). qdd is the
// trajectory's, by a central difference of its velocity (exact within its constant-acceleration
// phases); M is the joint-space inertia of the last physics step.
// One per tracked trajectory: the buffers and the servos' gains are set up once, not at every
// physics step.
class InertialLead {
 public:
  InertialLead(const sim::Simulation& sim, const JointTrajectory& trajectory)
      : sim_(sim), trajectory_(trajectory), arm_dof_(sim.scene().robot().arm_dof) {
    const mjModel* m = sim.model();
    qdd_.assign(m->nv, 0.0);
    torque_.assign(m->nv, 0.0);
    lead_.setZero(static_cast<Eigen::Index>(arm_dof_.size()));
    for (const int a : sim.scene().robot().arm_actuators) kp_.push_back(m->actuator_gainprm[mjNGAIN * a]);
  }

  // The servos' target offsets at time t, qdd from the trajectory's velocity at t -+ h.
  const Eigen::VectorXd& At(double t, double h) {
    trajectory_.Sample(std::max(0.0, t - h), &q_, &before_);
    trajectory_.Sample(std::min(trajectory_.duration(), t + h), &q_, &after_);
    const double span = std::min(trajectory_.duration(), t + h) - std::max(0.0, t - h);
    for (size_t i = 0; i < arm_dof_.size(); ++i) {
      const Eigen::Index j = static_cast<Eigen::Index>(i);
      qdd_[arm_dof_[i]] = span > 0 ? (after_[j] - before_[j]) / span : 0.0;
    }
    const mjModel* m = sim_.model();
    const mjData* d = sim_.data();
    sim::RunGuarded([&] { mj_mulM(m, d, torque_.data(), qdd_.data()); });
    for (size_t i = 0; i < arm_dof_.size(); ++i) {
      lead_[static_cast<Eigen::Index>(i)] = kp_[i] > 0 ? torque_[arm_dof_[i]] / kp_[i] : 0.0;
    }
    return lead_;
  }

 private:
  const sim::Simulation& sim_;
  const JointTrajectory& trajectory_;
  const std::vector<int>& arm_dof_;
  std::vector<double> kp_;
  std::vector<mjtNum> qdd_, torque_;
  Eigen::VectorXd q_, before_, after_, lead_;
};

}  // namespace

JointTrajectory JointTrajectory::FromPath(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& max_velocity,
                                          double max_acceleration, double corner_jump) {
  if (path.empty()) throw std::invalid_argument("JointTrajectory: empty path");
  if (!(max_acceleration > 0) || (max_velocity.array() <= 0).any() || !(corner_jump >= 0)) {
    throw std::invalid_argument("JointTrajectory: velocity and acceleration limits must be positive");
  }
  JointTrajectory traj;
  // Drop repeated waypoints: they have no direction.
  traj.waypoints_.push_back(path.front());
  for (size_t i = 1; i < path.size(); ++i) {
    if ((path[i] - traj.waypoints_.back()).norm() > 1e-9) traj.waypoints_.push_back(path[i]);
  }
  const std::vector<Eigen::VectorXd>& w = traj.waypoints_;
  const int n = static_cast<int>(w.size()) - 1;
  if (n == 0) return traj;

  // Per segment: direction, and the path speed and acceleration that keep every joint in limits.
  std::vector<double> vmax(n), amax(n);
  for (int i = 0; i < n; ++i) {
    Segment seg;
    const Eigen::VectorXd d = w[i + 1] - w[i];
    seg.length = d.norm();
    seg.direction = d / seg.length;
    vmax[i] = amax[i] = 1e300;
    for (int j = 0; j < d.size(); ++j) {
      const double c = std::abs(seg.direction[j]);
      if (c < 1e-12) continue;
      vmax[i] = std::min(vmax[i], max_velocity[j] / c);
      amax[i] = std::min(amax[i], max_acceleration / c);
    }
    seg.acceleration = amax[i];
    traj.segments_.push_back(std::move(seg));
  }
  // Junction speeds: bounded by both segments' speed limits and by the velocity jump allowed
  // for the turn (|v (d1 - d0)| <= corner_jump), then by what acceleration can reach.
  std::vector<double> v(n + 1, 0.0);
  for (int i = 1; i < n; ++i) {
    const double turn = (traj.segments_[i].direction - traj.segments_[i - 1].direction).norm();
    v[i] = std::min({vmax[i - 1], vmax[i], turn > 1e-12 ? corner_jump / turn : 1e300});
  }
  for (int i = 1; i <= n; ++i) {
    v[i] = std::min(v[i], std::sqrt(v[i - 1] * v[i - 1] + 2 * amax[i - 1] * traj.segments_[i - 1].length));
  }
  for (int i = n - 1; i >= 0; --i) {
    v[i] = std::min(v[i], std::sqrt(v[i + 1] * v[i + 1] + 2 * amax[i] * traj.segments_[i].length));
  }
  double t = 0.0;
  for (int i = 0; i < n; ++i) {
    Segment& seg = traj.segments_[i];
    const double a = seg.acceleration, L = seg.length;
    seg.v0 = v[i];
    seg.v1 = v[i + 1];
    // Peak speed of the trapezoid (a triangle when the segment is too short for vmax).
    seg.peak = std::min(vmax[i], std::sqrt(std::max(0.0, (2 * a * L + seg.v0 * seg.v0 + seg.v1 * seg.v1) / 2)));
    seg.peak = std::max({seg.peak, seg.v0, seg.v1});
    seg.accel_time = (seg.peak - seg.v0) / a;
    seg.decel_time = (seg.peak - seg.v1) / a;
    const double ramps = (seg.peak * seg.peak - seg.v0 * seg.v0 + seg.peak * seg.peak - seg.v1 * seg.v1) / (2 * a);
    seg.cruise_time = std::max(0.0, L - ramps) / seg.peak;
    seg.t0 = t;
    t += seg.accel_time + seg.cruise_time + seg.decel_time;
  }
  traj.duration_ = t;
  return traj;
}

double JointTrajectory::WaypointTime(int i) const {
  if (i <= 0 || segments_.empty()) return 0.0;
  if (i >= static_cast<int>(segments_.size())) return duration_;
  return segments_[i].t0;
}

void JointTrajectory::Sample(double t, Eigen::VectorXd* q, Eigen::VectorXd* qd) const {
  const Eigen::Index n = waypoints_.front().size();
  if (segments_.empty() || t <= 0.0) {
    *q = waypoints_.front();
    *qd = Eigen::VectorXd::Zero(n);
    return;
  }
  if (t >= duration_) {
    *q = waypoints_.back();
    *qd = Eigen::VectorXd::Zero(n);
    return;
  }
  // The segment containing t.
  const auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                                   [](double value, const Segment& s) { return value < s.t0; });
  const size_t k = static_cast<size_t>(std::max<std::ptrdiff_t>(0, (it - segments_.begin()) - 1));
  const Segment& g = segments_[k];
  const double tau = t - g.t0, a = g.acceleration;
  double s, sd;
  if (tau < g.accel_time) {
    s = g.v0 * tau + 0.5 * a * tau * tau;
    sd = g.v0 + a * tau;
  } else if (tau < g.accel_time + g.cruise_time) {
    s = g.v0 * g.accel_time + 0.5 * a * g.accel_time * g.accel_time + g.peak * (tau - g.accel_time);
    sd = g.peak;
  } else {
    const double rem = std::max(0.0, g.accel_time + g.cruise_time + g.decel_time - tau);
    s = g.length - (g.v1 * rem + 0.5 * a * rem * rem);
    sd = g.v1 + a * rem;
  }
  s = std::clamp(s, 0.0, g.length);
  *q = waypoints_[k] + s * g.direction;
  *qd = sd * g.direction;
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
  InertialLead lead(sim, trajectory);
  for (int k = 1; k <= steps; ++k) {
    trajectory.Sample(k * dt, &q, &qd);
    sim.SetArmTarget(q + lead.At(k * dt, 0.5 * dt), qd);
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
