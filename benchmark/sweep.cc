#include "benchmark/sweep.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "benchmark/checkpoint_hash.h"
#include "perturbations/factor.h"
#include "perturbations/factors.h"
#include "results/output_file.h"
#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::benchmark {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

json SpecToJson(const EpisodeSpec& s) {
  return {{"protocol", s.protocol},   {"setting", s.setting},      {"perturbations", s.perturbations},
          {"task", s.task},           {"variation", s.variation},  {"episode", s.episode},
          {"base_seed", s.base_seed}, {"seed_index", s.seed_index}};
}

EpisodeSpec SpecFromJson(const json& j) {
  EpisodeSpec s;
  s.protocol = j.at("protocol").get<std::string>();
  s.setting = j.at("setting").get<std::string>();
  s.perturbations = j.at("perturbations").get<std::vector<std::string>>();
  s.task = j.at("task").get<std::string>();
  s.variation = j.at("variation").get<int>();
  s.episode = j.at("episode").get<int>();
  s.base_seed = j.at("base_seed").get<uint64_t>();
  s.seed_index = j.at("seed_index").get<int>();
  return s;
}

bool WriteAll(int fd, const std::string& data) {
  size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

// Closes every descriptor above stderr except the two a worker keeps.
void CloseOtherDescriptors(int keep_a, int keep_b) {
  const int lo = std::min(keep_a, keep_b), hi = std::max(keep_a, keep_b);
  auto close_range_ = [](int from, int to) {
    if (from > to) return;
    if (::close_range(static_cast<unsigned>(from), static_cast<unsigned>(to), 0) == 0) return;
    for (int fd = from; fd <= std::min(to, 4096); ++fd) ::close(fd);
  };
  close_range_(3, lo - 1);
  close_range_(lo + 1, hi - 1);
  close_range_(hi + 1, 0x7FFFFFFF);
}

// The worker process: reads episode specs, runs them, writes records. Never returns.
[[noreturn]] void WorkerMain(const RunnerOptions& options, int job_fd, int result_fd, pid_t parent) {
  CloseOtherDescriptors(job_fd, result_fd);
  std::FILE* in = ::fdopen(job_fd, "r");
  if (!in) ::_exit(4);
  char* line = nullptr;
  size_t capacity = 0;
  try {
    EpisodeRunner runner(options);
    while (::getline(&line, &capacity, in) > 0) {
      if (::getppid() != parent) ::_exit(1);
      const EpisodeRecord r = runner.Run(SpecFromJson(json::parse(line)));
      // A policy call that overran still runs on its thread: retire, a new process takes over.
      const bool retire = runner.abandoned_calls() > 0;
      if (!WriteAll(result_fd, json{{"record", ToJson(r)}, {"retire", retire}}.dump(-1, ' ', false,
                                                                                    json::error_handler_t::replace) +
                                   "\n"))
        ::_exit(1);
      if (retire) ::_exit(0);
    }
  } catch (const std::exception& e) {
    WriteAll(result_fd, json{{"fatal", e.what()}}.dump(-1, ' ', false, json::error_handler_t::replace) + "\n");
    ::_exit(3);
  }
  ::_exit(0);
}

struct Worker {
  pid_t pid = -1;
  int job_fd = -1;     // main writes specs
  int result_fd = -1;  // main reads records
  std::string buffer;
  int job = -1;           // index into the pending list, -1 when idle
  std::string task;       // the task whose world it holds
  bool retiring = false;  // said it exits after its last record
};

Worker Spawn(const RunnerOptions& options) {
  int jobs[2], results[2];
  if (::pipe2(jobs, O_CLOEXEC) != 0 || ::pipe2(results, O_CLOEXEC) != 0) {
    throw std::runtime_error(std::string("cannot create worker pipes: ") + std::strerror(errno));
  }
  std::fflush(nullptr);  // the child must not flush the parent's buffered output again
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("cannot fork a worker: ") + std::strerror(errno));
  if (pid == 0) {
    // Die with the main process, and if it already died before prctl, leave now.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(1);
    ::signal(SIGPIPE, SIG_DFL);
    ::close(jobs[1]);
    ::close(results[0]);
    WorkerMain(options, jobs[0], results[1], parent);
  }
  ::close(jobs[0]);
  ::close(results[1]);
  Worker w;
  w.pid = pid;
  w.job_fd = jobs[1];
  w.result_fd = results[0];
  return w;
}

