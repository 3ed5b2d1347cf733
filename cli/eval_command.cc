// mjbench eval: one policy on one task's test episodes, records appended to OUT.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "benchmark/protocol.h"
#include "benchmark/sweep.h"
#include "cli/commands.h"
#include "cli/policy_run_args.h"
#include "perturbations/factor.h"
#include "perturbations/factors.h"
#include "policy/registry.h"
#include "results/report.h"
#include "sim/scene.h"
#include "tasks/registry.h"

namespace mjbench::cli {
namespace {

struct EvalArgs {
  std::string task;
  std::string variation = "all";
  std::vector<std::string> perturb;
  PolicyRunArgs run;
  int episodes = 25;
  uint64_t seed = 0;
  int episode_length = 25;
  std::vector<std::string> cameras = sim::DefaultCameraNames();
  int size = 128;
};

void RunEval(const EvalArgs& args) {
  auto task = tasks::MakeTask(args.task);  // unknown tasks fail here, naming the registered ones
  benchmark::Setting setting;
  setting.perturbations = perturbations::ParseFactors(args.perturb);
  setting.name = perturbations::SettingName(setting.perturbations);
  // A factor that does not apply to the task (or is not implemented yet) is refused here, before
  // any record is written.
  perturbations::MakeModifiers(setting.perturbations, *task);
  setting.variation = ParseVariationFlag(args.variation, task->variation_count());
  benchmark::SweepOptions o;
  o.protocol.name = "eval";
  o.protocol.description = "mjbench eval";
  o.protocol.tasks = {args.task};
  o.protocol.cameras = args.cameras;
  o.protocol.image_size = args.size;
  o.protocol.eval_episodes = args.episodes;
  o.protocol.episode_length = args.episode_length;
  o.protocol.settings = {setting};
  o.seeds = 1;
  o.episodes = args.episodes;
  o.base_seed = args.seed;
  FillRunnerOptions(args.run, o.runner);
  const benchmark::SweepSummary s = benchmark::RunSweep(o);
  results::WriteMachineFile(args.run.out);  // what `mjbench report` shows as the sweep's machine
  std::printf("eval %s with %s: %d episodes run, %d successes", args.task.c_str(), args.run.policy.c_str(), s.run,
              s.successes);
  if (s.already_done > 0) std::printf(" (%d already recorded, skipped)", s.already_done);
  std::printf("\n");
  for (const auto& [reason, count] : s.failures) std::printf("  %-18s %d\n", reason.c_str(), count);
  if (!setting.perturbations.empty()) {
    std::printf("perturbed by %s (the values each episode drew are in its record's perturbation_parameters)\n",
                Join(setting.perturbations).c_str());
  }
  std::printf("records in %s/%s\n", args.run.out.c_str(), benchmark::RecordsFileName(0, 1).c_str());
}

}  // namespace

void AddEvalCommand(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand("eval", "Evaluate a policy on one task's test episodes (records to OUT)");
  cmd->add_option("--task", args->task, "Task name (see `mjbench tasks`)")->required();
  cmd->add_option("--variation", args->variation, "Variation index, or 'all' (one drawn per episode from its seed)");
  cmd->add_option("--perturb", args->perturb,
                  "COLOSSEUM factors applied to every episode, comma-separated: " + Join(perturbations::FactorNames()) +
                      " (All: every factor that applies to the task)")
      ->delimiter(',');
  AddPolicyRunOptions(cmd, args->run, "Policy checkpoint file (its hash goes into the records)",
                      "Output directory (records-0of1.jsonl; re-running resumes)");
  cmd->add_option("--episodes", args->episodes, "Test episodes")->check(IntegerInRange(1, kMaxEpisodes));
  cmd->add_option("--seed", args->seed, "Base seed of the test episode seeds")->check(SeedValue());
  cmd->add_option("--episode-length", args->episode_length, "Keyframe actions per episode")->check(IntegerAtLeast(1));
  cmd->add_option("--cameras", args->cameras, "Observation cameras")
      ->check(CLI::IsMember(sim::AllCameraNames()))
      ->delimiter(',');
  cmd->add_option("--size", args->size, "Image width and height")->check(CLI::Range(16, 1024));
  cmd->callback([args] { RunEval(*args); });
}

}  // namespace mjbench::cli
