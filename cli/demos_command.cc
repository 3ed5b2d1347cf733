// mjbench demos: expert demonstrations through the planner, one HDF5 file per episode.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "sim/renderer.h"
#include "tasks/demo.h"
#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::cli {
namespace {

struct DemosArgs {
  std::string task;
  int episodes = 10;
  std::string variation = "all";
  std::string split = "train";
  uint64_t seed = 0;
  std::vector<std::string> cameras = sim::DefaultCameraNames();
  int size = 128;
  std::string out;
};

void RunDemos(const DemosArgs& args) {
  const tasks::Split split = tasks::ParseSplit(args.split);
  tasks::TaskWorldOptions options;
  options.scene.image_width = options.scene.image_height = args.size;
  tasks::TaskWorld world(tasks::MakeTask(args.task), options);
  const int n_var = world.task().variation_count();
  const int fixed_variation = ParseVariationFlag(args.variation, n_var);
  sim::RenderOptions render;
  render.cameras = args.cameras;
  sim::Renderer renderer(world.scene(), render);
  const std::string dir = args.out + "/" + args.task + "/" + args.split;
  std::filesystem::create_directories(dir);

  const auto start = std::chrono::steady_clock::now();
  int written = 0, failed = 0;
  for (int k = 0; k < args.episodes; ++k) {
    const uint64_t seed = tasks::EpisodeSeed(args.task, split, static_cast<uint64_t>(k), args.seed);
    const int variation = fixed_variation >= 0 ? fixed_variation : tasks::VariationForSeed(seed, n_var);
    const std::string path = dir + "/episode" + std::to_string(k) + ".h5";
    tasks::Demo demo;
    const tasks::DemoAttempt a = tasks::RecordExpertDemo(world, renderer, variation, seed, split, &demo);
    if (a.success) {
      tasks::WriteDemo(path, demo);
      ++written;
    } else {
      ++failed;
      std::fprintf(stderr, "\nepisode %d (variation %d): expert failed %d attempts: %s\n", k, variation, a.attempts,
                   a.failure.c_str());
    }
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double eta = elapsed / (k + 1) * (args.episodes - k - 1);
    std::fprintf(stderr, "\r%s: %d/%d episodes, %d written, %d failed, %.1f s elapsed, ETA %.1f s   ",
                 args.task.c_str(), k + 1, args.episodes, written, failed, elapsed, eta);
  }
  std::fprintf(stderr, "\n");
  std::printf("wrote %d demos of %s (%s split) to %s\n", written, args.task.c_str(), args.split.c_str(), dir.c_str());
}

}  // namespace

void AddDemosCommand(CLI::App& app) {
  auto args = std::make_shared<DemosArgs>();
  CLI::App* cmd = app.add_subcommand("demos", "Record expert keyframe demonstrations (HDF5, one file per episode)");
  cmd->add_option("--task", args->task, "Task name (see `mjbench tasks`)")->required();
  cmd->add_option("--episodes", args->episodes, "Number of episodes")->check(IntegerInRange(1, kMaxEpisodes));
  cmd->add_option("--variation", args->variation, "Variation index, or 'all' (one drawn per episode from its seed)");
  cmd->add_option("--split", args->split, "train or test (their seeds never overlap)")
      ->check(CLI::IsMember({"train", "test"}));
  cmd->add_option("--seed", args->seed, "Base seed of the episode seeds")->check(SeedValue());
  cmd->add_option("--cameras", args->cameras, "Cameras recorded at keyframes")
      ->check(CLI::IsMember(sim::AllCameraNames()))
      ->delimiter(',');
  cmd->add_option("--size", args->size, "Image width and height")->check(CLI::Range(16, 1024));
  cmd->add_option("--out", args->out, "Output directory (files go to OUT/TASK/SPLIT/episodeN.h5)")->required();
  cmd->callback([args] { RunDemos(*args); });
}

}  // namespace mjbench::cli
