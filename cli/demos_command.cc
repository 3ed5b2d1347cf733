// mjbench demos: expert demonstrations through the planner, one HDF5 file per episode.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "benchmark/sweep.h"
#include "cli/commands.h"
#include "cli/slurm.h"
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
  std::string shard = "0/1";
  SlurmArgs slurm;
};

std::string EpisodeFile(const std::string& dir, int k) { return dir + "/episode" + std::to_string(k) + ".h5"; }

// Whether the demo already at `path` is one this run would record (task, split, cameras, image
// size; the variation when it is fixed). A resume keeps it; one recorded otherwise is refused,
// as a sweep refuses records made differently. A file HDF5 cannot read is recorded again.
bool KeepRecordedDemo(const DemosArgs& args, int fixed_variation, const std::string& path) {
  tasks::Demo demo;
  try {
    demo = tasks::ReadDemo(path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\n%s: recording it again (%s)\n", path.c_str(), e.what());
    return false;
  }
  std::vector<std::string> cameras;
  int size = 0;
  for (const sim::CameraFrame& f : demo.keyframes.at(0).cameras) {
    cameras.push_back(f.camera.name);
    size = f.camera.width;
  }
  std::string differs;
  if (demo.task != args.task) differs += "task " + demo.task + "; ";
  if (demo.split != args.split) differs += "split " + demo.split + "; ";
  if (cameras != args.cameras) differs += "cameras " + Join(cameras, ",") + "; ";
  if (size != args.size) differs += "size " + std::to_string(size) + "; ";
  if (fixed_variation >= 0 && demo.variation != fixed_variation) {
    differs += "variation " + std::to_string(demo.variation) + "; ";
  }
  if (!differs.empty()) {
    throw std::invalid_argument("demo " + path + " was recorded with " + differs.substr(0, differs.size() - 2) +
                                " (this run: task " + args.task + ", split " + args.split + ", cameras " +
                                Join(args.cameras, ",") + ", size " + std::to_string(args.size) +
                                "): choose another --out");
  }
  return true;
}

// --slurm: the shards with demos still missing as one job array.
void SubmitDemos(const DemosArgs& args, const CLI::App* cmd) {
  if (args.slurm.shards < 1) throw std::invalid_argument("--slurm needs --shards N (the number of array tasks)");
  tasks::MakeTask(args.task);  // an unknown task is refused here, not in every array task
  const int n = args.slurm.shards;
  const std::string dir = args.out + "/" + args.task + "/" + args.split;
  std::vector<int> to_submit;
  int missing = 0;
  for (int shard = 0; shard < n; ++shard) {
    int shard_missing = 0;
    for (int k = shard; k < args.episodes; k += n) shard_missing += !std::filesystem::exists(EpisodeFile(dir, k));
    if (shard_missing > 0) to_submit.push_back(shard);
    missing += shard_missing;
  }
  if (to_submit.empty()) {
    std::printf("all %d demos of %s are in %s; nothing submitted\n", args.episodes, args.task.c_str(), dir.c_str());
    return;
  }
  SlurmJob job;
  job.command = "demos";
  job.out = args.out;
  job.cpus_per_task = args.slurm.cpus_per_task > 0 ? args.slurm.cpus_per_task : 1;
  job.arguments = GivenArguments(cmd, {"--shard"});
  job.shards = to_submit;
  job.job_name = "mjbench-demos-" + args.task;
  const std::string job_id = SubmitSlurmArray(args.slurm, job);
  if (job_id.empty()) return;  // --print
  std::printf("submitted job %s: %zu array task%s (shards %s of %d), %d of %d demos of %s to record\n", job_id.c_str(),
              to_submit.size(), to_submit.size() == 1 ? "" : "s", ArrayRanges(to_submit).c_str(), n, missing,
              args.episodes, args.task.c_str());
  std::printf("progress: mjbench status %s   logs: %s/slurm/demos-%s_<task>.out\n", args.out.c_str(), args.out.c_str(),
              job_id.c_str());
}

void RunDemos(const DemosArgs& args) {
  const auto [shard_index, shard_count] = benchmark::ParseShard(args.shard);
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
  int written = 0, failed = 0, kept = 0;
  std::vector<int> episodes;  // this shard's: k mod N == I
  for (int k = shard_index; k < args.episodes; k += shard_count) episodes.push_back(k);
  const int total = static_cast<int>(episodes.size());
  for (int i = 0; i < total; ++i) {
    const int k = episodes[static_cast<size_t>(i)];
    const uint64_t seed = tasks::EpisodeSeed(args.task, split, static_cast<uint64_t>(k), args.seed);
    const int variation = fixed_variation >= 0 ? fixed_variation : tasks::VariationForSeed(seed, n_var);
    const std::string path = EpisodeFile(dir, k);
    if (std::filesystem::exists(path) && KeepRecordedDemo(args, fixed_variation, path)) {
      ++kept;
      continue;
    }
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
    const double eta = elapsed / (written + failed) * (total - i - 1);
    std::fprintf(stderr, "\r%s: %d/%d episodes, %d written, %d failed, %.1f s elapsed, ETA %.1f s   ",
                 args.task.c_str(), i + 1, total, written, failed, elapsed, eta);
  }
  std::fprintf(stderr, "\n");
  std::printf("wrote %d demos of %s (%s split) to %s", written, args.task.c_str(), args.split.c_str(), dir.c_str());
  if (shard_count > 1) std::printf(" (shard %s)", args.shard.c_str());
  if (kept > 0) std::printf("; %d already there, kept", kept);
  std::printf("\n");
}

void AddDemosOptions(CLI::App* cmd, DemosArgs& args_) {
  DemosArgs* args = &args_;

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
  CLI::Option* shard = cmd->add_option("--shard", args->shard, "Record the episodes k with k mod N = I (I/N)");
  AddSlurmOptions(cmd, args->slurm, shard);
}

}  // namespace

DemosPlan DemosPlanFromArguments(const std::vector<std::string>& arguments) {
  CLI::App app;
  DemosArgs args;
  AddDemosOptions(&app, args);
  std::vector<std::string> reversed(arguments.rbegin(), arguments.rend());  // CLI11 takes them last first
  app.parse(reversed);
  return {args.task, args.split, args.episodes};
}

void AddDemosCommand(CLI::App& app) {
  auto args = std::make_shared<DemosArgs>();
  CLI::App* cmd = app.add_subcommand("demos", "Record expert keyframe demonstrations (HDF5, one file per episode)");
  AddDemosOptions(cmd, *args);
  cmd->footer(
      "Running again into the same --out keeps the demos already there (refusing ones recorded with other cameras, "
      "size, task or split) and records the missing ones. --slurm submits it as a Slurm job array (docs/cluster.md).");
  cmd->callback([args, cmd] {
    if (args->slurm.slurm) {
      SubmitDemos(*args, cmd);
    } else {
      RunDemos(*args);
    }
  });
}

}  // namespace mjbench::cli