std::string ExitDescription(int status) {
  if (WIFSIGNALED(status))
    return "killed by signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  return "ended";
}

std::string Duration(double s) {
  char buf[32];
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s) / 3600, (static_cast<int>(s) / 60) % 60);
  }
  return buf;
}

}  // namespace

std::pair<int, int> ParseShard(const std::string& text) {
  const size_t slash = text.find('/');
  int i = -1, n = -1;
  try {
    size_t a = 0, b = 0;
    if (slash != std::string::npos) {
      i = std::stoi(text.substr(0, slash), &a);
      n = std::stoi(text.substr(slash + 1), &b);
      if (a != slash || b != text.size() - slash - 1) i = n = -1;
    }
  } catch (const std::exception&) {
    i = n = -1;
  }
  if (n < 1 || i < 0 || i >= n) throw std::invalid_argument("--shard '" + text + "': expected I/N with 0 <= I < N");
  return {i, n};
}

std::vector<EpisodeSpec> PlanEpisodes(const Protocol& protocol, int seeds, int episodes, uint64_t base_seed,
                                      int shard_index, int shard_count) {
  // A plan is held in memory: refuse one that cannot be (a mistyped --episodes or --seeds)
  // before allocating it.
  const double planned = static_cast<double>(protocol.tasks.size()) * static_cast<double>(protocol.settings.size()) *
                         std::max(seeds, 0) * std::max(episodes, 0) / std::max(shard_count, 1);
  if (planned > kMaxPlannedEpisodes) {
    throw std::invalid_argument("the plan has " + std::to_string(static_cast<long long>(planned)) +
                                " episodes (tasks x settings x seeds x episodes per shard); at most " +
                                std::to_string(kMaxPlannedEpisodes) + " are allowed");
  }
  std::vector<EpisodeSpec> plan;
  size_t position = 0;
  for (const std::string& task : protocol.tasks) {
    const std::unique_ptr<tasks::Task> definition = tasks::MakeTask(task);
    for (const Setting& setting : protocol.settings) {
      if (!perturbations::FactorsApply(setting.perturbations, *definition)) continue;
      for (int s = 0; s < seeds; ++s) {
        for (int k = 0; k < episodes; ++k, ++position) {
          if (static_cast<int>(position % static_cast<size_t>(shard_count)) != shard_index) continue;
          EpisodeSpec e;
          e.protocol = protocol.name;
          e.setting = setting.name;
          e.perturbations = setting.perturbations;
          e.task = task;
          e.variation = setting.variation;
          e.episode = k;
          e.base_seed = base_seed;
          e.seed_index = s;
          plan.push_back(e);
        }
      }
    }
  }
  return plan;
}

std::string SpecKey(const RunnerOptions& runner, const EpisodeSpec& spec) {
  return RecordKey(PlannedRecord(runner, spec));
}

