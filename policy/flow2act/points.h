// Point-cloud sampling for the point encoder and the Dynamic Radius Schedule (DRS).
//
// Everything here runs on detached values: which points are kept, which become group centres and
// which are their neighbours is piecewise constant in the noisy action, so there is nothing to
// differentiate (and cdist has no forward-AD rule in libtorch 1.13). Plain loops over float arrays:
// for 2048 points and 64 centres they cost well under a millisecond per sample.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include <torch/torch.h>

#include "policy/flow2act/config.h"

namespace mjbench::flow2act {

constexpr double kGlobalRadius = std::numeric_limits<double>::infinity();

// Indices of the points (rows of xyz [N, 3]) within `radius` of `centre` (distance < radius). When
// fewer than `min_points` are inside, the `min_points` nearest ones instead, so a group always has
// neighbours. radius = kGlobalRadius keeps every point.
std::vector<int64_t> CropToBall(const float* xyz, int64_t n, const float centre[3], double radius, int64_t min_points);

// Farthest-point sampling of `m` indices from `candidates` (starting at candidates[0]); repeats the
// last pick when there are fewer distinct candidates than m.
std::vector<int64_t> FarthestPointSample(const float* xyz, const std::vector<int64_t>& candidates, int64_t m);

// The k nearest candidates of each centre (row-major [centres.size(), k]), nearest first.
std::vector<int64_t> KNearest(const float* xyz, const std::vector<int64_t>& candidates,
                              const std::vector<int64_t>& centres, int64_t k);

// Groups for a batch: points [Bt, N, >=3] (normalised xyz first), crop centres [Bt, 3] and radii
// [Bt] (kGlobalRadius for the global view). Returns {centre indices [Bt, M], group indices [Bt, M, K]}.
struct PointGroups {
  torch::Tensor centres;
  torch::Tensor groups;
};
PointGroups GroupPoints(const torch::Tensor& points, const torch::Tensor& crop_centres,
                        const std::vector<double>& radii, int64_t m, int64_t k);

// The DRS radius at noise level t (t = 1 noise, 0 data): r = (1 - i)(r0 - r_min) + r_min with
// i = 1 - t the normalised step from noise to data (Eq. 17: r0 at pure noise, the first and, at one
// step, only evaluation), global throughout when DRS is off or, in training, during curriculum phase
// I, and global above drs_global_above where drs_global_at_high_noise (FlowRAM's rule) is on.
double DrsRadius(const ModelConfig& model, double t, bool drs_active);
// Whether DRS is active at a training step (phase II of the curriculum) out of `total_steps`.
bool DrsActiveAtStep(const ModelConfig& model, int64_t step, int64_t total_steps);

}  // namespace mjbench::flow2act
