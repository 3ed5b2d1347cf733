#include "planner/motion.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include "sim/random.h"

namespace mjbench::planner {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using VectorState = ob::RealVectorStateSpace::StateType;

// Uniform (and near / Gaussian) samples from a sim::Rng instead of OMPL's global seed stream.
class RngStateSampler : public ob::StateSampler {
 public:
  RngStateSampler(const ob::StateSpace* space, sim::Rng* rng) : ob::StateSampler(space), rng_(rng) {}

  void sampleUniform(ob::State* state) override {
    const ob::RealVectorBounds& b = bounds();
    double* v = state->as<VectorState>()->values;
    for (size_t i = 0; i < b.low.size(); ++i) v[i] = rng_->Uniform(b.low[i], b.high[i]);
  }

  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    const ob::RealVectorBounds& b = bounds();
    double* v = state->as<VectorState>()->values;
    const double* c = near->as<VectorState>()->values;
    for (size_t i = 0; i < b.low.size(); ++i) {
      v[i] = rng_->Uniform(std::max(b.low[i], c[i] - distance), std::min(b.high[i], c[i] + distance));
    }
  }

  void sampleGaussian(ob::State* state, const ob::State* mean, double stddev) override {
    const ob::RealVectorBounds& b = bounds();
    double* v = state->as<VectorState>()->values;
    const double* c = mean->as<VectorState>()->values;
    for (size_t i = 0; i < b.low.size(); ++i) {
      // Box-Muller from two uniform draws; 1 - u keeps the logarithm finite.
      const double u1 = 1.0 - rng_->Uniform(), u2 = rng_->Uniform();
      const double g = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
      v[i] = std::clamp(c[i] + stddev * g, b.low[i], b.high[i]);
    }
  }

 private:
  const ob::RealVectorBounds& bounds() const { return space_->as<ob::RealVectorStateSpace>()->getBounds(); }

  sim::Rng* rng_;
};

// Checks on an edge so that no robot point moves more than `step` between two of them.
int EdgeChecks(const CollisionChecker& checker, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double step) {
  return std::max(1, static_cast<int>(std::ceil(checker.MotionBound(a, b) / step)));
}

// OMPL's edge test with our Cartesian-bounded discretisation (DiscreteMotionValidator steps by a
// fraction of the joint space's extent, which says nothing about how far the hand moves).
class CheckerMotionValidator : public ob::MotionValidator {
 public:
  CheckerMotionValidator(const ob::SpaceInformationPtr& si, CollisionChecker* checker, double step)
      : ob::MotionValidator(si),
        checker_(checker),
        step_(step),
        a_(checker->dof()),
        b_(checker->dof()),
        q_(checker->dof()) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    Load(s1, s2);
    // The end state first, as OMPL's validator does: for a new sample it fails most often.
    const bool ok = checker_->IsCollisionFree(b_) && EdgeIsCollisionFree(*checker_, a_, b_, step_);
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    const int k = Load(s1, s2);
    // First invalid check along the edge, in order; k stands for the end state.
    int bad = -1;
    for (int i = 1; i <= k && bad < 0; ++i) {
      q_ = i == k ? b_ : Eigen::VectorXd(a_ + (static_cast<double>(i) / k) * (b_ - a_));
      if (!checker_->IsCollisionFree(q_)) bad = i;
    }
    if (bad < 0) {
      ++valid_;
      return true;
    }
    last_valid.second = static_cast<double>(bad - 1) / k;
    if (last_valid.first != nullptr) si_->getStateSpace()->interpolate(s1, s2, last_valid.second, last_valid.first);
    ++invalid_;
    return false;
  }

 private:
  int Load(const ob::State* s1, const ob::State* s2) const {
    const int n = checker_->dof();
    a_ = Eigen::Map<const Eigen::VectorXd>(s1->as<VectorState>()->values, n);
    b_ = Eigen::Map<const Eigen::VectorXd>(s2->as<VectorState>()->values, n);
    return EdgeChecks(*checker_, a_, b_, step_);
  }

  CollisionChecker* checker_;
  double step_;
  mutable Eigen::VectorXd a_, b_, q_;
};