namespace {

// Checks the protocol and the shard and completes the runner's options from the protocol.
void CompleteOptions(SweepOptions& o, SweepSummary& summary) {
  if (o.registered_only) {
    summary.skipped_tasks = UnregisteredTasks(o.protocol);
    std::erase_if(o.protocol.tasks, [](const std::string& t) { return !tasks::HasTask(t); });
    if (o.protocol.tasks.empty()) {
      throw std::invalid_argument("protocol " + o.protocol.name + " names no registered task (registered: " +
                                  perturbations::JoinNames(tasks::TaskNames()) + ")");
    }
  }
  RequireRegisteredTasks(o.protocol);
  // Every factor a setting applies must exist before the first episode: a sweep never records a
  // perturbed setting unperturbed, nor stops half-way on it.
  for (const std::string& task : o.protocol.tasks) {
    const std::unique_ptr<tasks::Task> definition = tasks::MakeTask(task);
    for (const Setting& setting : o.protocol.settings) {
      if (setting.variation >= definition->variation_count()) {
        throw std::invalid_argument("protocol " + o.protocol.name + ", setting '" + setting.name + "': variation " +
                                    std::to_string(setting.variation) + " of task " + task +
                                    " is out of range; expected 0.." +
                                    std::to_string(definition->variation_count() - 1) + " or \"all\"");
      }
      if (!perturbations::FactorsApply(setting.perturbations, *definition)) {
        summary.skipped_settings.push_back(task + ": " + setting.name);
        continue;
      }
      try {
        perturbations::MakeModifiers(setting.perturbations, *definition);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("protocol " + o.protocol.name + ", setting " + setting.name + " on " + task + ": " +
                                    e.what());
      }
    }
  }
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count) {
    throw std::invalid_argument("shard " + std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count) +
                                " is invalid");
  }
  if (o.workers < 1) throw std::invalid_argument("--workers must be at least 1");
  RunnerOptions& ro = o.runner;
  if (ro.method.empty()) ro.method = ro.policy;
  ro.episode_length = o.protocol.episode_length;
  ro.cameras = o.protocol.cameras;
  ro.observation = o.protocol.observation;
  ro.image_size = o.protocol.image_size;
  ro.scene_bounds = o.protocol.scene_bounds;
}

// CompleteOptions, then the policy: unknown policies and options, and missing checkpoints, fail
// here, before any fork.
void PrepareOptions(SweepOptions& o, SweepSummary& summary) {
  CompleteOptions(o, summary);
  const RunnerOptions& ro = o.runner;
  { EpisodeRunner check(ro); }
  if (!ro.checkpoint.empty()) {
    const int seeds_to_check = o.seeds > 0 ? o.seeds : o.protocol.seeds;
    for (int s = 0; s < seeds_to_check; ++s) {
      const std::string c = CheckpointForSeed(ro.checkpoint, s);
      if (!std::filesystem::is_regular_file(c)) throw std::invalid_argument("checkpoint " + c + " does not exist");
    }
  }
}

