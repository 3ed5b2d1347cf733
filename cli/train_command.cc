// mjbench train: Flow2Act (or its flow-matching ablation) from keyframe demos, into a run folder
// (RUN_DIR/checkpoint.pt, RUN_DIR/loss.csv, RUN_DIR/config.json).
#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "benchmark/protocol.h"
#include "cli/commands.h"
#include "policy/flow2act/register.h"

namespace mjbench::cli {
namespace {

struct TrainArgs {
  std::string protocol;
  std::vector<std::string> tasks;
  std::string demos;
  std::string config;
  std::string out;
  long steps = -1;
  long seed = -1;
  int max_demos = -1;
  bool resume = false;
  bool quiet = false;
  long stop_after = -1;
  int nproc = 1;
  bool srun = false;
  int threads = 0;
};

void RunTrain(const TrainArgs& args) {
  if (args.protocol.empty() == args.tasks.empty()) {
    throw std::invalid_argument("train: give exactly one of --protocol NAME or --task T (repeatable)");
  }
  flow2act::TrainRequest request;
  request.tasks = args.tasks;
  if (!args.protocol.empty()) {
    const benchmark::Protocol protocol = benchmark::LoadProtocol(args.protocol);
    benchmark::RequireRegisteredTasks(protocol);
    request.tasks = protocol.tasks;
    if (args.max_demos < 0) request.max_demos = protocol.train_demos;
  }
  if (args.max_demos >= 0) request.max_demos = args.max_demos;
  request.demos_dir = args.demos;
  request.config_path = args.config;
  request.out_dir = args.out;
  request.steps = args.steps;
  request.seed = args.seed;
  request.resume = args.resume;
  request.progress = !args.quiet;
  request.stop_after = args.stop_after;
  request.nproc = args.nproc;
  request.srun = args.srun;
  request.threads = args.threads;
  const flow2act::TrainReport report = flow2act::LoadFlow2ActModule().run_training(request);
  if (!report.is_root) return;  // one report per run: rank 0's
  std::printf(
      "trained %lld steps on %s (%d demos, %d keyframe samples) with %d rank%s x %d thread%s: final loss %.4f, "
      "%.1f samples/s, peak memory %.0f MiB%s, %.1f s\ncheckpoint: %s\n",
      static_cast<long long>(report.steps), report.tasks.c_str(), report.demos, report.samples, report.ranks,
      report.ranks == 1 ? "" : "s", report.threads_per_rank, report.threads_per_rank == 1 ? "" : "s", report.final_loss,
      report.samples_per_second, report.peak_rss_mib, report.ranks == 1 ? "" : " per rank", report.wall_s,
      report.checkpoint.c_str());
}

}  // namespace

void AddTrainCommand(CLI::App& app) {
  auto args = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand("train", "Train Flow2Act (or the flow-matching baseline) on expert demos");
  cmd->add_option("--protocol", args->protocol, "Train on every task of this protocol (its train_demos per task)");
  cmd->add_option("--task", args->tasks, "Train on this task (repeatable)");
  cmd->add_option("--demos", args->demos, "Demo folder of mjbench demos (DIR/TASK/train/episodeN.h5)")->required();
  cmd->add_option("--config", args->config, "Config JSON (policy/configs/*.json)")->required();
  cmd->add_option("--out", args->out, "Run folder: checkpoint.pt, loss.csv, config.json")->required();
  // Unset options keep -1 (the config's value), so values that would look unset are refused here.
  cmd->add_option("--steps", args->steps, "Optimiser steps (overrides train.steps; the schedule follows)")
      ->check(IntegerAtLeast(1));
  cmd->add_option("--seed", args->seed, "Training seed (overrides train.seed)")->check(IntegerAtLeast(0));
  cmd->add_option("--max-demos", args->max_demos, "Demos per task (default: all, or the protocol's train_demos)")
      ->check(IntegerAtLeast(1));
  cmd->add_flag("--resume", args->resume,
                "Continue from RUN_DIR/checkpoint.pt (bit-identical to an uninterrupted run)");
  cmd->add_flag("--quiet", args->quiet, "No progress lines");
  cmd->add_option("--stop-after", args->stop_after,
                  "Stop with a checkpoint once this many steps are done (for jobs with a time limit: "
                  "--resume goes on)")
      ->check(IntegerAtLeast(1));
  cmd->add_option("--nproc", args->nproc,
                  "Data-parallel ranks on this machine (train.batch split over them, gradients averaged)")
      ->check(IntegerInRange(1, 1024));
  cmd->add_flag("--srun", args->srun,
                "Be one data-parallel rank of a Slurm step: rank SLURM_PROCID of SLURM_NTASKS, meeting at "
                "MASTER_ADDR:MASTER_PORT (default port 29500)");
  cmd->add_option("--threads", args->threads,
                  "Torch threads per rank (default: SLURM_CPUS_PER_TASK under --srun, else 1)")
      ->check(IntegerInRange(1, 1024));
  cmd->callback([args] { RunTrain(*args); });
}

}  // namespace mjbench::cli
