// Training Flow2Act on keyframe demonstrations (issue 6 item 7): keyframe samples (observation ->
// next keyframe action) from DIR/TASK/train/episode*.h5, multi-task; AdamW with linear warm-up and
// cosine decay, EMA weights, gradient clipping, the two-phase curriculum (global points, then DRS),
// geometry-consistent augmentation, background batch loading. Step s draws everything from
// generators seeded by (train.seed, s), so a resumed run continues bit for bit.
//
// Data parallel (distributed.h): the global batch of train.batch samples is split into equal contiguous
// slices, one per rank. Every random draw of a sample depends on its place in the global batch, never on
// the rank: which demo sample it is (an epoch-wise permutation of all samples, so the ranks' slices of an
// epoch are disjoint), its augmentation (a generator per global sample) and its noise and times (drawn for
// the whole global batch on every rank, each rank keeping its rows). The network has no dropout and only
// per-sample normalisations, so N ranks with averaged gradients compute one process's step on the whole
// batch, to floating-point rounding, and a run can be resumed with another number of ranks.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "policy/flow2act/checkpoint.h"
#include "policy/flow2act/inputs.h"
#include "policy/flow2act/meanflow.h"

namespace mjbench::flow2act {

struct DemoSet {
  std::vector<RawSample> samples;
  std::vector<std::string> tasks;
  int demos = 0;
  // Per sample: which of `tasks` it is from and which keyframe of its demo it is (0 = the first action).
  std::vector<int> sample_task;
  std::vector<int> sample_keyframe;
  // Frozen-backbone features of every sample ([N, C, 768, S/16, S/16], row = feature_index);
  // undefined for the scratch encoder.
  torch::Tensor features;
};
// Reads up to `max_demos` (-1: all) demos per task from DIR/TASK/SPLIT (training reads "train"; held-out
// action errors read "test"); throws std::runtime_error naming a missing folder or an unreadable file.
DemoSet LoadDemoSet(const std::string& dir, const std::vector<std::string>& tasks, const ModelConfig& model,
                    int max_demos = -1, const std::string& split = "train");

// The loss of one batch, and how it splits.
struct StepLoss {
  torch::Tensor total;
  double flow = 0;        // weighted flow loss
  double flow_error = 0;  // mean squared error of u before weighting
  double open_bce = 0;
  double ignore_bce = 0;
  // model.target_pointer: mean distance of the pointer's target from the keyframe's position (normalised
  // units); NaN without a pointer.
  double pointer_error = std::numeric_limits<double>::quiet_NaN();
};
// The training loss of a batch (used by the trainer and by tests): context once, then the MeanFlow
// or flow-matching objective with DRS radii from each sample's t.
// Which rows of the global batch `batch` is: the noise and times are drawn for all `global` rows from the
// generator and rows [first, first + batch size) kept. global < 0: the batch is the whole global batch.
struct BatchSlice {
  int64_t global = -1;
  int64_t first = 0;
};
StepLoss BatchLoss(Flow2ActNet& model, const Flow2ActConfig& config, const Batch& batch, bool drs_active,
                   at::Generator& generator, const BatchSlice& slice = {});

// Samples actions: `nfe` network evaluations (MeanFlow intervals or flow-matching Euler steps)
// from noise drawn with `generator`. Returns {actions [Bt, 9], logits [Bt, 2]} (logits from the first
// evaluation, the global view).
std::pair<torch::Tensor, torch::Tensor> SampleActions(Flow2ActNet& model, const Batch& batch, int nfe,
                                                      at::Generator& generator);

class FrozenBackbone;
// The keyframe action the network takes for one sample, the way the flow2act policy acts: features
// without augmentation (their point subset drawn with feature_seed), the frozen backbone's features
// when there is one (null for the scratch encoder), `nfe` evaluations from noise drawn with
// noise_seed, and the gripper-open and ignore-collisions flags at probability 0.5.
planner::KeyframeAction PredictAction(Flow2ActNet& model, const Checkpoint& meta, FrozenBackbone* backbone,
                                      const RawSample& sample, int nfe, uint64_t feature_seed, uint64_t noise_seed);

class DataParallel;
struct TrainOptions {
  std::string out_dir;
  // Null: one process. Else this process is one rank: it trains on its slice of every global batch, averages
  // gradients with the others, and only rank 0 writes the run folder.
  DataParallel* data_parallel = nullptr;
  int64_t steps = -1;  // overrides train.steps (the schedule's length)
  bool resume = false;
  int64_t stop_after = -1;  // stop (with a checkpoint) once this many steps are done, as if killed
  bool progress = true;     // a line per log interval on stderr
};
struct TrainSummary {
  int64_t steps = 0;
  double final_loss = 0;
  double samples_per_second = 0;
  double peak_rss_mib = 0;
  std::string checkpoint;
};
TrainSummary Train(const Flow2ActConfig& config, const DemoSet& demos, const TrainOptions& options);

// A fresh run's checkpoint metadata (step 0): the config, the vocabulary of the instructions, the
// default workspace and the schedule length; the DemoSet form also names its tasks.
Checkpoint NewRunMeta(const Flow2ActConfig& config, const std::vector<std::string>& instructions, int64_t total_steps);
Checkpoint NewRunMeta(const Flow2ActConfig& config, const DemoSet& demos, int64_t total_steps);

// Seeds for step s (purpose 1: augmentation, with the sample's place in the global batch mixed in;
// 2: noise and times; 3, with the epoch for s: the order of the samples).
uint64_t StepSeed(uint64_t seed, int64_t step, int purpose);
// Which demo sample fills place `position` of the training stream (place j of step s's global batch is
// s * train.batch + j): epoch e = position / n is a permutation of the n samples seeded by (seed, e), so
// every sample is used once per epoch.
size_t TrainSampleIndex(uint64_t seed, int64_t position, size_t n);
// Places [first, first + count) of step s's global batch (count -1: all train.batch), each sample featurised
// with augmentation from a generator seeded by (train.seed, s, its place).
Batch MakeTrainBatch(const DemoSet& demos, const Checkpoint& meta, int64_t step, int64_t first = 0, int64_t count = -1);
// Learning rate at a step: linear warm-up to lr, then cosine decay to 0 at total_steps.
double LearningRate(const TrainConfig& train, int64_t step, int64_t total_steps);
// Peak resident memory of this process (VmHWM) in MiB.
double PeakRssMiB();

}  // namespace mjbench::flow2act
