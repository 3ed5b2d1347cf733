// Joint-space motion planning: OMPL's RRTConnect with a CollisionChecker, deterministic
// shortcutting, and the straight (linear tool) path RLBench uses when collisions are ignored.
//
// Determinism: the same inputs and seed give the same path, bit for bit, also twice in one process.
// OMPL's own random generators cannot be re-seeded per query (ompl::RNG::setSeed is global and
// takes effect once), so nothing random comes from them: states are sampled by a StateSampler
// drawing from a sim::Rng, nearest neighbours are exact (linear search), planning stops after a
// number of iterations rather than after wall-clock time, and simplification is our own
// shortcutting driven by a sim::Rng.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planner/collision.h"
#include "planner/ik.h"

namespace mjbench::planner {

struct PlanningOptions {
  int max_attempts = 3;       // RRTConnect runs, each with its own seed
  int max_iterations = 4000;  // RRTConnect iterations per attempt (the deterministic budget)
  // Edges are checked at configurations no robot point moves more than this between (metres,
  // CollisionChecker::MotionBound). At most twice the checker's padding keeps edges contact-free.
  double edge_step = 0.008;
  double range = 0.0;            // RRTConnect's extension length (rad); 0: OMPL's default
  int shortcut_iterations = 40;  // random shortcuts tried after the greedy vertex reduction
  double time_limit_s = 0.0;     // optional wall-clock cap per attempt; 0: none (keeps it deterministic)
};

enum class PlanStatus { kOk, kInvalidStart, kInvalidGoal, kTimeout };

struct PlanResult {
  PlanStatus status = PlanStatus::kTimeout;
  std::string message;
  std::vector<Eigen::VectorXd> path;  // start .. goal, collision-free edges
  int attempts = 0;
  bool direct = false;  // the straight joint-space edge was free: no search needed
  uint64_t collision_checks = 0;
  bool ok() const { return status == PlanStatus::kOk; }
};

// True when the straight joint-space edge a -> b is free, checked wherever a robot point may
// have moved `step` metres since the last check; a and b themselves are assumed checked.
bool EdgeIsCollisionFree(CollisionChecker& checker, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double step);

// Plans a collision-free joint path from start to goal within [lower, upper].
PlanResult PlanJointPath(CollisionChecker& checker, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                         const Eigen::VectorXd& start, const Eigen::VectorXd& goal, const PlanningOptions& options,
                         uint64_t seed);

// Shortens a collision-free path: greedy vertex reduction, then `iterations` random shortcuts
// between points on different segments (seeded), then reduction again.
std::vector<Eigen::VectorXd> ShortcutPath(CollisionChecker& checker, std::vector<Eigen::VectorXd> path, double step,
                                          int iterations, uint64_t seed);

// RLBench's linear path: the tool moves on a straight line (orientation by slerp) in `steps`
// steps, each solved by IK from the previous configuration. Empty when a step fails to converge
// or a joint jumps by more than max_joint_step (a branch switch).
std::vector<Eigen::VectorXd> LinearToolPath(IkSolver& ik, const Eigen::VectorXd& start, const sim::Pose& target,
                                            int steps, const IkOptions& options, double max_joint_step = 0.5);

}  // namespace mjbench::planner
