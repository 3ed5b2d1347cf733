// mjbench tasks [show T | check T]: what tasks exist, their suites, variations and instructions;
// whether a task's expert solves its seeded episodes.
#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "benchmark/protocol.h"
#include "cli/commands.h"
#include "perturbations/factor.h"
#include "perturbations/factors.h"
#include "perturbations/task_factors.h"
#include "sim/mujoco_guard.h"
#include "sim/simulation.h"
#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::cli {
namespace {

void ListTasks() {
  std::printf("%-32s %-10s %s\n", "task", "variations", "suites");
  for (const std::string& name : tasks::TaskNames()) {
    auto task = tasks::MakeTask(name);
    std::printf("%-32s %-10d %s\n", name.c_str(), task->variation_count(),
                Join(benchmark::SuitesOf(name), ", ").c_str());
  }
}

void ShowTask(const std::string& name) {
  auto task = tasks::MakeTask(name);
  const auto [lo, hi] = task->base_rotation_bounds();
  std::printf("%s: %d variations; suites: %s; base rotation [%.3f, %.3f] rad\n", name.c_str(), task->variation_count(),
              Join(benchmark::SuitesOf(name), ", ").c_str(), lo, hi);
  const perturbations::TaskFactors factors = perturbations::FactorsOf(*task);
  std::printf("COLOSSEUM objects (%s): manipulated [%s], receivers [%s]\n",
              factors.from_colosseum ? "COLOSSEUM's config" : "declared by the task, COLOSSEUM's default ranges",
              Join(factors.mo_color.bodies, ", ").c_str(), Join(factors.ro_color.bodies, ", ").c_str());
  const std::vector<std::string> implemented = perturbations::ImplementedFactors();
  std::vector<std::string> applied, missing;
  for (const std::string& f : perturbations::ApplicableFactors(factors)) {
    (std::count(implemented.begin(), implemented.end(), f) ? applied : missing).push_back(f);
  }
  std::printf("  perturbation factors: %s\n", Join(applied, ", ").c_str());
  if (!factors.only_in_all.empty()) {
    std::printf("  applied only inside All (as COLOSSEUM does): %s\n", Join(factors.only_in_all, ", ").c_str());
  }
  if (!missing.empty()) std::printf("  not implemented yet: %s\n", Join(missing, ", ").c_str());
  for (int v = 0; v < task->variation_count(); ++v) {
    std::printf("variation %d:\n", v);
    for (const std::string& s : task->Instructions(v)) std::printf("  - %s\n", s.c_str());
  }
}

struct CheckArgs {
  std::string task;
  int episodes = 10;
  int variation = -1;  // -1: drawn from each episode's seed
  std::string split = "test";
  std::vector<std::string> perturb;
};

// How one expert episode went: reason "" on success, else the failure's name (a planner action
// status, not_solved, reset_failed or simulation_error) and what happened.
struct ExpertOutcome {
  std::string reason;
  std::string detail;
  size_t keyframes = 0;
};

ExpertOutcome RunExpertEpisode(tasks::TaskWorld& world, int variation, uint64_t seed) {
  ExpertOutcome out;
  try {
    world.Reset(variation, seed);
  } catch (const tasks::PlacementError& e) {
    return {"reset_failed", e.what()};
  } catch (const sim::SimulationError& e) {
    return {"simulation_error", std::string("during set-up: ") + e.what()};
  }
  sim::TakeMujocoWarnings();  // as in an evaluation, set-up warnings do not count
  tasks::TaskWorld::ExpertRun run;
  try {
    run = world.RunExpert();
  } catch (const sim::SimulationError& e) {
    return {"simulation_error", e.what()};
  }
  out.keyframes = run.keyframes.size();
  std::string warning;
  const int warnings = sim::TakeMujocoWarnings(&warning);
  if (!run.success) {
    // The expert goes on past an action that ran unsettled: only one that did not run stopped it.
    const bool action_failed = !run.results.empty() && !run.results.back().ran();
    out.reason = action_failed ? planner::ActionStatusName(run.results.back().status) : "not_solved";
    out.detail = run.failure;
  } else if (warnings > 0) {
    // An evaluation records an episode during which MuJoCo warned as a simulation error.
    out.reason = "simulation_error";
    out.detail = "MuJoCo warning: " + warning;
  }
  return out;
}

// Runs the expert on seeded episodes; exits 1 (CLI::RuntimeError) unless every one succeeded.
void CheckTask(const CheckArgs& args) {
  auto task = tasks::MakeTask(args.task);  // unknown tasks fail here, naming the registered ones
  const tasks::Split split = tasks::ParseSplit(args.split);
  const int n_var = task->variation_count();
  if (args.variation >= n_var) {
    throw std::invalid_argument("--variation " + std::to_string(args.variation) + ": task " + args.task +
                                " has variations 0.." + std::to_string(n_var - 1));
  }
  const std::vector<std::string> factors = perturbations::ParseFactors(args.perturb);
  tasks::TaskWorldOptions options;
  options.modifiers = perturbations::MakeModifiers(factors, *task);
  tasks::TaskWorld world(std::move(task), options);
  int successes = 0;
  std::map<std::string, int> failures;
  for (int k = 0; k < args.episodes; ++k) {
    const uint64_t seed = tasks::EpisodeSeed(args.task, split, static_cast<uint64_t>(k));
    const int variation = args.variation >= 0 ? args.variation : tasks::VariationForSeed(seed, n_var);
    const ExpertOutcome o = RunExpertEpisode(world, variation, seed);
    std::printf("episode %d  seed %llu  variation %d  ", k, static_cast<unsigned long long>(seed), variation);
    if (o.reason.empty()) {
      ++successes;
      std::printf("success (%zu keyframe%s)\n", o.keyframes, o.keyframes == 1 ? "" : "s");
    } else {
      ++failures[o.reason];
      std::printf("FAILED %s: %s\n", o.reason.c_str(), o.detail.c_str());
    }
    std::fflush(stdout);
  }
  std::printf("%s (%s split%s%s): %d/%d expert successes", args.task.c_str(), tasks::SplitName(split),
              factors.empty() ? "" : ", perturbed by ", Join(factors, "+").c_str(), successes, args.episodes);
  std::string counts;
  for (const auto& [reason, count] : failures)
    counts += (counts.empty() ? "" : ", ") + reason + " " + std::to_string(count);
  if (!counts.empty()) std::printf("; failures: %s", counts.c_str());
  std::printf("\n");
  if (successes != args.episodes) throw CLI::RuntimeError(1);
}

}  // namespace

void AddTasksCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("tasks", "List the registered tasks (or `tasks show T`, `tasks check T`)");
  auto name = std::make_shared<std::string>();
  CLI::App* show = cmd->add_subcommand("show", "Variations and instruction templates of one task");
  show->add_option("task", *name, "Task name")->required();
  show->callback([name] { ShowTask(*name); });
  auto check_args = std::make_shared<CheckArgs>();
  CLI::App* check = cmd->add_subcommand(
      "check", "Run the task's expert on seeded episodes; one line per episode, exit status 1 unless all succeed");
  check->add_option("task", check_args->task, "Task name")->required();
  check->add_option("--episodes", check_args->episodes, "Episodes (seeds tasks::EpisodeSeed(task, split, 0..N-1))")
      ->check(IntegerAtLeast(1));
  check->add_option("--variation", check_args->variation, "Variation index (default: drawn from each seed)")
      ->check(IntegerAtLeast(0));
  check->add_option("--split", check_args->split, "Seed split: train or test")->check(CLI::IsMember({"train", "test"}));
  check->add_option("--perturb", check_args->perturb, "COLOSSEUM factors applied to every episode, comma-separated")
      ->delimiter(',');
  check->callback([check_args] { CheckTask(*check_args); });
  cmd->callback([cmd] {
    if (cmd->get_subcommands().empty()) ListTasks();
  });
}

}  // namespace mjbench::cli
