// Expert demonstrations: recording through the planner, the HDF5 file format, and PerAct's
// keyframe discovery on the dense trajectory (keypoint_discovery in helpers/demo_loading_utils.py
// of PerAct's repository).
//
// File layout (one episode per file; all arrays row-major, K actions, K+1 keyframe observations):
//   attributes  task, split (strings), variation (int), seed (uint64), mjbench_version,
//               instructions (variable-length string array)
//   /actions                      [K, 9]  RLBench's action vectors
//   /keyframes/time               [K+1]
//   /keyframes/low_dim/...        joint_positions [K+1, n], joint_velocities [K+1, n],
//                                 gripper_pose [K+1, 7] (xyz + quat xyzw), gripper_open [K+1],
//                                 finger_positions [K+1, 2]
//   /keyframes/<camera>/rgb       [K+1, H, W, 3] uint8
//   /keyframes/<camera>/depth     [K+1, H, W] float32 metres
//   /keyframes/<camera>/mask      [K+1, H, W] int32 body ids
//   /keyframes/<camera>/points    [K+1, H, W, 3] float32 world frame
//   /keyframes/<camera>/intrinsics [K+1, 3, 3], extrinsics [K+1, 4, 4] (camera-to-world, OpenCV),
//                                 near, far (attributes)
//   /dense/time, /dense/low_dim/... as above, one row per 50 ms control tick
//   /dense/keyframe_ticks         [K] dense row at which each action ended
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "planner/action.h"
#include "sim/observation.h"
#include "sim/renderer.h"
#include "tasks/task_world.h"

namespace mjbench::tasks {

struct Demo {
  std::string task;
  std::string split = "train";
  int variation = 0;
  uint64_t seed = 0;
  std::vector<std::string> instructions;
  std::vector<planner::KeyframeAction> actions;
  std::vector<sim::Observation> keyframes;  // before each action, and after the last
  std::vector<double> dense_time;
  std::vector<sim::LowDimState> dense;
  std::vector<int> keyframe_ticks;
};

// Writes atomically (a temporary file renamed into place); throws std::runtime_error.
void WriteDemo(const std::string& path, const Demo& demo);
// Throws std::runtime_error naming the file and the missing or malformed dataset.
Demo ReadDemo(const std::string& path);
// The same reader on a file's bytes in memory (an HDF5 file image); `name` stands for the file in
// errors. Nothing touches the disk.
Demo ReadDemoImage(const std::string& image, const std::string& name);

// PerAct's heuristic keyframe discovery: gripper state changes, the last step, and "stopped"
// steps (all joint velocities within 0.1 rad/s, gripper unchanged over i-2..i+1, not the
// second-to-last step, 4-step debounce); drops the second-to-last keyframe when adjacent to the last.
std::vector<int> DiscoverKeyframes(const std::vector<sim::LowDimState>& dense);

struct DemoAttempt {
  bool success = false;
  uint64_t seed = 0;  // the seed of the successful (or last) attempt
  int attempts = 0;
  std::string failure;  // the last failure's reason
};

// Runs the expert on (variation, seed) and records it; on failure retries with new placements
// (seeds derived from `seed`), up to max_attempts (RLBench: 10). The demo is filled only on success.
DemoAttempt RecordExpertDemo(TaskWorld& world, sim::Renderer& renderer, int variation, uint64_t seed, Split split,
                             Demo* demo, int max_attempts = 10);

}  // namespace mjbench::tasks