// OMPL prints an info line per query; keep warnings and errors only.
void QuietOmpl() {
  static const bool done = [] {
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    return true;
  }();
  (void)done;
}

}  // namespace

bool EdgeIsCollisionFree(CollisionChecker& checker, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double step) {
  const int n = EdgeChecks(checker, a, b, step);
  // Coarse to fine (the midpoint, then the quarter points, ...): a blocked edge fails early.
  int stride = 1;
  while (stride < n) stride *= 2;
  Eigen::VectorXd q(a.size());
  for (int s = stride; s >= 1; s /= 2) {
    for (int i = s; i < n; i += 2 * s) {
      q = a + (static_cast<double>(i) / n) * (b - a);
      if (!checker.IsCollisionFree(q)) return false;
    }
  }
  return true;
}

std::vector<Eigen::VectorXd> ShortcutPath(CollisionChecker& checker, std::vector<Eigen::VectorXd> path, double step,
                                          int iterations, uint64_t seed) {
  // Greedy reduction: from each kept vertex, jump to the farthest vertex it sees directly.
  auto reduce = [&](const std::vector<Eigen::VectorXd>& in) {
    std::vector<Eigen::VectorXd> out = {in.front()};
    size_t i = 0;
    while (i + 1 < in.size()) {
      size_t j = in.size() - 1;
      while (j > i + 1 && !EdgeIsCollisionFree(checker, in[i], in[j], step)) --j;
      out.push_back(in[j]);
      i = j;
    }
    return out;
  };
  if (path.size() < 3) return path;
  path = reduce(path);
  sim::Rng rng(seed);
  for (int it = 0; it < iterations && path.size() >= 3; ++it) {
    // Two random points on different segments; replace what lies between them by a straight edge.
    std::vector<double> cumulative = {0.0};
    for (size_t k = 1; k < path.size(); ++k) cumulative.push_back(cumulative.back() + (path[k] - path[k - 1]).norm());
    const double total = cumulative.back();
    double t1 = rng.Uniform(0.0, total), t2 = rng.Uniform(0.0, total);
    if (t1 > t2) std::swap(t1, t2);
    auto segment_of = [&](double t) {
      const size_t k =
          static_cast<size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), t) - cumulative.begin());
      return std::min(std::max<size_t>(k, 1), path.size() - 1) - 1;
    };
    const size_t s1 = segment_of(t1), s2 = segment_of(t2);
    if (s1 == s2) continue;
    auto point = [&](size_t s, double t) {
      const double len = cumulative[s + 1] - cumulative[s];
      const double f = len > 0 ? (t - cumulative[s]) / len : 0.0;
      return Eigen::VectorXd(path[s] + f * (path[s + 1] - path[s]));
    };
    const Eigen::VectorXd p1 = point(s1, t1), p2 = point(s2, t2);
    // The new edge must be shorter than the piece it replaces, and free.
    const double old_length =
        (path[s1 + 1] - p1).norm() + (cumulative[s2] - cumulative[s1 + 1]) + (p2 - path[s2]).norm();
    if ((p2 - p1).norm() >= old_length - 1e-9) continue;
    if (!EdgeIsCollisionFree(checker, p1, p2, step)) continue;
    std::vector<Eigen::VectorXd> shorter(path.begin(), path.begin() + static_cast<long>(s1) + 1);
    if ((p1 - shorter.back()).norm() > 1e-9) shorter.push_back(p1);
    if ((p2 - path[s2 + 1]).norm() > 1e-9) shorter.push_back(p2);
    shorter.insert(shorter.end(), path.begin() + static_cast<long>(s2) + 1, path.end());
    path = std::move(shorter);
  }
  return reduce(path);
}

