#include "benchmark/sweep.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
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
#include <map>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::benchmark {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

json SpecToJson(const EpisodeSpec& s) {
  return {{"protocol", s.protocol}, {"setting", s.setting},   {"perturbations", s.perturbations},
          {"task", s.task},         {"variation", s.variation}, {"episode", s.episode},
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
      if (!WriteAll(result_fd, json{{"record", ToJson(r)}, {"retire", retire}}.dump(-1, ' ', false, json::error_handler_t::replace) + "\n")) ::_exit(1);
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
  int job = -1;        // index into the pending list, -1 when idle
  std::string task;    // the task whose world it holds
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
  if (WIFSIGNALED(status)) return "killed by signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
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
  std::vector<EpisodeSpec> plan;
  size_t position = 0;
  for (const std::string& task : protocol.tasks) {
    for (const Setting& setting : protocol.settings) {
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
  EpisodeRecord r;
  r.method = runner.method.empty() ? runner.policy : runner.method;
  r.policy_options = runner.policy_options;
  r.protocol = spec.protocol;
  r.setting = spec.setting;
  r.variation_mode = spec.variation >= 0 ? "fixed" : "all";
  r.variation = spec.variation;
  r.base_seed = spec.base_seed;
  r.task = spec.task;
  r.seed_index = spec.seed_index;
  r.episode = spec.episode;
  return RecordKey(r);
}

SweepSummary RunSweep(SweepOptions o) {
  const Clock::time_point start = Clock::now();
  RequireRegisteredTasks(o.protocol);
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
  const std::string& dir = ro.out_dir;
  { EpisodeRunner check(ro); }  // unknown policies and options fail here, before any fork
  if (!ro.checkpoint.empty()) {
    const int seeds_to_check = o.seeds > 0 ? o.seeds : o.protocol.seeds;
    for (int s = 0; s < seeds_to_check; ++s) {
      const std::string c = CheckpointForSeed(ro.checkpoint, s);
      if (!std::filesystem::is_regular_file(c)) throw std::invalid_argument("checkpoint " + c + " does not exist");
    }
  }

  SweepSummary summary;
  std::filesystem::create_directories(dir);
  RecordSet existing = ReadRecords({dir});
  summary.warnings = existing.warnings;
  for (const std::string& w : existing.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  std::set<std::string> done;
  for (const EpisodeRecord& r : existing.records) done.insert(RecordKey(r));

  const std::vector<EpisodeSpec> plan =
      PlanEpisodes(o.protocol, o.seeds > 0 ? o.seeds : o.protocol.seeds, o.episodes > 0 ? o.episodes : o.protocol.eval_episodes,
                   o.base_seed, o.shard_index, o.shard_count);
  summary.planned = static_cast<int>(plan.size());
  // Pending episodes per task, in plan order.
  std::vector<std::string> task_order;
  std::map<std::string, std::deque<EpisodeSpec>> pending;
  int total_pending = 0;
  for (const EpisodeSpec& s : plan) {
    if (done.count(SpecKey(ro, s))) {
      ++summary.already_done;
      continue;
    }
    if (!pending.count(s.task)) task_order.push_back(s.task);
    pending[s.task].push_back(s);
    ++total_pending;
  }
  RecordWriter writer(dir + "/" + RecordsFileName(o.shard_index, o.shard_count));
  if (total_pending == 0) {
    if (o.progress) {
      std::fprintf(stderr, "%s: all %d episodes already recorded in %s\n", o.protocol.name.c_str(), summary.planned,
                   dir.c_str());
    }
    summary.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
    return summary;
  }

  // A worker that dies mid-episode must not kill us with SIGPIPE.
  struct sigaction ignore {}, previous {};
  ignore.sa_handler = SIG_IGN;
  ::sigaction(SIGPIPE, &ignore, &previous);

  std::vector<Worker> workers;
  std::vector<EpisodeSpec> in_flight;  // by worker slot
  const int n_workers = std::min(o.workers, total_pending);
  int deaths_without_progress = 0;
  auto kill_all = [&] {
    for (Worker& w : workers) {
      if (w.pid > 0) {
        ::kill(w.pid, SIGKILL);
        ::waitpid(w.pid, nullptr, 0);
        ::close(w.job_fd);
        ::close(w.result_fd);
        w.pid = -1;
      }
    }
  };
  try {
    for (int i = 0; i < n_workers; ++i) workers.push_back(Spawn(ro));
    in_flight.resize(workers.size());
    const bool tty = ::isatty(2);
    Clock::time_point last_progress = Clock::now();
    int finished = 0;
    auto progress = [&](bool force) {
      if (!o.progress) return;
      const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
      if (!tty && !force && std::chrono::duration<double>(Clock::now() - last_progress).count() < 10) return;
      last_progress = Clock::now();
      const int remaining = total_pending - finished;
      const std::string eta = finished > 0 ? Duration(elapsed / finished * remaining) : "?";
      std::fprintf(stderr, "%s%s: %d/%d episodes, %d successes, %.1f episodes/min, elapsed %s, ETA %s%s",
                   tty ? "\r" : "", o.protocol.name.c_str(), summary.already_done + finished, summary.planned,
                   summary.successes, elapsed > 0 ? 60.0 * finished / elapsed : 0.0, Duration(elapsed).c_str(),
                   eta.c_str(), tty ? "   " : "\n");
    };

    // Next episode for a worker: its own task first, then a task nobody works on, then the
    // task with the most episodes left.
    auto next_for = [&](const Worker& w) -> std::string {
      if (pending.count(w.task) && !pending[w.task].empty()) return w.task;
      std::set<std::string> busy;
      for (const Worker& other : workers) {
        if (other.pid > 0 && other.job >= 0) busy.insert(other.task);
      }
      std::string best;
      for (const std::string& t : task_order) {
        if (pending[t].empty()) continue;
        if (!busy.count(t)) return t;
        if (best.empty() || pending[t].size() > pending[best].size()) best = t;
      }
      return best;
    };
    int queued = total_pending;
    auto assign = [&](size_t slot) {
      Worker& w = workers[slot];
      if (w.pid <= 0 || w.job >= 0 || w.retiring || queued == 0) return;
      const std::string task = next_for(w);
      EpisodeSpec spec = pending[task].front();
      pending[task].pop_front();
      --queued;
      w.job = 1;
      w.task = task;
      in_flight[slot] = spec;
      // A dead worker shows up as EOF on its results pipe; the episode is handled there.
      WriteAll(w.job_fd, SpecToJson(spec).dump() + "\n");
    };
    auto record = [&](const EpisodeRecord& r) {
      writer.Append(r);
      ++finished;
      ++summary.run;
      if (r.success) ++summary.successes;
      if (!r.failure.empty()) ++summary.failures[r.failure];
      progress(false);
    };

    for (size_t i = 0; i < workers.size(); ++i) assign(i);
    progress(true);
    while (finished < total_pending) {
      std::vector<pollfd> fds;
      std::vector<size_t> slots;
      for (size_t i = 0; i < workers.size(); ++i) {
        if (workers[i].pid > 0) {
          fds.push_back({workers[i].result_fd, POLLIN, 0});
          slots.push_back(i);
        }
      }
      if (fds.empty()) throw std::runtime_error("no worker left with episodes still to run");
      const int ready = ::poll(fds.data(), fds.size(), 1000);
      if (ready < 0 && errno != EINTR) throw std::runtime_error(std::string("poll: ") + std::strerror(errno));
      progress(false);
      for (size_t f = 0; f < fds.size(); ++f) {
        if (!(fds[f].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        const size_t slot = slots[f];
        Worker& w = workers[slot];
        char buf[65536];
        const ssize_t n = ::read(w.result_fd, buf, sizeof buf);
        if (n < 0 && errno == EINTR) continue;
        if (n > 0) {
          w.buffer.append(buf, static_cast<size_t>(n));
          for (size_t eol = w.buffer.find('\n'); eol != std::string::npos; eol = w.buffer.find('\n')) {
            const std::string line = w.buffer.substr(0, eol);
            w.buffer.erase(0, eol + 1);
            const json j = json::parse(line);
            if (j.contains("fatal")) throw SetupError(j.at("fatal").get<std::string>());
            record(RecordFromJson(j.at("record")));
            w.job = -1;
            w.retiring = j.value("retire", false);
            deaths_without_progress = 0;
          }
          if (!w.retiring) assign(slot);
          continue;
        }
        // EOF: the worker ended. Its episode in flight, if any, is recorded as a crash.
        int status = 0;
        ::waitpid(w.pid, &status, 0);
        ::close(w.job_fd);
        ::close(w.result_fd);
        w.pid = -1;
        const bool clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        if (w.job >= 0) {
          const EpisodeSpec& spec = in_flight[slot];
          EpisodeRecord r;
          r.method = ro.method;
          r.policy = ro.policy;
          r.policy_options = ro.policy_options;
          r.checkpoint = CheckpointForSeed(ro.checkpoint, spec.seed_index);
          r.protocol = spec.protocol;
          r.setting = spec.setting;
          r.perturbations = spec.perturbations;
          r.task = spec.task;
          r.variation_mode = spec.variation >= 0 ? "fixed" : "all";
          r.seed = tasks::EpisodeSeed(spec.task, tasks::Split::kTest, static_cast<uint64_t>(spec.episode), spec.base_seed);
          r.variation = spec.variation >= 0 ? spec.variation
                                            : tasks::VariationForSeed(r.seed, tasks::MakeTask(spec.task)->variation_count());
          r.episode = spec.episode;
          r.base_seed = spec.base_seed;
          r.seed_index = spec.seed_index;
          r.episode_length = ro.episode_length;
          r.failure = "worker_crashed";
          r.failure_detail = "worker " + ExitDescription(status);
          ++summary.worker_crashes;
          if (o.progress) std::fprintf(stderr, "\nworker %d %s during %s episode %d\n", static_cast<int>(w.pid),
                                       ExitDescription(status).c_str(), spec.task.c_str(), spec.episode);
          record(r);
          w.job = -1;
        } else if (!clean && ++deaths_without_progress > 3) {
          throw std::runtime_error("workers keep dying before finishing an episode (last " + ExitDescription(status) + ")");
        }
        if (queued > 0) {
          workers[slot] = Spawn(ro);
          assign(slot);
        }
      }
    }
    progress(true);
    if (o.progress && tty) std::fprintf(stderr, "\n");
  } catch (...) {
    kill_all();
    ::sigaction(SIGPIPE, &previous, nullptr);
    throw;
  }
  // Idle workers see EOF on their job pipes and exit.
  for (Worker& w : workers) {
    if (w.pid > 0) {
      ::close(w.job_fd);
      ::waitpid(w.pid, nullptr, 0);
      ::close(w.result_fd);
      w.pid = -1;
    }
  }
  ::sigaction(SIGPIPE, &previous, nullptr);
  summary.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  return summary;
}

}  // namespace mjbench::benchmark
