// One evaluation episode, end to end: set the task's test episode up, ask the policy for keyframe
// actions (with observations from the protocol's cameras) until success or the step limit, and
// return its record. Everything the episode does wrong becomes the record's failure, never an
// exception: planning, IK and invalid actions (ActionStatus), the step limit, simulator
// instability, and a policy that throws, returns NaN or overruns its time per call.
//
//   EpisodeRunner runner(options);                  // one per process: it owns a world and renderer
//   EpisodeRecord r = runner.Run(spec);
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "benchmark/record.h"
#include "benchmark/video.h"
#include "policy/registry.h"

namespace mjbench::benchmark {

// Which episode to run. Its seed is tasks::EpisodeSeed(task, test, episode, base_seed): the same
// scene for every method and every seed index.
struct EpisodeSpec {
  std::string protocol = "eval";
  std::string setting;
  std::vector<std::string> perturbations;  // canonical COLOSSEUM factors applied to the scene
  std::string task;
  int variation = -1;  // -1: tasks::VariationForSeed(seed)
  int episode = 0;
  uint64_t base_seed = 0;
  int seed_index = 0;
};

struct RunnerOptions {
  std::string method;  // row label; "" means the policy name
  std::string policy = "oracle";
  std::map<std::string, std::string> policy_options;
  std::string checkpoint;  // "{seed}" is replaced by the seed index
  int episode_length = 25;
  std::vector<std::string> cameras = {"front", "left_shoulder", "right_shoulder", "wrist"};
  std::vector<std::string> observation = {"rgb", "depth", "point_cloud"};
  int image_size = 128;
  std::vector<double> scene_bounds;  // passed on to the policy
  double act_timeout_s = 60;         // per Reset/Act call; <= 0: no limit (and no helper thread)
  // --video: MP4 of the video cameras side by side at every control tick (benchmark/video.h), in
  // OUT/videos/, with a thumbnail of every episode's first frame.
  VideoEpisodes video = VideoEpisodes::kNone;
  std::vector<std::string> video_cameras = {"front"};
  std::string out_dir = ".";
};

// The set-up cannot work at all (no such policy, unreadable checkpoint, scene that does not
// compile): a sweep stops instead of recording a failure for every episode.
class SetupError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The checkpoint path for a seed index ("{seed}" replaced).
std::string CheckpointForSeed(const std::string& pattern, int seed_index);

// The record of an episode before it runs: what was evaluated (method, policy, options, checkpoint
// path, protocol, setting, perturbations, task, variation mode, episode, seeds, episode length),
// hence its RecordKey. A variation drawn from the seed is left at -1 (see DrawVariation).
EpisodeRecord PlannedRecord(const RunnerOptions& options, const EpisodeSpec& spec);
// Sets the variation of a planned record whose variation is drawn from its seed
// (tasks::VariationForSeed); a fixed one is kept.
void DrawVariation(EpisodeRecord& record, int variation_count);

class EpisodeRunner {
 public:
  explicit EpisodeRunner(RunnerOptions options);
  ~EpisodeRunner();
  EpisodeRunner(const EpisodeRunner&) = delete;
  EpisodeRunner& operator=(const EpisodeRunner&) = delete;

  const RunnerOptions& options() const { return options_; }
  // Runs one episode. Throws SetupError only (see above).
  EpisodeRecord Run(const EpisodeSpec& spec);
  // How many policy calls overran their time and were abandoned (their threads may still run).
  int abandoned_calls() const { return abandoned_; }

 private:
  struct World;
  class CallThread;
  struct Episode;  // the state of the episode being run, and its steps
  World& WorldFor(const EpisodeSpec& spec);
  void PolicyFor(int seed_index, EpisodeRecord& record);

  RunnerOptions options_;
  std::unique_ptr<World> world_;
  std::shared_ptr<policy::Policy> policy_;
  std::string policy_checkpoint_;
  bool policy_built_ = false;
  std::map<std::string, std::string> checkpoint_hashes_;
  std::unique_ptr<CallThread> calls_;
  int abandoned_ = 0;
};

}  // namespace mjbench::benchmark
