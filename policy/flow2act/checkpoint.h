// A trained Flow2Act: the network and its EMA copy, what they were trained with (the full config,
// vocabulary, workspace), and for resuming the optimiser and the step. The training RNG needs no
// state of its own: every draw of step s comes from generators seeded by (train.seed, s).
//
// File: libtorch's archive format (a zip), written to a temporary name and renamed into place.
#pragma once

#include <memory>
#include <string>

#include <torch/torch.h>

#include "policy/flow2act/config.h"
#include "policy/flow2act/geometry.h"
#include "policy/flow2act/inputs.h"
#include "policy/flow2act/model.h"

namespace mjbench::flow2act {

constexpr const char* kCheckpointFormat = "mjbench-flow2act-1";

struct Checkpoint {
  Flow2ActConfig config;
  Vocabulary vocab;
  Workspace workspace;
  int64_t step = 0;         // optimiser steps taken
  int64_t total_steps = 0;  // the schedule's length (train.steps or --steps)
  std::string tasks;        // comma-separated tasks it was trained on
};

// Builds a fresh network for a checkpoint's config and vocabulary (backbone width from the config).
Flow2ActNet MakeNetwork(const Checkpoint& meta);
// A network built for `meta` (another ModelConfig of the same shapes: a switch that changes what it computes,
// not its tensors) holding `from`'s parameters and buffers.
Flow2ActNet RebuildWithWeights(const Checkpoint& meta, Flow2ActNet& from);
int64_t BackboneDim(const ModelConfig& model);

void SaveCheckpoint(const std::string& path, const Checkpoint& meta, Flow2ActNet& model, Flow2ActNet& ema,
                    torch::optim::Optimizer* optimizer);

struct LoadedCheckpoint {
  Checkpoint meta;
  Flow2ActNet model{nullptr};
  Flow2ActNet ema{nullptr};
};
// Throws std::runtime_error with one line naming the file and what is wrong: unreadable, not a
// Flow2Act checkpoint, a missing tensor, or a tensor whose shape does not match the config.
LoadedCheckpoint LoadCheckpoint(const std::string& path, torch::optim::Optimizer* optimizer_out = nullptr);
// The same reader on a checkpoint file's bytes in memory, without the optimiser state; `name`
// stands for the file in errors.
LoadedCheckpoint LoadCheckpointBytes(const std::string& bytes, const std::string& name);
// Reads the optimiser state of a checkpoint into an optimiser built over `model`'s parameters.
void LoadOptimizerState(const std::string& path, torch::optim::Optimizer& optimizer);

}  // namespace mjbench::flow2act
