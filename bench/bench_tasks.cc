// Expert demonstrations per task: success over seeded test episodes and demos per minute per core
// (all four policy cameras recorded at keyframes). Prints figures; asserts nothing.
//
//   bench_tasks [episodes=25] [task ...]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "sim/renderer.h"
#include "tasks/demo.h"
#include "tasks/registry.h"

using namespace mjbench;

int main(int argc, char** argv) {
  const int episodes = argc > 1 ? std::atoi(argv[1]) : 25;
  std::vector<std::string> names;
  for (int i = 2; i < argc; ++i) names.push_back(argv[i]);
  if (names.empty()) names = tasks::TaskNames();
  std::printf("%-30s %9s %9s %10s %12s %10s\n", "task", "solved", "attempts", "keyframes", "demos/min", "s/demo");
  double total_rate = 0;
  int counted = 0;
  for (const std::string& name : names) {
    tasks::TaskWorld world(tasks::MakeTask(name));
    sim::Renderer renderer(world.scene());
    int solved = 0, attempts = 0;
    size_t keyframes = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < episodes; ++k) {
      const uint64_t seed = tasks::EpisodeSeed(name, tasks::Split::kTest, static_cast<uint64_t>(k));
      const int variation = tasks::VariationForSeed(seed, world.task().variation_count());
      tasks::Demo demo;
      // One attempt: the expert's own success rate, without RLBench's retries on new placements.
      const tasks::DemoAttempt a =
          tasks::RecordExpertDemo(world, renderer, variation, seed, tasks::Split::kTest, &demo, 1);
      attempts += a.attempts;
      if (a.success) {
        ++solved;
        keyframes += demo.actions.size();
      } else {
        std::printf("  %s episode %d (variation %d) failed: %s\n", name.c_str(), k, variation, a.failure.c_str());
      }
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double rate = 60.0 * solved / s;
    total_rate += rate;
    ++counted;
    std::printf("%-30s %5d/%-3d %9d %10.1f %12.1f %10.2f\n", name.c_str(), solved, episodes, attempts,
                solved ? static_cast<double>(keyframes) / solved : 0.0, rate, solved ? s / solved : 0.0);
    std::fflush(stdout);
  }
  std::printf("mean demos per minute per core over %d tasks: %.1f\n", counted, counted ? total_rate / counted : 0.0);
  return 0;
}
