#include "planner/ik.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "sim/mujoco_guard.h"
#include "sim/random.h"

namespace mjbench::planner {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// A configuration within the tolerance is refined towards the target itself, to within 10 um and
// 0.01 degrees, for at most this many more iterations (it converges in two or three). Without it a
// solve from a configuration already within the tolerance stopped at once: a straight tool path
// (LinearToolPath: RLBench's 50 steps) whose steps are shorter than the 1 mm tolerance left the arm
// where it was until the error passed the tolerance, then stopped anywhere inside it, so the path
// wandered up to 1 mm off its line and ended up to 1 mm short of its target; with 0.25 mm of
// clearance (plug_charger_in_power_supply's prongs) that missed the holes. The refinement never
// takes the result outside the tolerance.
constexpr double kRefinedPosition = 1e-5;
constexpr double kRefinedOrientationDeg = 0.01;
constexpr int kRefineIterations = 10;

// Rotation taking `from` to `to`, as a world-frame rotation vector (axis * angle).
Eigen::Vector3d RotationError(const sim::Quat& to, const sim::Quat& from) {
  Eigen::Quaterniond dq = to * from.conjugate();
  if (dq.w() < 0) dq.coeffs() = -dq.coeffs();  // the short way round
  const double s = dq.vec().norm();
  if (s < 1e-12) return 2.0 * dq.vec();
  return (2.0 * std::atan2(s, dq.w()) / s) * dq.vec();
}

}  // namespace

IkSolver::IkSolver(const sim::Scene& scene) : scene_(scene), scratch_(scene.model()), data_(scratch_.data()) {
  const mjModel* m = scratch_.model();
  const sim::RobotIndex& r = scene.robot();
  const int n = static_cast<int>(r.arm_joints.size());
  lower_.resize(n);
  upper_.resize(n);
  for (int i = 0; i < n; ++i) {
    const int j = r.arm_joints[i];
    const bool limited = m->jnt_limited[j] != 0;
    lower_[i] = limited ? m->jnt_range[2 * j] : -M_PI;
    upper_[i] = limited ? m->jnt_range[2 * j + 1] : M_PI;
  }
  // Start from the home configuration so fingers and objects have sane values.
  for (const auto& [adr, q] : scene.home_qpos()) data_->qpos[adr] = q;
  jacp_.resize(3, m->nv);
  jacr_.resize(3, m->nv);
}

void IkSolver::SetArm(const Eigen::VectorXd& q) {
  const mjModel* m = scratch_.model();
  const sim::RobotIndex& r = scene_.robot();
  for (size_t i = 0; i < r.arm_qpos.size(); ++i) data_->qpos[r.arm_qpos[i]] = q[static_cast<Eigen::Index>(i)];
  mjData* d = data_;
  // Positions and the com-based quantities mj_jacSite reads (cdof, subtree_com); no dynamics.
  sim::RunGuarded([m, d] {
    mj_kinematics(m, d);
    mj_comPos(m, d);
  });
}

sim::Pose IkSolver::ToolPose(const Eigen::VectorXd& q) {
  SetArm(q);
  const int s = scene_.robot().tool_site;
  sim::Pose p;
  p.position = sim::Vec3(data_->site_xpos[3 * s], data_->site_xpos[3 * s + 1], data_->site_xpos[3 * s + 2]);
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R(i, j) = data_->site_xmat[9 * s + 3 * i + j];
  }
  p.orientation = sim::Quat(R).normalized();
  return p;
}

void IkSolver::PoseError(const sim::Pose& target, const sim::Pose& pose, double* position, double* orientation_deg) {
  *position = (target.position - pose.position).norm();
  *orientation_deg = RotationError(target.orientation, pose.orientation).norm() * kRadToDeg;
}

