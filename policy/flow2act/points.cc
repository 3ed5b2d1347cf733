#include "policy/flow2act/points.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace mjbench::flow2act {
namespace {

float Dist2(const float* a, const float* b) {
  const float dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

}  // namespace

std::vector<int64_t> CropToBall(const float* xyz, int64_t n, const float centre[3], double radius, int64_t min_points) {
  std::vector<int64_t> inside;
  if (std::isinf(radius)) {
    inside.resize(n);
    std::iota(inside.begin(), inside.end(), 0);
    return inside;
  }
  const double r2 = radius * radius;
  for (int64_t i = 0; i < n; ++i) {
    if (Dist2(xyz + 3 * i, centre) < r2) inside.push_back(i);
  }
  if (static_cast<int64_t>(inside.size()) >= min_points || n == 0) return inside;
  // Too few inside: the nearest min_points (ties broken by index, so the result is deterministic).
  std::vector<int64_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  const int64_t keep = std::min(min_points, n);
  std::partial_sort(order.begin(), order.begin() + keep, order.end(), [&](int64_t a, int64_t b) {
    const float da = Dist2(xyz + 3 * a, centre), db = Dist2(xyz + 3 * b, centre);
    return da < db || (da == db && a < b);
  });
  order.resize(keep);
  std::sort(order.begin(), order.end());
  return order;
}

std::vector<int64_t> FarthestPointSample(const float* xyz, const std::vector<int64_t>& candidates, int64_t m) {
  if (candidates.empty()) throw std::invalid_argument("FarthestPointSample: no candidate points");
  std::vector<int64_t> picked;
  picked.reserve(m);
  std::vector<float> nearest(candidates.size(), std::numeric_limits<float>::infinity());
  size_t current = 0;
  for (int64_t s = 0; s < m; ++s) {
    picked.push_back(candidates[current]);
    const float* c = xyz + 3 * candidates[current];
    size_t best = current;
    float best_d = -1;
    for (size_t j = 0; j < candidates.size(); ++j) {
      nearest[j] = std::min(nearest[j], Dist2(xyz + 3 * candidates[j], c));
      if (nearest[j] > best_d) best_d = nearest[j], best = j;
    }
    current = best;  // when every candidate is picked (all distances 0) this repeats the first max
  }
  return picked;
}

std::vector<int64_t> KNearest(const float* xyz, const std::vector<int64_t>& candidates,
                              const std::vector<int64_t>& centres, int64_t k) {
  std::vector<int64_t> out;
  out.reserve(centres.size() * k);
  std::vector<std::pair<float, int64_t>> d(candidates.size());
  for (int64_t c : centres) {
    for (size_t j = 0; j < candidates.size(); ++j) d[j] = {Dist2(xyz + 3 * candidates[j], xyz + 3 * c), candidates[j]};
    const size_t keep = std::min<size_t>(k, d.size());
    std::partial_sort(d.begin(), d.begin() + keep, d.end());
    for (int64_t j = 0; j < k; ++j) out.push_back(d[std::min<size_t>(j, keep - 1)].second);
  }
  return out;
}

PointGroups GroupPoints(const torch::Tensor& points, const torch::Tensor& crop_centres,
                        const std::vector<double>& radii, int64_t m, int64_t k) {
  using torch::indexing::Slice;
  const int64_t batch = points.size(0), n = points.size(1);
  const auto xyz = points.detach().index({Slice(), Slice(), Slice(0, 3)}).to(torch::kFloat32).contiguous();
  const auto centre = crop_centres.detach().to(torch::kFloat32).contiguous();
  auto centres = torch::empty({batch, m}, torch::kInt64);
  auto groups = torch::empty({batch, m, k}, torch::kInt64);
  for (int64_t b = 0; b < batch; ++b) {
    const float* p = xyz.data_ptr<float>() + b * n * 3;
    const std::vector<int64_t> candidates = CropToBall(p, n, centre.data_ptr<float>() + 3 * b, radii[b], k);
    const std::vector<int64_t> c = FarthestPointSample(p, candidates, m);
    const std::vector<int64_t> g = KNearest(p, candidates, c, k);
    std::copy(c.begin(), c.end(), centres.data_ptr<int64_t>() + b * m);
    std::copy(g.begin(), g.end(), groups.data_ptr<int64_t>() + b * m * k);
  }
  return {centres, groups};
}

double DrsRadius(const ModelConfig& model, double t, bool drs_active) {
  if (!model.drs || !drs_active) return kGlobalRadius;
  if (model.drs_global_at_high_noise && t > model.drs_global_above) return kGlobalRadius;
  const double i = 1.0 - t;
  return (1.0 - i) * (model.drs_r0 - model.drs_r_min) + model.drs_r_min;
}

bool DrsActiveAtStep(const ModelConfig& model, int64_t step, int64_t total_steps) {
  if (!model.drs) return false;
  return static_cast<double>(step) >= model.curriculum_fraction * static_cast<double>(total_steps);
}

}  // namespace mjbench::flow2act
