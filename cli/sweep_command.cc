// mjbench sweep: every test episode of a protocol for one policy, on worker processes; resumable.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "benchmark/protocol.h"
#include "benchmark/sweep.h"
#include "cli/commands.h"
#include "cli/policy_run_args.h"
#include "cli/slurm.h"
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
  SlurmArgs slurm;
  CLI::Option* workers_option = nullptr;
};

benchmark::SweepOptions ToSweepOptions(const SweepArgs& args) {
  benchmark::SweepOptions o;
  o.protocol = benchmark::LoadProtocol(args.protocol);
  std::tie(o.shard_index, o.shard_count) = benchmark::ParseShard(args.shard);
  o.seeds = args.seeds;
  o.episodes = args.episodes;
  o.workers = args.workers;
  o.registered_only = args.registered_only;
  FillRunnerOptions(args.run, o.runner);
  return o;
}

// --slurm: the shards with episodes still missing (and no sweep running them) as one job array.
void SubmitSweep(const SweepArgs& args, const CLI::App* cmd) {
  if (args.slurm.shards < 1) throw std::invalid_argument("--slurm needs --shards N (the number of array tasks)");
  benchmark::SweepOptions o = ToSweepOptions(args);
  o.shard_count = args.slurm.shards;
  // What an array task would refuse at its start is refused here, before anything is queued.
  const std::vector<std::string> policies = policy::PolicyNames();
  if (o.runner.policy.rfind("python:", 0) != 0 &&
      std::find(policies.begin(), policies.end(), o.runner.policy) == policies.end()) {
    throw std::invalid_argument("--policy '" + o.runner.policy + "': expected one of " + Join(policies));
  }
  if (!o.runner.checkpoint.empty()) {
    for (int s = 0; s < (o.seeds > 0 ? o.seeds : o.protocol.seeds); ++s) {
      const std::string c = benchmark::CheckpointForSeed(o.runner.checkpoint, s);
      if (!std::filesystem::is_regular_file(c)) throw std::invalid_argument("checkpoint " + c + " does not exist");
    }
  }
  const std::vector<benchmark::ShardProgress> progress = benchmark::SurveySweep(o);
  std::vector<int> to_submit;
  int planned = 0, recorded = 0, missing = 0;
  for (const benchmark::ShardProgress& p : progress) {
    planned += p.planned;
    recorded += p.recorded;
    if (p.recorded == p.planned) continue;
    const std::string holder = benchmark::RecordsFileHolder(
        args.run.out + "/" + benchmark::RecordsFileName(p.shard, static_cast<int>(progress.size())));
    if (!holder.empty()) {
      std::printf("shard %d/%zu is running (pid %s): not submitted again\n", p.shard, progress.size(), holder.c_str());
      continue;
    }
    to_submit.push_back(p.shard);
    missing += p.planned - p.recorded;
  }
  if (to_submit.empty()) {
    std::printf("%s with %s: all %d episodes are recorded in %s or being run; nothing submitted\n",
                o.protocol.name.c_str(), args.run.policy.c_str(), planned, args.run.out.c_str());
    return;
  }
  // One worker per CPU of the array task: --cpus-per-task sets --workers and the other way round.
  const bool workers_given = args.workers_option && args.workers_option->count() > 0;
  SlurmJob job;
  job.command = "sweep";
  job.out = args.run.out;
  job.cpus_per_task = args.slurm.cpus_per_task > 0 ? args.slurm.cpus_per_task : args.workers;
  job.arguments = GivenArguments(cmd, {"--shard", "--workers"});
  job.arguments.push_back("--workers=" + std::to_string(workers_given ? args.workers : job.cpus_per_task));
  job.shards = to_submit;
  job.job_name = "mjbench-" + o.protocol.name;
  const std::string job_id = SubmitSlurmArray(args.slurm, job);
  if (job_id.empty()) return;  // --print
  std::printf("submitted job %s: %zu array task%s (shards %s of %d), %d episodes to run, %d of %d already recorded\n",
              job_id.c_str(), to_submit.size(), to_submit.size() == 1 ? "" : "s", ArrayRanges(to_submit).c_str(),
              args.slurm.shards, missing, recorded, planned);
  std::printf("progress: mjbench status %s   logs: %s/slurm/sweep-%s_<task>.out\n", args.run.out.c_str(),
              args.run.out.c_str(), job_id.c_str());
}

void RunSweepCommand(const SweepArgs& args, const CLI::App* cmd) {
  if (args.slurm.slurm) {
    SubmitSweep(args, cmd);
    return;
  }
  const benchmark::SweepOptions o = ToSweepOptions(args);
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

void AddSweepOptions(CLI::App* cmd, SweepArgs& args_) {
  SweepArgs* args = &args_;
  cmd->add_option("--protocol", args->protocol,
                  "Protocol name (" + Join(benchmark::BuiltinProtocolNames()) + ") or a JSON file")
      ->required();
  AddPolicyRunOptions(cmd, args->run, "Policy checkpoint; '{seed}' in it is replaced by the seed index (training seed)",
                      "Output directory (records-<I>of<N>.jsonl; re-running resumes)");
  cmd->add_option("--seeds", args->seeds, "Seed indices (training seeds; default: the protocol's)")
      ->check(IntegerAtLeast(1));
  cmd->add_option("--episodes", args->episodes, "Test episodes per task and setting (default: the protocol's)")
      ->check(IntegerInRange(1, kMaxEpisodes));
  args->workers_option = cmd->add_option("--workers", args->workers, "Worker processes")->check(CLI::Range(1, 256));
  CLI::Option* shard =
      cmd->add_option("--shard", args->shard, "Run shard I of N (I/N); shards write separate files that merge");
  cmd->add_flag("--registered-only", args->registered_only,
                "Run the protocol's registered tasks and list the others as skipped, instead of refusing the protocol");
  AddSlurmOptions(cmd, args->slurm, shard);
}

}  // namespace

benchmark::SweepOptions SweepOptionsFromArguments(const std::vector<std::string>& arguments) {
  CLI::App app;
  SweepArgs args;
  AddSweepOptions(&app, args);
  std::vector<std::string> reversed(arguments.rbegin(), arguments.rend());  // CLI11 takes them last first
  app.parse(reversed);
  return ToSweepOptions(args);
}

void AddSweepCommand(CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* cmd = app.add_subcommand("sweep", "Evaluate a policy on every test episode of a protocol (resumable)");
  AddSweepOptions(cmd, *args);
  cmd->footer(
      "Test episodes are the same scenes for every method and seed index: seed = EpisodeSeed(task, test, k). "
      "A perturbation setting runs on the tasks its factors apply to (mjbench tasks show T lists them). "
      "--slurm submits the sweep as a Slurm job array (docs/cluster.md).");
  cmd->callback([args, cmd] { RunSweepCommand(*args, cmd); });
}

}  // namespace mjbench::cli
