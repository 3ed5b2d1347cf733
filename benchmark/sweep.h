// Sweeps: every test episode of a protocol (tasks x settings x seed indices x episodes) for one
// policy, on worker processes, appended to DIR/records-<I>of<N>.jsonl as they finish.
//
// Workers are forked processes, each with its own TaskWorld and renderer; they die with the main
// process (PR_SET_PDEATHSIG) and talk to it over two pipes (episode specs in, records out). The
// main process hands out episodes, keeping a worker on one task where it can (a scene compiles
// once per worker and task), and appends each record with a single write() + fsync. Re-running
// into the same folder resumes: episodes whose key is in any records file there are skipped,
// except those recorded worker_crashed (the worker was killed, the episode never ended): they run
// again, and their crash records move to DIR/worker_crashes.jsonl (kept, but not read by tables).
// Shard I of N runs the planned episodes whose position in the plan is I modulo N.
//
// A sweep locks its records file (flock on records-IofN.jsonl.lock, which holds its pid) from
// start to end: a second sweep of the same shard into the same folder is refused naming the
// first's pid. Shards of one sweep run side by side into one folder (a Slurm job array), each
// writing its own file.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "benchmark/episode_runner.h"
#include "benchmark/protocol.h"

namespace mjbench::benchmark {

struct SweepOptions {
  Protocol protocol;
  RunnerOptions runner;    // episode_length, cameras, observation, image_size come from the protocol
  int seeds = 0;           // seed indices; 0: the protocol's
  int episodes = 0;        // test episodes per task and setting; 0: the protocol's
  uint64_t base_seed = 0;  // of the test episode seeds (fixed across methods and seed indices)
  int workers = 1;
  int shard_index = 0;
  int shard_count = 1;
  bool progress = true;  // progress lines on stderr
  // Run the protocol's registered tasks and skip the others (listed in the summary) instead of
  // refusing the protocol.
  bool registered_only = false;
};

struct SweepSummary {
  int planned = 0;       // episodes of this shard
  int already_done = 0;  // found in the folder and skipped
  int run = 0;           // finished in this call
  int successes = 0;     // of those run
  int worker_crashes = 0;
  int retried_crashes = 0;              // episodes recorded worker_crashed before, run again in this call
  std::map<std::string, int> failures;  // FailureName -> episodes, of those run
  double wall_s = 0;
  std::vector<std::string> warnings;  // about the records read
  // What the plan leaves out: unregistered tasks (registered_only), and settings whose
  // perturbation factors do not apply to a task ("open_drawer: ro_color").
  std::vector<std::string> skipped_tasks, skipped_settings;
};

// The most episodes one shard's plan may hold (a full paper run is under 10,000 per method and seed).
constexpr long long kMaxPlannedEpisodes = 10000000;

// The episodes of a protocol in plan order (task, setting, seed index, episode), sharded. A
// setting whose perturbation factors do not apply to a task (perturbations::FactorsApply) has no
// episodes of that task. Throws std::invalid_argument for a plan over kMaxPlannedEpisodes.
std::vector<EpisodeSpec> PlanEpisodes(const Protocol& protocol, int seeds, int episodes, uint64_t base_seed,
                                      int shard_index = 0, int shard_count = 1);
// The key the record of an episode will have: RecordKey(PlannedRecord(runner, spec)).
std::string SpecKey(const RunnerOptions& runner, const EpisodeSpec& spec);

// Runs the sweep into runner.out_dir. Throws std::invalid_argument for unregistered tasks, bad
// shards or options, SetupError when a worker cannot set up the policy or a task, and
// std::runtime_error when another sweep holds the folder or a records file cannot be written.
SweepSummary RunSweep(SweepOptions options);

// Parses "I/N" (0 <= I < N); throws std::invalid_argument.
std::pair<int, int> ParseShard(const std::string& text);

// How far one shard of a sweep has come, from the records in its folder (any records file there:
// an episode recorded by an earlier run with other shards counts too).
struct ShardProgress {
  int shard = 0;
  int planned = 0;   // episodes of the shard
  int recorded = 0;  // of those, with a result in the folder (worker_crashed records are not results)
  int successes = 0;
  int crashed = 0;                      // planned episodes whose only record is worker_crashed (a resume reruns them)
  std::map<std::string, int> failures;  // FailureName -> recorded episodes
};
// Every shard of the sweep `options` describes (options.shard_count shards; shard_index is not
// used): its plan against the records in options.runner.out_dir. Checks the protocol as RunSweep
// does (throws std::invalid_argument) but sets up no policy; `warnings` gets the records' bad lines.
std::vector<ShardProgress> SurveySweep(SweepOptions options, std::vector<std::string>* warnings = nullptr);

// The pid written in a records file's lock (records-IofN.jsonl.lock) while a sweep holds it, ""
// when no sweep holds it. It probes the lock; a sweep starting during the probe waits for it.
std::string RecordsFileHolder(const std::string& records_file);

}  // namespace mjbench::benchmark
