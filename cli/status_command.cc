// mjbench status OUT: how far the sweep (or demos) last submitted into OUT with --slurm has come,
// shard by shard, from what is in the folder: episodes recorded of those planned, successes,
// failure reasons, and whether the shard is running (its records file locked), queued or stopped
// (Slurm's squeue, when it is on PATH). A folder of sharded records never submitted with --slurm
// gets the same table without the planned counts.
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "benchmark/record.h"
#include "benchmark/sweep.h"
#include "cli/commands.h"
#include "cli/slurm.h"

namespace mjbench::cli {
namespace {

namespace fs = std::filesystem;

// Array task id -> Slurm state ("PENDING", "RUNNING", ...) of the job's tasks still known to
// slurmctld; empty when squeue is missing or no longer knows the job.
std::map<int, std::string> ArrayTaskStates(const std::string& job_id) {
  std::map<int, std::string> states;
  if (job_id.empty() || std::system("command -v squeue > /dev/null 2>&1") != 0) return states;
  const std::string command = "squeue -h -r -j " + job_id + " -o '%K %T' 2>/dev/null";
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return states;
  char line[256];
  while (std::fgets(line, sizeof line, pipe)) {
    int task = -1;
    char state[64] = {0};
    if (std::sscanf(line, "%d %63s", &task, state) == 2) states[task] = state;
  }
  ::pclose(pipe);
  return states;
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// What a shard is doing: running (its sweep holds the records file), finished, queued or starting
// (Slurm), or incomplete with nothing running it (a resubmission runs the rest).
std::string ShardState(bool complete, const std::string& holder, const std::map<int, std::string>& slurm, int shard) {
  if (!holder.empty()) return "running (pid " + holder + ")";
  if (complete) return "finished";
  const auto it = slurm.find(shard);
  if (it != slurm.end()) {
    if (it->second == "PENDING") return "queued";
    if (it->second == "RUNNING" || it->second == "CONFIGURING") return "starting";
    return "incomplete (" + Lower(it->second) + ")";
  }
  return "incomplete";
}

std::string FailureList(const std::map<std::string, int>& failures) {
  std::string out;
  for (const auto& [reason, count] : failures) out += (out.empty() ? "" : " ") + reason + ":" + std::to_string(count);
  return out.empty() ? "-" : out;
}

void SweepStatus(const std::string& out, const SlurmSubmission& job) {
  benchmark::SweepOptions o = SweepOptionsFromArguments(job.arguments);
  o.shard_count = job.shards;
  o.runner.out_dir = out;  // the folder asked about, wherever it is mounted here
  std::vector<std::string> warnings;
  const std::vector<benchmark::ShardProgress> shards = benchmark::SurveySweep(o, &warnings);
  for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  const std::map<int, std::string> slurm = ArrayTaskStates(job.job_id);
  std::printf("sweep %s with %s in %s: %d shards; last submitted as job %s (array %s)\n", o.protocol.name.c_str(),
              (o.runner.method.empty() ? o.runner.policy : o.runner.method).c_str(), out.c_str(), job.shards,
              job.job_id.c_str(), job.array.c_str());
  std::printf("%-7s %-15s %-9s %-24s %s\n", "shard", "done/expected", "successes", "failures", "state");
  int planned = 0, recorded = 0, successes = 0, crashed = 0, complete = 0;
  for (const benchmark::ShardProgress& s : shards) {
    const std::string holder =
        benchmark::RecordsFileHolder(out + "/" + benchmark::RecordsFileName(s.shard, job.shards));
    std::string state = ShardState(s.recorded == s.planned, holder, slurm, s.shard);
    if (s.crashed > 0) state += ", " + std::to_string(s.crashed) + " worker_crashed to rerun";
    const std::string done = std::to_string(s.recorded) + "/" + std::to_string(s.planned);
    std::printf("%-7d %-15s %-9d %-24s %s\n", s.shard, done.c_str(), s.successes, FailureList(s.failures).c_str(),
                state.c_str());
    planned += s.planned;
    recorded += s.recorded;
    successes += s.successes;
    crashed += s.crashed;
    complete += s.recorded == s.planned;
  }
  std::printf("all     %d/%d episodes, %d successes; %d of %d shards finished%s\n", recorded, planned, successes,
              complete, job.shards,
              complete == job.shards ? "" : " (submitting the same sweep again runs what is missing)");
  if (crashed > 0) std::printf("        %d episodes' workers crashed: they run again on resubmission\n", crashed);
}

void DemosStatus(const std::string& out, const SlurmSubmission& job) {
  const DemosPlan plan = DemosPlanFromArguments(job.arguments);
  const std::string dir = out + "/" + plan.task + "/" + plan.split;
  const std::map<int, std::string> slurm = ArrayTaskStates(job.job_id);
  std::printf("demos in %s: %d episodes in %d shards; last submitted as job %s (array %s)\n", dir.c_str(),
              plan.episodes, job.shards, job.job_id.c_str(), job.array.c_str());
  std::printf("%-7s %-15s %s\n", "shard", "done/expected", "state");
  int total = 0, complete = 0;
  for (int shard = 0; shard < job.shards; ++shard) {
    int expected = 0, done = 0;
    for (int k = shard; k < plan.episodes; k += job.shards, ++expected) {
      done += fs::exists(dir + "/episode" + std::to_string(k) + ".h5");
    }
    const std::string count = std::to_string(done) + "/" + std::to_string(expected);
    std::printf("%-7d %-15s %s\n", shard, count.c_str(), ShardState(done == expected, "", slurm, shard).c_str());
    total += done;
    complete += done == expected;
  }
  std::printf("all     %d/%d demos; %d of %d shards finished (an episode whose expert failed has no file)\n", total,
              plan.episodes, complete, job.shards);
}

// Records files without a submission: what each holds, and whether a sweep is writing it.
void RecordsStatus(const std::string& out) {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.starts_with("records-") && name.ends_with(".jsonl")) files.push_back(name);
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw std::invalid_argument(out + " holds no records-*.jsonl and no Slurm submission");
  std::printf("%s: no Slurm submission recorded (OUT/slurm/submissions.jsonl), so the planned counts are unknown\n",
              out.c_str());
  std::printf("%-24s %-8s %-9s %-24s %s\n", "records file", "episodes", "successes", "failures", "state");
  for (const std::string& name : files) {
    const benchmark::RecordSet set = benchmark::ReadRecords({out + "/" + name});
    for (const std::string& w : set.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    int successes = 0;
    std::map<std::string, int> failures;
    for (const benchmark::EpisodeRecord& r : set.records) {
      successes += r.success;
      if (r.failure != benchmark::Failure::kNone) ++failures[benchmark::FailureName(r.failure)];
    }
    const std::string holder = benchmark::RecordsFileHolder(out + "/" + name);
    std::printf("%-24s %-8zu %-9d %-24s %s\n", name.c_str(), set.records.size(), successes,
                FailureList(failures).c_str(),
                holder.empty() ? "not running" : ("running (pid " + holder + ")").c_str());
  }
}

void RunStatus(const std::string& out_given) {
  if (!fs::is_directory(out_given)) throw std::invalid_argument("status: '" + out_given + "' is not a folder");
  const std::string out = fs::absolute(out_given).lexically_normal().string();
  const std::vector<SlurmSubmission> submissions = ReadSlurmSubmissions(out);
  if (submissions.empty()) {
    RecordsStatus(out);
    return;
  }
  const SlurmSubmission& last = submissions.back();
  // The submission's relative paths (a protocol file, a checkpoint) start where it was made.
  if (!last.cwd.empty() && fs::is_directory(last.cwd)) fs::current_path(last.cwd);
  if (last.command == "sweep") {
    SweepStatus(out, last);
  } else if (last.command == "demos") {
    DemosStatus(out, last);
  } else {
    throw std::runtime_error(out + "/slurm/submissions.jsonl: unknown command '" + last.command + "'");
  }
}

}  // namespace

void AddStatusCommand(CLI::App& app) {
  auto out = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "status", "Per-shard progress of the sweep or demos submitted into a folder with --slurm (or of its records)");
  cmd->add_option("OUT", *out, "The sweep's (or demos') --out folder")->required();
  cmd->callback([out] { RunStatus(*out); });
}

}  // namespace mjbench::cli
