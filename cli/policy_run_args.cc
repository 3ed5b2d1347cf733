#include "cli/policy_run_args.h"

#include <stdexcept>

#include "cli/commands.h"
#include "policy/registry.h"
#include "sim/scene.h"
#ifdef MJBENCH_WITH_PYTHON
#include "python/python_policy.h"
#endif

namespace mjbench::cli {

void AddPolicyRunOptions(CLI::App* cmd, PolicyRunArgs& args, const std::string& checkpoint_help,
                         const std::string& out_help) {
  cmd->add_option("--policy", args.policy,
                  "Policy: " + Join(policy::PolicyNames()) + ", or python:FILE.py:Class (docs/python.md)")
      ->required();
  cmd->add_option("--policy-opt", args.policy_opts, "Policy option KEY=VALUE (repeatable)");
  cmd->add_option("--nfe", args.nfe, "Network evaluations per action (flow2act, flowmatch; same as --policy-opt nfe=K)")
      ->check(IntegerAtLeast(1));
  cmd->add_option("--method", args.method, "Row label in tables (default: the policy name)");
  cmd->add_option("--checkpoint", args.checkpoint, checkpoint_help);
  cmd->add_option("--act-timeout", args.act_timeout,
                  "Seconds a policy call may take before the episode fails (0: none)")
      ->check(FiniteAtLeast(0));
  // `--video` alone means every episode, as it did when it was a flag.
  CLI::Option* video =
      cmd->add_option(
             "--video", args.video,
             "Write OUT/videos/<task>_v<var>_ep<k>_<success|fail>.mp4 (H.264) and a first-frame thumbnail "
             "<task>_v<var>_ep<k>.png: 'all' episodes (also --video alone) or 'failures' only; no videos without it")
          ->expected(0, 1)
          ->default_str("all");
  cmd->add_option("--video-cameras", args.video_cameras, "Cameras shown side by side in the videos (default: front)")
      ->check(CLI::IsMember(sim::AllCameraNames()))
      ->delimiter(',')
      ->needs(video);
  cmd->add_option("--out", args.out, out_help)->required();
}

void FillRunnerOptions(const PolicyRunArgs& args, benchmark::RunnerOptions& runner) {
  // A Python policy is registered under its own name before the workers fork; each makes it there.
  if (args.policy.rfind("python:", 0) == 0) {
#ifdef MJBENCH_WITH_PYTHON
    python::RegisterPythonPolicy(args.policy);
#else
    throw std::invalid_argument("--policy " + args.policy +
                                ": this mjbench was built without Python (it needs pybind11-dev and python3-dev; "
                                "docs/python.md)");
#endif
  }
  runner.method = args.method;
  runner.policy = args.policy;
  runner.policy_options = policy::ParsePolicyOptions(args.policy_opts).values();
  if (args.nfe > 0) {
    if (runner.policy_options.count("nfe")) throw std::invalid_argument("--nfe and --policy-opt nfe=... both given");
    runner.policy_options["nfe"] = std::to_string(args.nfe);
  }
  runner.checkpoint = args.checkpoint;
  runner.act_timeout_s = args.act_timeout;
  runner.video = args.video.empty() ? benchmark::VideoEpisodes::kNone : benchmark::ParseVideoEpisodes(args.video);
  runner.video_cameras = args.video_cameras;
  runner.out_dir = args.out;
}

}  // namespace mjbench::cli
