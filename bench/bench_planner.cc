// Speed and success of keyframe actions with collision checking (IK, RRTConnect, execution) on a
// fixed set of 100 keyframe problems in a cluttered tabletop scene. Prints figures; asserts nothing.
//
// Problems: half are poses of random collision-free arm configurations (any orientation), half
// are top-down tool poses over and between the boxes (the usual RLBench keyframe). A problem is
// feasible when a collision-free IK solution exists (the configuration it was sampled from, or an
// IK oracle with many restarts for the top-down ones). Keyframes run one after another from home,
// each from where the previous one ended, as in an episode.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "planner/action.h"
#include "sim/random.h"

using namespace mjbench;
using sim::Vec3;

namespace {

sim::Body Box(const std::string& name, const Vec3& center_xy, const Vec3& half) {
  sim::Body b;
  b.name = name;
  b.pos = Vec3(center_xy.x(), center_xy.y(), sim::TableGeometry::kTopZ + half.z());
  sim::Geom g;
  g.name = name + "_geom";
  g.type = sim::GeomType::kBox;
  g.size = half;
  g.contype = sim::contact::kObject;
  g.conaffinity = sim::contact::kObject | sim::contact::kRobot;
  g.rgba = {0.2, 0.4, 0.8, 1};
  b.geoms.push_back(g);
  return b;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t i = static_cast<size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

void Report(const char* label, const std::vector<double>& v, double scale, const char* unit) {
  std::printf("%-22s median %8.3f  p90 %8.3f  p95 %8.3f  max %8.3f %s  (n=%zu)\n", label, scale * Percentile(v, 50),
              scale * Percentile(v, 90), scale * Percentile(v, 95), scale * Percentile(v, 100), unit, v.size());
}

struct Problem {
  planner::KeyframeAction action;
  bool feasible = false;
  const char* kind = "";
};

}  // namespace

int main() {
  // Table plus five boxes of varied sizes (static clutter the arm must plan around).
  sim::SceneOptions options;
  options.add_cameras = false;
  sim::SceneBuilder builder(options);
  builder.AddBody(Box("tall_box", Vec3(0.05, -0.22, 0), Vec3(0.05, 0.05, 0.12)));
  builder.AddBody(Box("long_box", Vec3(0.30, 0.20, 0), Vec3(0.04, 0.12, 0.06)));
  builder.AddBody(Box("flat_box", Vec3(0.45, -0.12, 0), Vec3(0.07, 0.07, 0.03)));
  builder.AddBody(Box("post", Vec3(0.15, 0.05, 0), Vec3(0.025, 0.025, 0.18)));
  builder.AddBody(Box("bar", Vec3(0.32, -0.32, 0), Vec3(0.10, 0.03, 0.08)));
  auto scene = builder.Build();
  sim::Simulation sim(*scene);
  planner::ActionExecutor executor(*scene);
  planner::IkSolver& ik = executor.ik();
  planner::FclCollisionChecker& checker = executor.checker();
  checker.SetWorld(sim.data());  // the boxes are static: one world for the whole problem set

  // The fixed problem set.
  std::vector<Problem> problems;
  sim::Rng rng(20240601);
  const sim::Bounds bounds = sim::ActionBounds();
  const sim::Bounds spawn = sim::SpawnRegion();
  while (problems.size() < 50) {
    Eigen::VectorXd q(ik.dof());
    for (int j = 0; j < ik.dof(); ++j) q[j] = rng.Uniform(ik.lower()[j], ik.upper()[j]);
    const sim::Pose p = ik.ToolPose(q);
    if (!bounds.Contains(p.position) || p.position.z() < sim::TableGeometry::kTopZ + 0.05) continue;
    if (!checker.IsCollisionFree(q)) continue;
    Problem pr;
    pr.action.position = p.position;
    pr.action.orientation = p.orientation;
    pr.feasible = true;
    pr.kind = "random";
    problems.push_back(pr);
  }
  planner::IkOptions oracle;
  oracle.restarts = 300;
  while (problems.size() < 100) {
    Problem pr;
    pr.action.position = Vec3(rng.Uniform(spawn.min.x(), spawn.max.x()), rng.Uniform(spawn.min.y(), spawn.max.y()),
                              sim::TableGeometry::kTopZ + rng.Uniform(0.03, 0.35));
    const double yaw = rng.Uniform(-M_PI / 2, M_PI / 2);
    pr.action.orientation = sim::Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ())) * sim::Quat(0, 0, 1, 0);
    const planner::IkResult r =
        ik.Solve({pr.action.position, pr.action.orientation}, sim.ArmPositions(), oracle, problems.size(),
                 [&](const Eigen::VectorXd& c) { return checker.IsCollisionFree(c); });
    pr.feasible = r.converged;
    pr.kind = "top-down";
    problems.push_back(pr);
  }

  // Run them.
  std::vector<double> ik_s, plan_s, sim_s, wall_s, checks;
  std::map<std::string, int> outcomes;
  int feasible = 0, solved = 0, searched = 0;
  const auto began = std::chrono::steady_clock::now();
  for (size_t i = 0; i < problems.size(); ++i) {
    executor.options().seed = 1000 + i;
    const auto t0 = std::chrono::steady_clock::now();
    const planner::ActionResult r = executor.Execute(sim, problems[i].action);
    wall_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    ++outcomes[planner::ActionStatusName(r.status)];
    if (!problems[i].feasible) continue;
    ++feasible;
    ik_s.push_back(r.ik_seconds);
    if (r.status == planner::ActionStatus::kOk || r.status == planner::ActionStatus::kUnsettled) {
      ++solved;
      plan_s.push_back(r.planning_seconds);
      sim_s.push_back(r.sim_seconds);
      searched += r.path.size() > 2 ? 1 : 0;
      checks.push_back(static_cast<double>(r.collision_checks));
    } else {
      std::printf("problem %zu (%s) failed: %s: %s\n", i, problems[i].kind, planner::ActionStatusName(r.status),
                  r.message.c_str());
    }
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();

  // Cost of one collision check, for reading the (load-dependent) wall times against the
  // (deterministic) check counts.
  checker.SetWorld(sim.data());
  const int n_checks = 20000;
  int free_configs = 0;
  const auto c0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n_checks; ++i) {
    Eigen::VectorXd q(ik.dof());
    for (int j = 0; j < ik.dof(); ++j) q[j] = rng.Uniform(ik.lower()[j], ik.upper()[j]);
    free_configs += checker.IsCollisionFree(q) ? 1 : 0;
  }
  const double per_check = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count() / n_checks;

  std::printf("keyframe problems: %zu (%d feasible), cluttered table with 5 boxes\n", problems.size(), feasible);
  Report("IK time", ik_s, 1e3, "ms");
  Report("planning time", plan_s, 1e3, "ms");
  Report("collision checks", checks, 1.0, "");
  Report("execution sim time", sim_s, 1.0, "s");
  Report("action wall time", wall_s, 1e3, "ms");
  std::printf("planning success over feasible problems: %d/%d (%.1f%%); %d needed RRTConnect\n", solved, feasible,
              100.0 * solved / std::max(1, feasible), searched);
  std::printf("outcomes:");
  for (const auto& [name, count] : outcomes) std::printf(" %s=%d", name.c_str(), count);
  std::printf("\ncollision check: %.2f us (random configurations, %d%% free)\n", per_check * 1e6,
              100 * free_configs / n_checks);
  std::printf("total wall time %.2f s\n", total);
  return 0;
}
