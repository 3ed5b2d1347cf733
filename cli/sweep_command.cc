// mjbench sweep: every test episode of a protocol for one policy, on worker processes; resumable.
#include <cstdio>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "benchmark/protocol.h"
#include "benchmark/sweep.h"
#include "cli/commands.h"
#include "cli/policy_run_args.h"
#include "policy/registry.h"
#include "results/report.h"

namespace mjbench::cli {
namespace {

struct SweepArgs {
  std::string protocol;
  PolicyRunArgs run;
  int seeds = 0;
  int episodes = 0;
  int workers = 1;
  std::string shard = "0/1";
  bool registered_only = false;
};

void RunSweepCommand(const SweepArgs& args) {
  benchmark::SweepOptions o;
  o.protocol = benchmark::LoadProtocol(args.protocol);
  std::tie(o.shard_index, o.shard_count) = benchmark::ParseShard(args.shard);
  o.seeds = args.seeds;
  o.episodes = args.episodes;
  o.workers = args.workers;
  o.registered_only = args.registered_only;
  FillRunnerOptions(args.run, o.runner);
  const benchmark::SweepSummary s = benchmark::RunSweep(o);
  results::WriteMachineFile(args.run.out);  // what `mjbench report` shows as the sweep's machine
  std::printf("%s with %s (shard %s): %d episodes planned, %d already recorded, %d run, %d successes, %.1f s\n",
              o.protocol.name.c_str(), args.run.policy.c_str(), args.shard.c_str(), s.planned, s.already_done, s.run,
              s.successes, s.wall_s);
  for (const auto& [reason, count] : s.failures) std::printf("  %-18s %d\n", reason.c_str(), count);
  if (!s.skipped_tasks.empty()) {
    std::printf("not registered, skipped (--registered-only): %s\n", Join(s.skipped_tasks).c_str());
  }
  if (!s.skipped_settings.empty()) {
    std::printf("settings whose factors do not apply to the task, not run (COLOSSEUM does not run them either): %s\n",
                Join(s.skipped_settings).c_str());
  }
  std::printf("records in %s/ (tables: mjbench tables %s)\n", args.run.out.c_str(), args.run.out.c_str());
}

}  // namespace

void AddSweepCommand(CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* cmd = app.add_subcommand("sweep", "Evaluate a policy on every test episode of a protocol (resumable)");
  cmd->add_option("--protocol", args->protocol,
                  "Protocol name (" + Join(benchmark::BuiltinProtocolNames()) + ") or a JSON file")
      ->required();
  AddPolicyRunOptions(cmd, args->run, "Policy checkpoint; '{seed}' in it is replaced by the seed index (training seed)",
                      "Output directory (records-<I>of<N>.jsonl; re-running resumes)");
  cmd->add_option("--seeds", args->seeds, "Seed indices (training seeds; default: the protocol's)")
      ->check(IntegerAtLeast(1));
  cmd->add_option("--episodes", args->episodes, "Test episodes per task and setting (default: the protocol's)")
      ->check(IntegerInRange(1, kMaxEpisodes));
  cmd->add_option("--workers", args->workers, "Worker processes")->check(CLI::Range(1, 256));
  cmd->add_option("--shard", args->shard, "Run shard I of N (I/N); shards write separate files that merge");
  cmd->add_flag("--registered-only", args->registered_only,
                "Run the protocol's registered tasks and list the others as skipped, instead of refusing the protocol");
  cmd->footer(
      "Test episodes are the same scenes for every method and seed index: seed = EpisodeSeed(task, test, k). "
      "A perturbation setting runs on the tasks its factors apply to (mjbench tasks show T lists them).");
  cmd->callback([args] { RunSweepCommand(*args); });
}

}  // namespace mjbench::cli
