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
  int64_t stop_after = -1;  // stop with a checkpoint once this many steps are done (-1: at the end)
  // Data parallel (policy/flow2act/distributed.h): `nproc` ranks on this machine, started (forked) and
  // waited for here, meeting through a c10d FileStore in a temporary folder; or, with `srun`, this process
  // is rank SLURM_PROCID of SLURM_NTASKS, meeting at MASTER_ADDR:MASTER_PORT (a c10d TCPStore).
  int nproc = 1;
  bool srun = false;
  // Torch intra-op threads per rank; 0: SLURM_CPUS_PER_TASK under srun, else one (see docs/flow2act.md).
  int threads = 0;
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
  int ranks = 1;  // processes that trained together
  int threads_per_rank = 1;
  bool is_root = true;  // false on the ranks other than 0 of an srun step (they print nothing)
};

// Loads the config and demos, trains, writes RUN_DIR/config.json; throws std::invalid_argument or
// std::runtime_error with a one-line reason. With nproc > 1 the report is rank 0's (its peak memory is one
// rank's; samples_per_second counts the whole global batch).
TrainReport RunTraining(const TrainRequest& request);

}  // namespace mjbench::flow2act
