// Oracle sweep throughput: episodes per minute with 1 and 2 worker processes on the registered
// tasks of multi_task_18, and the extrapolated time of the full oracle sweep (18 tasks x 25
// episodes = 450). Prints figures and the load average; asserts nothing.
//
//   bench_sweep [episodes_per_task=6] [max_workers=2]
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "benchmark/protocol.h"
#include "benchmark/record.h"
#include "benchmark/sweep.h"
#include "tasks/registry.h"

using namespace mjbench;

namespace {

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

// CPU seconds used by finished child processes (the workers) so far.
double ChildCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace

int main(int argc, char** argv) {
  const int episodes = argc > 1 ? std::atoi(argv[1]) : 6;
  const int max_workers = argc > 2 ? std::atoi(argv[2]) : 2;
  benchmark::Protocol full = benchmark::LoadProtocol("multi_task_18");
  benchmark::Protocol p = full;
  p.tasks.clear();
  for (const std::string& t : full.tasks) {
    if (tasks::HasTask(t)) p.tasks.push_back(t);
  }
  std::printf(
      "mjbench sweep benchmark: oracle on the %zu registered of multi_task_18's %zu tasks, %d episodes each, "
      "%ld cores online\n",
      p.tasks.size(), full.tasks.size(), episodes, sysconf(_SC_NPROCESSORS_ONLN));
  if (p.tasks.empty()) return 0;
  std::printf("load average before: %s\n", LoadAverage().c_str());
  const std::string root = "/tmp/mjbench_bench_sweep_" + std::to_string(::getpid());
  double rate1 = 0;
  for (int workers = 1; workers <= max_workers; ++workers) {
    benchmark::SweepOptions o;
    o.protocol = p;
    o.seeds = 1;
    o.episodes = episodes;
    o.workers = workers;
    o.progress = false;
    o.runner.policy = "oracle";
    o.runner.out_dir = root + "/w" + std::to_string(workers);
    std::filesystem::remove_all(o.runner.out_dir);
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = ChildCpuSeconds();
    const benchmark::SweepSummary s = benchmark::RunSweep(o);
    const double cpu = ChildCpuSeconds() - cpu0;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double rate = 60.0 * s.run / wall;
    if (workers == 1) rate1 = rate;
    // Per-task cost from the records (wall time per episode, set-up included), for the extrapolation.
    std::map<std::string, std::pair<double, int>> per_task;
    for (const auto& r : benchmark::ReadRecords({o.runner.out_dir}).records) {
      per_task[r.task].first += r.timings.wall_s;
      ++per_task[r.task].second;
    }
    // Every registered task ran `episodes` episodes, so scaling the wall time by 25 / episodes gives
    // the registered sweep, and by 18 / registered the full one (unregistered tasks assumed to cost
    // the registered ones' mean). Scene set-up amortises better at 25: a slight overestimate.
    const double registered_min = wall * 25.0 / episodes / 60.0;
    const double full_min =
        registered_min * static_cast<double>(full.tasks.size()) / static_cast<double>(p.tasks.size());
    std::printf("%d worker(s): %d episodes in %.1f s = %.1f episodes/min (%d successes)%s\n", workers, s.run, wall,
                rate, s.successes,
                workers > 1 ? (", " + std::to_string(rate / rate1).substr(0, 4) + "x one worker").c_str() : "");
    // Cores the workers actually got: below the worker count when others load the machine.
    std::printf("  workers' CPU time: %.2f s per episode; %.2f cores busy on average\n", cpu / s.run, cpu / wall);
    std::printf(
        "  extrapolated oracle sweep at 25 episodes: %zu registered tasks %.1f min; all 18 tasks (450 episodes) "
        "%.1f min\n",
        p.tasks.size(), registered_min, full_min);
    for (const auto& [task, v] : per_task) {
      std::printf("    %-30s %.2f s/episode (one worker's wall time)\n", task.c_str(), v.first / v.second);
    }
    std::fflush(stdout);
  }
  std::printf("load average after: %s\n", LoadAverage().c_str());
  std::filesystem::remove_all(root);
  return 0;
}
