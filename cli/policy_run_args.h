// The flags eval and sweep share: which policy runs, with what, and where records go.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "benchmark/episode_runner.h"

namespace mjbench::cli {

struct PolicyRunArgs {
  std::string policy;
  std::vector<std::string> policy_opts;
  std::string method;
  std::string checkpoint;
  int nfe = 0;  // > 0: the policy option nfe (flow2act, flowmatch)
  double act_timeout = 60;
  std::string video;  // "" (no video), "all" or "failures"
  std::vector<std::string> video_cameras = {"front"};
  std::string out;
};

// --policy, --policy-opt, --nfe, --method, --checkpoint, --act-timeout, --video [all|failures],
// --video-cameras, --out.
void AddPolicyRunOptions(CLI::App* cmd, PolicyRunArgs& args, const std::string& checkpoint_help,
                         const std::string& out_help);
// Copies the flags into the runner's options (policy options parsed and validated here).
void FillRunnerOptions(const PolicyRunArgs& args, benchmark::RunnerOptions& runner);

}  // namespace mjbench::cli
