// Flow2Act's configuration: the model, the objective and the training schedule, read from JSON
// (policy/configs/*.json) and stored whole in every checkpoint. Plain C++: the CLI and the sweep
// read configs without including libtorch.
//
// Defaults are the paper's model at the CPU scale (experiments/flow2act_cpu/configs/flow2act_cpu.json);
// the shipped policy/configs/flow2act_cpu*.json add the target pointer, a lever beyond the paper
// (model.remove_table, target_pointer, pointer_residual; docs/flow2act.md); flow2act_paper.json is the
// Flow2Act paper's scale, and docs/flow2act.md says where values the paper leaves open come from.
// Every Table V ablation is one switch:
//   w/o vision foundation model  model.backbone = "scratch"
//   w/o SSD                      model.fusion.kind = "attention"
//   w/o MeanFlow                 model.head = "flowmatch"
//   w/o curriculum               model.curriculum_fraction = 0   (DRS from step 0)
//   w/o DRS                      model.drs = false                (global points only)
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace mjbench::flow2act {

struct FusionConfig {
  std::string kind = "ssd";  // "ssd" (SG-SSD) or "attention"
  int64_t layers = 2;
  int64_t d_state = 32;
  int64_t headdim = 32;
  int64_t expand = 2;
  int64_t d_conv = 4;
  int64_t chunk = 64;
  bool spatial_injection = true;
  int64_t heads = 4;      // attention only
  int64_t mlp_ratio = 4;  // attention only
};

struct ModelConfig {
  std::vector<std::string> cameras = {"front"};
  int image_size = 128;
  std::string backbone = "scratch";  // "scratch" (trained end to end) or "radio" (frozen, cached)
  std::string radio_weights;         // safetensors file (docs/radio.md); required for "radio"
  std::vector<int64_t> scratch_channels = {16, 32, 64, 128};  // one stride-2 conv each: 128 px -> 8x8
  int64_t d_model = 128;
  FusionConfig fusion;
  // Point encoder (PointNet++ set abstraction).
  int64_t points = 2048;    // points kept from the cameras' clouds (inside the workspace)
  int64_t geo_tokens = 64;  // farthest-point-sampled centres
  int64_t group_size = 16;  // neighbours per centre
  // Levers beyond the paper, screened in experiments/flow2act_cpu_levers (off: the paper's model; the
  // shipped CPU configs turn remove_table, target_pointer and pointer_residual on).
  bool remove_table = false;      // drop cloud points within 1 cm of the table top (so tokens land on objects)
  bool image_tokens = true;       // false: no semantic tokens (points and their colour only), a diagnostic
  bool relative_spatial = false;  // SG-SSD's spatial term Phi(p - a_pos), a_pos the noisy action's position
  // A target pointer (model.h): attention over pointer_tokens global geometric tokens, read with the
  // instruction and the gripper history, whose softmax-weighted centre plus a regressed offset is
  // trained toward the keyframe's position (objective.pointer_weight); the velocity head reads the noisy
  // action's offset from it. So the first action can be found as a place in the cloud, not only
  // regressed from features.
  bool target_pointer = false;
  int64_t pointer_tokens = 128;
  // With target_pointer: the position part of the velocity is the head's output plus (z_pos - target) / t,
  // the velocity of the straight path between the target and the noise (so with the head at zero every
  // sampler lands on the target), and the head learns a correction instead of carrying the offset.
  bool pointer_residual = false;
  // With target_pointer: each token's score also has a query-key term, the query read from the fused
  // instruction and history tokens (so "the left tap" can select the red cap's tokens multiplicatively,
  // where a linear score of the fused tokens must learn that interaction inside one attention layer).
  bool pointer_query = false;
  // Dynamic Radius Schedule, in normalised workspace units ([-1, 1]).
  bool drs = true;
  double drs_r0 = 1.2;  // FlowRAM's effective radius
  double drs_r_min = 0.3;
  // FlowRAM's code keeps the view global while the noise level t is above drs_global_above (0.9); the paper's
  // Eq. 17 has no such rule. Off (the paper), a one-step policy's only evaluation, at t = 1, crops with r0; on,
  // it is global and DRS never acts at one step. A config file written before this switch existed had the rule
  // on, so reading one that names drs_global_above but not the switch turns it on (config.cc).
  bool drs_global_at_high_noise = false;
  double drs_global_above = 0.9;
  double curriculum_fraction = 2.0 / 3.0;  // phase I (global points) for this fraction of steps
  // Language and proprioception.
  int64_t text_max_tokens = 24;
  int64_t text_layers = 1;
  std::string text_embeddings;  // optional safetensors: instruction -> [T, E] precomputed embeddings
  int64_t history = 3;          // gripper poses (current one included)
  // Action head.
  std::string head = "meanflow";  // "meanflow" or "flowmatch" (Table V "w/o MeanFlow")
  int64_t head_hidden = 256;
  double workspace_margin = 0.04;  // metres added around the action bounds for normalisation
};

struct ObjectiveConfig {
  // MeanFlow's (r, t) and flow matching's t: "logit_normal" (MeanFlow's image models, FlowRAM) or "uniform" (the
  // paper's Algorithm 1, and every shipped config: see docs/flow2act.md for what each measured).
  std::string time_distribution = "logit_normal";
  double time_mean = -0.4;
  double time_std = 1.0;
  double fraction_r_equals_t = 0.5;
  double fraction_r_zero = 0.0;  // MeanFlow samples with r = 0: intervals from the data end (one-step's)
  double adaptive_p = 1.0;
  double adaptive_c = 1e-3;
  double flow_matching_time_mean = 0.0;  // flow matching's logit-normal t (FlowRAM: (0, 1))
  double flow_matching_time_std = 1.0;
  double open_weight = 1.0;
  double ignore_collisions_weight = 0.5;
  double pointer_weight = 1.0;  // model.target_pointer: squared error of the pointer's target (normalised units)
};

struct AugmentConfig {
  double translate = 0.03;         // metres, uniform per axis, applied to the whole scene and the action
  double yaw_deg = 5.0;            // rotation about the vertical axis through the workspace centre
  double point_jitter = 0.002;     // metres, per point
  bool random_instruction = true;  // pick one of the variation's templates per sample
};

struct TrainConfig {
  int64_t steps = 4000;
  int64_t batch = 16;
  double lr = 3e-4;
  int64_t warmup = 200;
  double weight_decay = 1e-4;
  double ema_decay = 0.995;
  double grad_clip = 1.0;
  uint64_t seed = 0;
  int loader_threads = 1;
  int64_t log_every = 50;
  int64_t checkpoint_every = 1000;
  AugmentConfig augment;
};

struct Flow2ActConfig {
  std::string name = "flow2act_cpu";
  ModelConfig model;
  ObjectiveConfig objective;
  TrainConfig train;
};

// Throws std::invalid_argument naming the key path and the bad value (unknown keys included, so a
// typo in a config is an error rather than a silently ignored setting).
Flow2ActConfig ConfigFromJson(const nlohmann::json& j);
nlohmann::json ToJson(const Flow2ActConfig& config);
// Reads a config file; errors name the file.
Flow2ActConfig LoadConfig(const std::string& path);
// Checks cross-field constraints (known backbone/head/fusion, positive sizes, radii ordered).
void Validate(const Flow2ActConfig& config);

}  // namespace mjbench::flow2act