bool IkSolver::SolveFrom(const sim::Pose& target, Eigen::VectorXd& q, const IkOptions& options) {
  const mjModel* m = scratch_.model();
  const sim::RobotIndex& r = scene_.robot();
  const int n = dof();
  const int site = scene_.robot().tool_site;
  const double orientation_tolerance = options.orientation_tolerance_deg / kRadToDeg;
  const double lambda2 = options.damping * options.damping;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, n);
  Eigen::Matrix<double, 6, 1> e;
  q = q.cwiseMax(lower_).cwiseMin(upper_);
  double best = 1e300;
  int best_at = 0;
  Eigen::VectorXd within;  // the configuration nearest the target of those within the tolerance
  double within_error = 1e300;
  int refining = 0;
  for (int it = 0; it <= options.max_iterations; ++it) {
    const sim::Pose pose = ToolPose(q);
    const Eigen::Vector3d ep = target.position - pose.position;
    const Eigen::Vector3d er = RotationError(target.orientation, pose.orientation);
    if (ep.norm() <= options.position_tolerance && er.norm() <= orientation_tolerance) {
      const double refined = std::max(ep.norm() / kRefinedPosition, er.norm() * kRadToDeg / kRefinedOrientationDeg);
      if (refined < within_error) {
        within = q;
        within_error = refined;
      }
      if (refined <= 1.0 || refining == kRefineIterations) break;
      ++refining;
    } else if (refining > 0) {
      break;  // a refining step left the tolerance (a joint limit): keep the best within it
    }
    if (it == options.max_iterations) break;
    // Give up on a seed that stopped improving (stuck on a limit or a singularity).
    const double error = ep.norm() / options.position_tolerance + er.norm() / orientation_tolerance;
    if (error < 0.99 * best) {
      best = error;
      best_at = it;
    } else if (it - best_at >= options.stall_iterations) {
      break;
    }
    // Far from the target the linearisation is poor: take bounded task-space steps.
    e.head<3>() = ep.norm() > 0.1 ? Eigen::Vector3d(ep * (0.1 / ep.norm())) : ep;
    e.tail<3>() = er.norm() > 0.5 ? Eigen::Vector3d(er * (0.5 / er.norm())) : er;
    const mjData* d = data_;
    mjtNum* jp = jacp_.data();
    mjtNum* jr = jacr_.data();
    sim::RunGuarded([m, d, jp, jr, site] { mj_jacSite(m, d, jp, jr, site); });
    for (int i = 0; i < n; ++i) {
      J.block<3, 1>(0, i) = jacp_.col(r.arm_dof[i]);
      J.block<3, 1>(3, i) = jacr_.col(r.arm_dof[i]);
    }
    // dq = J^T (J J^T + lambda^2 I)^-1 e
    Eigen::Matrix<double, 6, 6> A = J * J.transpose();
    A.diagonal().array() += lambda2;
    Eigen::VectorXd dq = J.transpose() * A.ldlt().solve(e);
    const double norm = dq.norm();
    if (norm > options.max_step) dq *= options.max_step / norm;
    q = (q + dq).cwiseMax(lower_).cwiseMin(upper_);
  }
  if (within.size() == 0) return false;
  q = within;
  return true;
}

IkResult IkSolver::Solve(const sim::Pose& target, const Eigen::VectorXd& current, const IkOptions& options,
                         uint64_t seed, const ConfigurationFilter& accept) {
  IkResult result;
  sim::Rng rng(seed);
  double best_score = 1e300;
  const double orientation_scale = 0.01;  // 1 deg weighs like 1 cm when ranking failed attempts
  // While no seed has converged, the search goes on past `restarts`, up to this many times as
  // many seeds: a pose reachable only near a joint limit (place_wine_at_rack_location's lift
  // after its neck grasp, under clang's numerics) took more than 40 and fewer than 150. A search
  // that found a solution ends exactly where it did before.
  constexpr int kRestartsWhileNoneFound = 4;
  for (int attempt = 0; attempt <= options.restarts ||
                        (result.solutions.empty() && attempt <= kRestartsWhileNoneFound * options.restarts);
       ++attempt) {
    Eigen::VectorXd q(dof());
    if (attempt == 0) {
      q = current;
    } else {
      for (int i = 0; i < dof(); ++i) q[i] = rng.Uniform(lower_[i], upper_[i]);
    }
    ++result.seeds_tried;
    const bool ok = SolveFrom(target, q, options);
    if (ok && accept && !accept(q)) {
      ++result.rejected;
      continue;
    }
    if (ok) {
      bool duplicate = false;
      for (const Eigen::VectorXd& s : result.solutions) duplicate |= (s - q).cwiseAbs().maxCoeff() < 1e-3;
      if (!duplicate) result.solutions.push_back(q);
      if (attempt == 0 || static_cast<int>(result.solutions.size()) >= std::max(1, options.wanted_solutions)) break;
    } else if (result.solutions.empty()) {
      double p, o;
      PoseError(target, ToolPose(q), &p, &o);
      if (p + orientation_scale * o < best_score) {
        best_score = p + orientation_scale * o;
        result.q = q;
      }
    }
  }
  if (!result.solutions.empty()) {
    std::stable_sort(result.solutions.begin(), result.solutions.end(),
                     [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
                       return (a - current).squaredNorm() < (b - current).squaredNorm();
                     });
    result.converged = true;
    result.q = result.solutions.front();
  }
  if (result.q.size() == 0) result.q = current;
  PoseError(target, ToolPose(result.q), &result.position_error, &result.orientation_error_deg);
  return result;
}

}  // namespace mjbench::planner
