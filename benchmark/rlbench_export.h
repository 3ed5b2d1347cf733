// Export of mjbench's HDF5 demos (tasks/demo.h, `mjbench demos`) to RLBench's on-disk demo layout,
// the one RLBench's dataset generator writes and rlbench.utils.get_stored_demos (and PerAct's copy
// of it) reads (`mjbench export --format rlbench`; docs/python.md, "Export to RLBench's layout"):
//
//   OUT/TASK/variationV/variation_descriptions.pkl    list of str
//   OUT/TASK/variationV/episodes/episodeJ/
//       low_dim_obs.pkl            rlbench.demo.Demo of rlbench.backend.observation.Observation,
//                                  image fields None (pickle protocol 3, benchmark/pickle.h)
//       variation_number.pkl       int
//       variation_descriptions.pkl list of str (PerAct's loader reads it here)
//       CAM_rgb/I.png              RGB8
//       CAM_depth/I.png            depth normalised between the camera's near and far planes, as a
//                                  24-bit integer round(d * (2^24 - 1)) in R (high), G, B (low)
//       CAM_mask/I.png             body id as R + 256 G + 65536 B
//
// or, with all_variations (PerAct's layout for demos of every variation mixed), OUT/TASK/
// all_variations/episodes/episodeJ/ with the same files and no variation-level file.
//
// One observation per keyframe of the demo (K actions, K+1 observations): mjbench's demos hold
// images at the keyframes only, RLBench's at every simulation step.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "benchmark/pickle.h"
#include "tasks/demo.h"

namespace mjbench::benchmark {

struct RlbenchExportOptions {
  std::string out;              // the dataset root (RLBench's --save_path)
  bool all_variations = false;  // TASK/all_variations/... instead of TASK/variationV/...
};

struct RlbenchExportSummary {
  std::vector<std::string> episode_dirs;  // in the order the demos were given
};

// The demo files named by `inputs`: a file as given, a folder's *.h5 files found recursively; in
// natural order (episode2.h5 before episode10.h5). Throws std::invalid_argument naming an input that
// does not exist or a folder without demo files.
std::vector<std::string> FindDemoFiles(const std::vector<std::string>& inputs);

// Exports each demo file (in the order given) as the next episode of its task and variation (or of
// its task, with all_variations), numbered from 0. Each episode is written into a temporary folder
// under OUT/.mjbench_export and renamed into place, so an interrupted export leaves no half-written
// episode where a loader counts them. Throws std::runtime_error naming the file: a demo that
// cannot be read, an episode folder that already exists, demos of more than one split (a dataset
// root holds one split: PerAct's train/, val/, test/).
RlbenchExportSummary ExportRlbench(const std::vector<std::string>& demo_files, const RlbenchExportOptions& options);

// One demo as an episode folder `dir` (created; it must not exist).
void WriteRlbenchEpisode(const tasks::Demo& demo, const std::string& dir);

// The episode's rlbench.demo.Demo (what low_dim_obs.pkl holds).
pickle::Value RlbenchDemoValue(const tasks::Demo& demo);

// A depth in metres as RLBench's PNG pixel: (d - near) / (far - near) clipped to [0, 1] (NaN: 1, as
// nothing hit), scaled by 2^24 - 1 and rounded (float_array_to_rgb_image), high byte first.
std::array<uint8_t, 3> PackDepth(float depth, double near, double far);
// A body id as RLBench's coded mask pixel (R + 256 G + 65536 B); throws std::invalid_argument for
// an id outside 0..2^24-1.
std::array<uint8_t, 3> PackMaskId(int32_t id);

}  // namespace mjbench::benchmark
