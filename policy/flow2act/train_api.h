// The training entry point for the CLI, in plain C++ (the CLI must not include libtorch).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace mjbench::flow2act {

struct TrainRequest {
  std::vector<std::string> tasks;
  std::string demos_dir;
  std::string config_path;
  std::string out_dir;
  int max_demos = -1;  // per task; -1: all
  int64_t steps = -1;  // -1: the config's
  int64_t seed = -1;   // -1: the config's
  bool resume = false;
  bool progress = true;
};

struct TrainReport {
  int64_t steps = 0;
  std::string tasks;
  int demos = 0;
  int samples = 0;
  double final_loss = 0;
  double samples_per_second = 0;
  double peak_rss_mib = 0;
  double wall_s = 0;
  std::string checkpoint;
};

// Loads the config and demos, trains, writes RUN_DIR/config.json; throws std::invalid_argument or
// std::runtime_error with a one-line reason.
TrainReport RunTraining(const TrainRequest& request);

}  // namespace mjbench::flow2act