// The lock of one records file, held while a sweep writes it: FILE.lock, flock'd, holding the pid
// of the sweep that holds it. Two sweeps of one shard into one folder would both run every
// episode the folder lacks; shards of one sweep write files of their own and run side by side
// (a Slurm job array into one folder). The kernel drops a flock when its process dies (kill -9
// included), so a lock file left behind blocks nothing. Workers inherit the descriptor across fork
// and close it; the lock stays with the main process.
class RecordsLock {
 public:
  // Takes the lock; when another process holds it, throws (must_lock) or stays unlocked.
  RecordsLock(const std::string& records_file, bool must_lock) : path_(records_file + ".lock") {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw results::FileError("open the lock file", path_);
    // Others take a shard's lock for a moment without running it (SetAsideCrashRecords in another
    // shard's sweep, RecordsFileHolder in `mjbench status`): a sweep finding it held tries again
    // for two seconds before it concludes that another sweep runs the shard.
    int error = 0;
    for (int attempts_left = must_lock ? 20 : 1;; ::usleep(100000)) {
      error = ::flock(fd_, LOCK_EX | LOCK_NB) == 0 ? 0 : errno;
      if (error != EWOULDBLOCK || --attempts_left == 0) break;
    }
    if (error != 0) {
      ::close(fd_);
      fd_ = -1;
      if (error != EWOULDBLOCK) throw results::FileError("lock", path_, error);
      if (!must_lock) return;
      std::string holder;
      std::getline(std::ifstream(path_), holder);
      if (holder.empty() || holder.find_first_not_of("0123456789") != std::string::npos) holder = "unknown";
      throw std::runtime_error("records file " + records_file + " is in use by another sweep (pid " + holder +
                               "); wait for it to end or choose another --out");
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
      error = errno;
      ::close(fd_);
      throw results::FileError("write", path_, error);
    }
  }
  ~RecordsLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool locked() const { return fd_ >= 0; }
  RecordsLock(const RecordsLock&) = delete;
  RecordsLock& operator=(const RecordsLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

// The planned episodes whose records are not in the folder yet, per task in plan order.
struct PendingEpisodes {
  std::vector<std::string> task_order;
  std::map<std::string, std::deque<EpisodeSpec>> by_task;
  int total = 0;
  std::set<std::string> crashed_keys;  // of those, the ones with a worker_crashed record
};

// Reads the records already in the folder (warning about bad lines) and plans what is left.
PendingEpisodes FindPendingEpisodes(const SweepOptions& o, SweepSummary& summary) {
  const std::string& dir = o.runner.out_dir;
  RecordSet existing = ReadRecords({dir});
  summary.warnings = existing.warnings;
  for (const std::string& w : existing.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  // A worker_crashed record is not a result: the worker was killed (by the OOM killer, a user, a
  // crash in the policy) and the episode never ended, so it is run again.
  std::map<std::string, const EpisodeRecord*> done;
  std::set<std::string> crashed;
  for (const EpisodeRecord& r : existing.records) {
    if (r.failure == Failure::kWorkerCrashed) {
      crashed.insert(RecordKey(r));
    } else {
      done.emplace(RecordKey(r), &r);
    }
  }
  // What this run's records would hold of the checkpoint, per seed index (hashed once each).
  std::map<int, std::string> checkpoint_hashes;
  auto planned_record = [&](const EpisodeSpec& s) {
    EpisodeRecord r = PlannedRecord(o.runner, s);
    if (!r.checkpoint.empty()) {
      auto it = checkpoint_hashes.find(s.seed_index);
      if (it == checkpoint_hashes.end())
        it = checkpoint_hashes.emplace(s.seed_index, CheckpointHash(r.checkpoint)).first;
      r.checkpoint_hash = it->second;
    }
    return r;
  };
  // Their byte hashes, which records from before archives were hashed by entry hold: read once
  // per checkpoint, not once per recorded episode.
  std::map<int, std::string> byte_hashes;
  auto byte_hash = [&](const EpisodeRecord& r) {
    auto it = byte_hashes.find(r.seed_index);
    if (it == byte_hashes.end()) it = byte_hashes.emplace(r.seed_index, FileHash(r.checkpoint)).first;
    return it->second;
  };
  std::set<std::string> differences;
  int differing = 0;

  const std::vector<EpisodeSpec> plan =
      PlanEpisodes(o.protocol, o.seeds > 0 ? o.seeds : o.protocol.seeds,
                   o.episodes > 0 ? o.episodes : o.protocol.eval_episodes, o.base_seed, o.shard_index, o.shard_count);
  summary.planned = static_cast<int>(plan.size());
  PendingEpisodes pending;
  for (const EpisodeSpec& s : plan) {
    const EpisodeRecord planned = planned_record(s);
    const std::string key = RecordKey(planned);
    if (const auto it = done.find(key); it != done.end()) {
      EpisodeRecord recorded_as_planned = planned;
      const EpisodeRecord& recorded = *it->second;
      // A record from before checkpoints were hashed by entry holds the file's byte hash.
      if (!recorded.checkpoint_hash.empty() && !planned.checkpoint_hash.empty() &&
          RecordedHashMatches(recorded.checkpoint_hash, planned.checkpoint_hash, [&] { return byte_hash(planned); })) {
        recorded_as_planned.checkpoint_hash = recorded.checkpoint_hash;
      }
      const std::vector<std::string> d = ResultConditionDifferences(recorded, recorded_as_planned);
      if (!d.empty()) {
        ++differing;
        differences.insert(d.begin(), d.end());
      }
      ++summary.already_done;
      continue;
    }
    if (crashed.count(key)) pending.crashed_keys.insert(key);
    if (!pending.by_task.count(s.task)) pending.task_order.push_back(s.task);
    pending.by_task[s.task].push_back(s);
    ++pending.total;
  }
  if (differing > 0) {
    // Skipping them would put another evaluation's results in this run's rows.
    std::string list;
    for (const std::string& d : differences) list += (list.empty() ? "" : "; ") + d;
    throw std::invalid_argument(std::to_string(differing) + " episode(s) recorded in " + dir +
                                " were evaluated differently from this run (" + list +
                                "): choose another --out, or --method NAME to record this run as a row of its own");
  }
  return pending;
}

// Moves the worker_crashed records of the episodes about to be run again out of the folder's
// records files into DIR/worker_crashes.jsonl, which keeps them for the record but which no reader
// of results reads (they read records-*.jsonl). Readers keep the first record of a key, so a crash
// record left in place would hide the retry's result from the tables and make every later resume
// run the episode once more. Each file is rewritten whole (written, synced, renamed), and the crash
// lines reach worker_crashes.jsonl, synced, before any file loses them: a kill at any point loses
// no record, at worst a crash line is in both places (and the episode is retried again).
// `own_file` is the sweep's records file (locked by it); another shard's file is rewritten only
// while no sweep writes it (its lock is free), else its crash records stay there for its own
// sweep to retry.
void SetAsideCrashRecords(const std::string& dir, const std::string& own_file, const std::set<std::string>& keys) {
  if (keys.empty()) return;
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.starts_with("records-") && name.ends_with(".jsonl")) {
      files.push_back(e.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  const std::string history = dir + "/worker_crashes.jsonl";
  for (const std::string& file : files) {
    std::optional<RecordsLock> other;
    if (std::filesystem::path(file) != std::filesystem::path(own_file)) {
      other.emplace(file, false);
      if (!other->locked()) continue;
    }
    std::ifstream in(file, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read records file " + file);
    const std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::string kept, moved;
    for (size_t start = 0; start < content.size();) {
      const size_t eol = content.find('\n', start);
      const size_t end = eol == std::string::npos ? content.size() : eol + 1;
      const std::string line = content.substr(start, end - start);
      start = end;
      bool crash = false;
      if (eol != std::string::npos) {  // a truncated last line stays for RecordWriter to cut off
        try {
          const EpisodeRecord r = RecordFromJson(json::parse(line));
          crash = r.failure == Failure::kWorkerCrashed && keys.count(RecordKey(r));
        } catch (const std::exception&) {
          // a corrupt line stays where it is, reported by ReadRecords
        }
      }
      (crash ? moved : kept) += line;
    }
    if (moved.empty()) continue;
    results::OutputFile out(history, results::OutputFile::Mode::kAppend);
    out.Write(moved);
    out.Sync();
    out.Close();
    results::WriteFileAtomically(file, kept);
  }
}

// The record of an episode whose worker died while running it.
EpisodeRecord CrashRecord(const RunnerOptions& ro, const EpisodeSpec& spec, int status) {
  EpisodeRecord r = PlannedRecord(ro, spec);
  DrawVariation(r, tasks::MakeTask(spec.task)->variation_count());
  r.failure = Failure::kWorkerCrashed;
  r.failure_detail = "worker " + ExitDescription(status);
  return r;
}

// The main process's side of a sweep: hands the pending episodes to worker processes, appends the
// records they send back, replaces workers that end, and reports progress.
class WorkerPool {
 public:
  WorkerPool(const SweepOptions& o, PendingEpisodes& pending, RecordWriter& writer, SweepSummary& summary,
             Clock::time_point start)
      : o_(o),
        ro_(o.runner),
        pending_(pending),
        writer_(writer),
        summary_(summary),
        start_(start),
        queued_(pending.total) {}

  // Runs every pending episode. On an exception the caller kills the workers (KillAll).
  void Run() {
    const int n_workers = std::min(o_.workers, pending_.total);
    for (int i = 0; i < n_workers; ++i) workers_.push_back(Spawn(ro_));
    in_flight_.resize(workers_.size());
    tty_ = ::isatty(2);
    last_progress_ = Clock::now();
    for (size_t i = 0; i < workers_.size(); ++i) Assign(i);
    Progress(true);
    while (finished_ < pending_.total) Poll();
    Progress(true);
    if (o_.progress && tty_) std::fprintf(stderr, "\n");
  }

  void KillAll() {
    for (Worker& w : workers_) {
      if (w.pid > 0) {
        ::kill(w.pid, SIGKILL);
        ::waitpid(w.pid, nullptr, 0);
        ::close(w.job_fd);
        ::close(w.result_fd);
        w.pid = -1;
      }
    }
  }

  // Idle workers see EOF on their job pipes and exit.
  void WaitForIdleWorkers() {
    for (Worker& w : workers_) {
      if (w.pid > 0) {
        ::close(w.job_fd);
        ::waitpid(w.pid, nullptr, 0);
        ::close(w.result_fd);
        w.pid = -1;
      }
    }
  }

 private:
  void Progress(bool force) {
    if (!o_.progress) return;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    if (!tty_ && !force && std::chrono::duration<double>(Clock::now() - last_progress_).count() < 10) return;
    last_progress_ = Clock::now();
    const int remaining = pending_.total - finished_;
    const std::string eta = finished_ > 0 ? Duration(elapsed / finished_ * remaining) : "?";
    std::fprintf(stderr, "%s%s: %d/%d episodes, %d successes, %.1f episodes/min, elapsed %s, ETA %s%s",
                 tty_ ? "\r" : "", o_.protocol.name.c_str(), summary_.already_done + finished_, summary_.planned,
                 summary_.successes, elapsed > 0 ? 60.0 * finished_ / elapsed : 0.0, Duration(elapsed).c_str(),
                 eta.c_str(), tty_ ? "   " : "\n");
  }

  // Next episode's task for a worker: its own task first, then a task nobody works on, then the
  // task with the most episodes left.
  std::string NextTaskFor(const Worker& w) {
    auto& by_task = pending_.by_task;
    if (by_task.count(w.task) && !by_task[w.task].empty()) return w.task;
    std::set<std::string> busy;
    for (const Worker& other : workers_) {
      if (other.pid > 0 && other.job >= 0) busy.insert(other.task);
    }
    std::string best;
    for (const std::string& t : pending_.task_order) {
      if (by_task[t].empty()) continue;
      if (!busy.count(t)) return t;
      if (best.empty() || by_task[t].size() > by_task[best].size()) best = t;
    }
    return best;
  }

  // Sends the next episode to an idle worker.
  void Assign(size_t slot) {
    Worker& w = workers_[slot];
    if (w.pid <= 0 || w.job >= 0 || w.retiring || queued_ == 0) return;
    const std::string task = NextTaskFor(w);
    EpisodeSpec spec = pending_.by_task[task].front();
    pending_.by_task[task].pop_front();
    --queued_;
    w.job = 1;
    w.task = task;
    in_flight_[slot] = spec;
    // A dead worker shows up as EOF on its results pipe; the episode is handled there.
    WriteAll(w.job_fd, SpecToJson(spec).dump() + "\n");
  }

  void Record(const EpisodeRecord& r) {
    writer_.Append(r);
    ++finished_;
    ++summary_.run;
    if (r.success) ++summary_.successes;
    if (r.failure != Failure::kNone) ++summary_.failures[FailureName(r.failure)];
    Progress(false);
  }

  // Waits up to a second for the workers' results and serves those that have some.
  void Poll() {
    std::vector<pollfd> fds;
    std::vector<size_t> slots;
    for (size_t i = 0; i < workers_.size(); ++i) {
      if (workers_[i].pid > 0) {
        fds.push_back({workers_[i].result_fd, POLLIN, 0});
        slots.push_back(i);
      }
    }
    if (fds.empty()) throw std::runtime_error("no worker left with episodes still to run");
    const int ready = ::poll(fds.data(), fds.size(), 1000);
    if (ready < 0 && errno != EINTR) throw std::runtime_error(std::string("poll: ") + std::strerror(errno));
    Progress(false);
    for (size_t f = 0; f < fds.size(); ++f) {
      if (fds[f].revents & (POLLIN | POLLHUP | POLLERR)) Serve(slots[f]);
    }
  }

  void Serve(size_t slot) {
    Worker& w = workers_[slot];
    char buf[65536];
    const ssize_t n = ::read(w.result_fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) return;
    if (n > 0) {
      TakeResults(slot, std::string(buf, static_cast<size_t>(n)));
    } else {
      WorkerEnded(slot);
    }
  }

  // Records every complete line a worker sent, then gives it its next episode.
  void TakeResults(size_t slot, const std::string& data) {
    Worker& w = workers_[slot];
    w.buffer.append(data);
    for (size_t eol = w.buffer.find('\n'); eol != std::string::npos; eol = w.buffer.find('\n')) {
      const std::string line = w.buffer.substr(0, eol);
      w.buffer.erase(0, eol + 1);
      const json j = json::parse(line);
      if (j.contains("fatal")) throw SetupError(j.at("fatal").get<std::string>());
      Record(RecordFromJson(j.at("record")));
      w.job = -1;
      w.retiring = j.value("retire", false);
      deaths_without_progress_ = 0;
    }
    if (!w.retiring) Assign(slot);
  }

  // EOF: the worker ended. Its episode in flight, if any, is recorded as a crash; a new worker
  // takes its place while episodes are queued.
  void WorkerEnded(size_t slot) {
    Worker& w = workers_[slot];
    int status = 0;
    ::waitpid(w.pid, &status, 0);
    ::close(w.job_fd);
    ::close(w.result_fd);
    const pid_t pid = w.pid;
    w.pid = -1;
    const bool clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (w.job >= 0) {
      const EpisodeSpec& spec = in_flight_[slot];
      const EpisodeRecord r = CrashRecord(ro_, spec, status);
      ++summary_.worker_crashes;
      if (o_.progress) {
        std::fprintf(stderr,
                     "\nworker %d %s during %s episode %d (seed index %d%s%s): recorded worker_crashed; a resume "
                     "runs it again\n",
                     static_cast<int>(pid), ExitDescription(status).c_str(), spec.task.c_str(), spec.episode,
                     spec.seed_index, spec.setting.empty() ? "" : ", setting ", spec.setting.c_str());
      }
      Record(r);
      w.job = -1;
    } else if (!clean && ++deaths_without_progress_ > 3) {
      throw std::runtime_error("workers keep dying before finishing an episode (last " + ExitDescription(status) + ")");
    }
    if (queued_ > 0) {
      workers_[slot] = Spawn(ro_);
      Assign(slot);
    }
  }

  const SweepOptions& o_;
  const RunnerOptions& ro_;
  PendingEpisodes& pending_;
  RecordWriter& writer_;
  SweepSummary& summary_;
  const Clock::time_point start_;
  std::vector<Worker> workers_;
  std::vector<EpisodeSpec> in_flight_;  // by worker slot
  int queued_ = 0;                      // pending episodes not handed out yet
  int finished_ = 0;
  int deaths_without_progress_ = 0;
  bool tty_ = false;
  Clock::time_point last_progress_;
};

// Runs the pending episodes on worker processes, ignoring SIGPIPE meanwhile (a worker that dies
// mid-episode must not kill us).
void RunOnWorkers(const SweepOptions& o, PendingEpisodes& pending, RecordWriter& writer, SweepSummary& summary,
                  Clock::time_point start) {
  struct sigaction ignore {
  }, previous{};
  ignore.sa_handler = SIG_IGN;
  ::sigaction(SIGPIPE, &ignore, &previous);
  WorkerPool pool(o, pending, writer, summary, start);
  try {
    pool.Run();
  } catch (...) {
    pool.KillAll();
    ::sigaction(SIGPIPE, &previous, nullptr);
    throw;
  }
  pool.WaitForIdleWorkers();
  ::sigaction(SIGPIPE, &previous, nullptr);
}

}  // namespace

std::vector<ShardProgress> SurveySweep(SweepOptions o, std::vector<std::string>* warnings) {
  SweepSummary summary;
  CompleteOptions(o, summary);
  // Records are read whatever their shard count: a folder resumed with other shards holds
  // episodes of this shard in another shard's file.
  std::map<std::string, const EpisodeRecord*> done;
  std::set<std::string> crashed;
  RecordSet existing;
  if (std::filesystem::is_directory(o.runner.out_dir)) existing = ReadRecords({o.runner.out_dir});
  if (warnings) *warnings = existing.warnings;
  for (const EpisodeRecord& r : existing.records) {
    if (r.failure == Failure::kWorkerCrashed) {
      crashed.insert(RecordKey(r));
    } else {
      done.emplace(RecordKey(r), &r);
    }
  }
  std::vector<ShardProgress> shards(static_cast<size_t>(o.shard_count));
  for (int i = 0; i < o.shard_count; ++i) shards[static_cast<size_t>(i)].shard = i;
  // The whole plan in order: the episode at position p belongs to shard p mod N (PlanEpisodes).
  const std::vector<EpisodeSpec> plan =
      PlanEpisodes(o.protocol, o.seeds > 0 ? o.seeds : o.protocol.seeds,
                   o.episodes > 0 ? o.episodes : o.protocol.eval_episodes, o.base_seed, 0, 1);
  for (size_t p = 0; p < plan.size(); ++p) {
    ShardProgress& s = shards[p % shards.size()];
    ++s.planned;
    const std::string key = SpecKey(o.runner, plan[p]);
    if (const auto it = done.find(key); it != done.end()) {
      ++s.recorded;
      if (it->second->success) ++s.successes;
      if (it->second->failure != Failure::kNone) ++s.failures[FailureName(it->second->failure)];
    } else if (crashed.count(key)) {
      ++s.crashed;
    }
  }
  return shards;
}

std::string RecordsFileHolder(const std::string& records_file) {
  const std::string path = records_file + ".lock";
  // Read-only: `mjbench status` may look at a folder it cannot write.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return "";
  std::string holder;
  if (::flock(fd, LOCK_SH | LOCK_NB) != 0) {
    if (errno == EWOULDBLOCK) {
      std::getline(std::ifstream(path), holder);
      if (holder.empty() || holder.find_first_not_of("0123456789") != std::string::npos) holder = "unknown";
    }
  }
  ::close(fd);  // drops the probe's lock, if it took one
  return holder;
}

SweepSummary RunSweep(SweepOptions o) {
  const Clock::time_point start = Clock::now();
  SweepSummary summary;
  PrepareOptions(o, summary);
  const std::string& dir = o.runner.out_dir;
  std::filesystem::create_directories(dir);
  const std::string records_file = dir + "/" + RecordsFileName(o.shard_index, o.shard_count);
  const RecordsLock lock(records_file, true);
  PendingEpisodes pending = FindPendingEpisodes(o, summary);
  summary.retried_crashes = static_cast<int>(pending.crashed_keys.size());
  if (!pending.crashed_keys.empty() && o.progress) {
    const size_t n = pending.crashed_keys.size();
    std::fprintf(stderr, "%s: running again %zu episode%s whose worker crashed (the crash record%s moved to %s)\n",
                 o.protocol.name.c_str(), n, n == 1 ? "" : "s", n == 1 ? " is" : "s are",
                 (dir + "/worker_crashes.jsonl").c_str());
  }
  SetAsideCrashRecords(dir, records_file, pending.crashed_keys);
  RecordWriter writer(records_file);
  if (pending.total == 0) {
    if (o.progress) {
      std::fprintf(stderr, "%s: all %d episodes already recorded in %s\n", o.protocol.name.c_str(), summary.planned,
                   dir.c_str());
    }
  } else {
    RunOnWorkers(o, pending, writer, summary, start);
  }
  summary.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  return summary;
}

}  // namespace mjbench::benchmark