PlanResult PlanJointPath(CollisionChecker& checker, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                         const Eigen::VectorXd& start, const Eigen::VectorXd& goal, const PlanningOptions& options,
                         uint64_t seed) {
  QuietOmpl();
  PlanResult result;
  const uint64_t checks_before = checker.checks();
  const int n = static_cast<int>(start.size());
  const double step = options.edge_step;
  auto finish = [&](PlanStatus status, std::string message) {
    result.status = status;
    result.message = std::move(message);
    result.collision_checks = checker.checks() - checks_before;
    return result;
  };
  if (!checker.IsCollisionFree(start)) {
    return finish(PlanStatus::kInvalidStart, "start configuration collides (" + checker.DescribeCollision(start) + ")");
  }
  if (!checker.IsCollisionFree(goal)) {
    return finish(PlanStatus::kInvalidGoal, "goal configuration collides (" + checker.DescribeCollision(goal) + ")");
  }
  // The straight edge first, as PyRep does: most keyframes need no search.
  if (EdgeIsCollisionFree(checker, start, goal, step)) {
    result.path = {start, goal};
    result.direct = true;
    return finish(PlanStatus::kOk, "");
  }

  auto space = std::make_shared<ob::RealVectorStateSpace>(n);
  ob::RealVectorBounds bounds(n);
  for (int i = 0; i < n; ++i) {
    bounds.setLow(i, lower[i]);
    bounds.setHigh(i, upper[i]);
  }
  space->setBounds(bounds);
  sim::Rng sampling_rng(0);
  space->setStateSamplerAllocator(
      [&sampling_rng](const ob::StateSpace* s) { return std::make_shared<RngStateSampler>(s, &sampling_rng); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&checker, n](const ob::State* s) {
    return checker.IsCollisionFree(std::span<const double>(s->as<VectorState>()->values, static_cast<size_t>(n)));
  });
  si->setMotionValidator(std::make_shared<CheckerMotionValidator>(si, &checker, step));
  si->setup();

  sim::Rng seeds(seed);
  for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
    ++result.attempts;
    sampling_rng = sim::Rng(seeds.Fork());
    const uint64_t shortcut_seed = seeds.Fork();
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<ob::RealVectorStateSpace> s(space), g(space);
    for (int i = 0; i < n; ++i) {
      s[i] = start[i];
      g[i] = goal[i];
    }
    pdef->setStartAndGoalStates(s, g);
    auto planner = std::make_shared<og::RRTConnect>(si);
    if (options.range > 0) planner->setRange(options.range);
    planner->setProblemDefinition(pdef);
    // Exact and free of hidden randomness; this also runs the planner's setup().
    planner->setNearestNeighbors<ompl::NearestNeighborsLinear>();
    int iterations = 0;
    const auto began = std::chrono::steady_clock::now();
    const double limit = options.time_limit_s;
    ob::PlannerTerminationCondition ptc([&] {
      if (++iterations > options.max_iterations) return true;
      return limit > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count() > limit;
    });
    const ob::PlannerStatus status = planner->solve(ptc);
    if (status != ob::PlannerStatus::EXACT_SOLUTION) continue;
    auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
    std::vector<Eigen::VectorXd> waypoints;
    for (const ob::State* st : path->getStates()) {
      waypoints.push_back(Eigen::Map<const Eigen::VectorXd>(st->as<VectorState>()->values, n));
    }
    waypoints.front() = start;  // exact endpoints, not copies through OMPL's states
    waypoints.back() = goal;
    result.path = ShortcutPath(checker, std::move(waypoints), step, options.shortcut_iterations, shortcut_seed);
    return finish(PlanStatus::kOk, "");
  }
  return finish(PlanStatus::kTimeout, "RRTConnect found no path in " + std::to_string(result.attempts) +
                                          " attempts of " + std::to_string(options.max_iterations) + " iterations");
}

std::vector<Eigen::VectorXd> LinearToolPath(IkSolver& ik, const Eigen::VectorXd& start, const sim::Pose& target,
                                            int steps, const IkOptions& options, double max_joint_step) {
  const sim::Pose from = ik.ToolPose(start);
  std::vector<Eigen::VectorXd> path = {start};
  Eigen::VectorXd q = start;
  steps = std::max(1, steps);
  for (int i = 1; i <= steps; ++i) {
    const double f = static_cast<double>(i) / steps;
    sim::Pose p;
    p.position = from.position + f * (target.position - from.position);
    p.orientation = from.orientation.slerp(f, target.orientation);
    const Eigen::VectorXd previous = q;
    if (!ik.SolveFrom(p, q, options)) return {};
    if ((q - previous).cwiseAbs().maxCoeff() > max_joint_step) return {};
    path.push_back(q);
  }
  return path;
}

}  // namespace mjbench::planner
