// `--slurm` for sweep and demos: the command as an sbatch job array, array task I running shard
// I of N into the shared output folder, and the record of what was submitted (OUT/slurm/).
//
// The array tasks run this very binary (its absolute path) with the options the command was given,
// from the directory it was given them in (relative paths stay valid on a shared filesystem), plus
// `--shard $SLURM_ARRAY_TASK_ID/N`. OUT/slurm/ gets the script (<command>.sbatch), one log per
// array task (<command>-<job>_<task>.out) and submissions.jsonl: one line per submission (job id,
// command, its options, shards), which `mjbench status OUT` reads.
#pragma once

#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "benchmark/sweep.h"

namespace mjbench::cli {

struct SlurmArgs {
  bool slurm = false;
  bool print = false;  // write and print the script, submit nothing
  int shards = 0;
  std::string partition;
  std::string time;
  int cpus_per_task = 0;  // 0: the command's worker count
  std::vector<std::string> sbatch_lines;
};

// --slurm, --print, --shards, --partition, --time, --cpus-per-task, --sbatch-line. `shard` is the
// command's --shard option, which --slurm excludes.
void AddSlurmOptions(CLI::App* cmd, SlurmArgs& args, CLI::Option* shard);

// The options `cmd` was given, as arguments that give them again ("--name=value", flags alone),
// leaving out the Slurm options, --help and the long names in `leave_out`.
std::vector<std::string> GivenArguments(const CLI::App* cmd, const std::set<std::string>& leave_out);

struct SlurmJob {
  std::string command;                 // "sweep" or "demos"
  std::vector<std::string> arguments;  // its options without --shard and the Slurm options (GivenArguments)
  std::string out;                     // the command's --out
  int cpus_per_task = 1;               // --cpus-per-task, or what the command's workers need
  std::vector<int> shards;             // array task ids to submit, each a shard of args.shards
  std::string job_name;
};

// Writes OUT/slurm/<command>.sbatch, then submits it with `sbatch --parsable` (or, with --print,
// prints it) and appends the submission to OUT/slurm/submissions.jsonl. Returns the job id ("" with
// --print). Throws std::invalid_argument for bad Slurm options, std::runtime_error when sbatch is
// missing or refuses the job (with its message).
std::string SubmitSlurmArray(const SlurmArgs& args, const SlurmJob& job);

// "0-3", "1,3,5-7": the array ranges of sorted task ids.
std::string ArrayRanges(const std::vector<int>& ids);

// The submissions recorded in OUT/slurm/submissions.jsonl, oldest first (none when there is no file).
struct SlurmSubmission {
  std::string job_id;
  std::string command;
  std::vector<std::string> arguments;
  int shards = 0;
  std::string array;
  std::string cwd;  // where it was submitted from (the arguments' relative paths start there)
};
std::vector<SlurmSubmission> ReadSlurmSubmissions(const std::string& out);

// What `mjbench status` compares the folder with, rebuilt from a submission's arguments (each
// defined beside its command, with the command's own options).
benchmark::SweepOptions SweepOptionsFromArguments(const std::vector<std::string>& arguments);
struct DemosPlan {
  std::string task, split;
  int episodes = 0;  // episode k is OUT/TASK/SPLIT/episode<k>.h5, in shard k mod N
};
DemosPlan DemosPlanFromArguments(const std::vector<std::string>& arguments);

}  // namespace mjbench::cli
