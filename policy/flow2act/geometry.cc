#include "policy/flow2act/geometry.h"

#include <algorithm>
#include <cmath>

#include "sim/scene.h"

namespace mjbench::flow2act {

torch::Tensor Workspace::Normalize(const torch::Tensor& p) const {
  const auto lo = torch::tensor({min[0], min[1], min[2]}, torch::kFloat64).to(p.dtype());
  const auto hi = torch::tensor({max[0], max[1], max[2]}, torch::kFloat64).to(p.dtype());
  return 2 * (p - lo) / (hi - lo) - 1;
}

torch::Tensor Workspace::Denormalize(const torch::Tensor& p_hat) const {
  const auto lo = torch::tensor({min[0], min[1], min[2]}, torch::kFloat64).to(p_hat.dtype());
  const auto hi = torch::tensor({max[0], max[1], max[2]}, torch::kFloat64).to(p_hat.dtype());
  return (p_hat + 1) / 2 * (hi - lo) + lo;
}

double Workspace::Scale() const {
  double widest = 0;
  for (int i = 0; i < 3; ++i) widest = std::max(widest, max[i] - min[i]);
  return widest / 2;
}

Workspace DefaultWorkspace(double margin) {
  const sim::Bounds b = sim::ActionBounds();
  Workspace w;
  for (int i = 0; i < 3; ++i) {
    w.min[i] = b.min[i] - margin;
    w.max[i] = b.max[i] + margin;
  }
  return w;
}

torch::Tensor RotationTo6D(const torch::Tensor& R) {
  // Columns 0 and 1: R[..., :, 0] then R[..., :, 1].
  return torch::cat({R.select(-1, 0), R.select(-1, 1)}, -1);
}

torch::Tensor RotationFrom6D(const torch::Tensor& six) {
  using torch::indexing::Slice;
  const auto a1 = six.index({"...", Slice(0, 3)});
  const auto a2 = six.index({"...", Slice(3, 6)});
  const auto eps = 1e-8;
  const auto x = a1 / a1.norm(2, -1, true).clamp_min(eps);
  auto z = torch::cross(x, a2, -1);
  z = z / z.norm(2, -1, true).clamp_min(eps);
  const auto y = torch::cross(z, x, -1);
  return torch::stack({x, y, z}, -1);
}

torch::Tensor QuaternionToRotation(const torch::Tensor& q) {
  const auto qn = q / q.norm(2, -1, true);
  const auto w = qn.select(-1, 0), x = qn.select(-1, 1), y = qn.select(-1, 2), z = qn.select(-1, 3);
  const auto r0 = torch::stack({1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)}, -1);
  const auto r1 = torch::stack({2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)}, -1);
  const auto r2 = torch::stack({2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}, -1);
  return torch::stack({r0, r1, r2}, -2);
}

torch::Tensor RotationToQuaternion(const torch::Tensor& R) {
  // Shepperd's method per element (branching on the largest diagonal term keeps it well conditioned).
  const auto flat = R.reshape({-1, 3, 3}).to(torch::kFloat64).contiguous();
  auto out = torch::empty({flat.size(0), 4}, torch::kFloat64);
  auto a = flat.accessor<double, 3>();
  auto o = out.accessor<double, 2>();
  for (int64_t i = 0; i < flat.size(0); ++i) {
    const double m00 = a[i][0][0], m11 = a[i][1][1], m22 = a[i][2][2], tr = m00 + m11 + m22;
    double w, x, y, z;
    if (tr > 0) {
      const double s = std::sqrt(tr + 1.0) * 2;
      w = 0.25 * s, x = (a[i][2][1] - a[i][1][2]) / s, y = (a[i][0][2] - a[i][2][0]) / s,
      z = (a[i][1][0] - a[i][0][1]) / s;
    } else if (m00 > m11 && m00 > m22) {
      const double s = std::sqrt(1.0 + m00 - m11 - m22) * 2;
      w = (a[i][2][1] - a[i][1][2]) / s, x = 0.25 * s, y = (a[i][0][1] + a[i][1][0]) / s,
      z = (a[i][0][2] + a[i][2][0]) / s;
    } else if (m11 > m22) {
      const double s = std::sqrt(1.0 + m11 - m00 - m22) * 2;
      w = (a[i][0][2] - a[i][2][0]) / s, x = (a[i][0][1] + a[i][1][0]) / s, y = 0.25 * s,
      z = (a[i][1][2] + a[i][2][1]) / s;
    } else {
      const double s = std::sqrt(1.0 + m22 - m00 - m11) * 2;
      w = (a[i][1][0] - a[i][0][1]) / s, x = (a[i][0][2] + a[i][2][0]) / s, y = (a[i][1][2] + a[i][2][1]) / s,
      z = 0.25 * s;
    }
    const double sign = w < 0 ? -1.0 : 1.0;
    const double n = std::sqrt(w * w + x * x + y * y + z * z);
    o[i][0] = sign * w / n, o[i][1] = sign * x / n, o[i][2] = sign * y / n, o[i][3] = sign * z / n;
  }
  auto shape = R.sizes().vec();
  shape.pop_back();
  shape.back() = 4;
  return out.reshape(shape).to(R.dtype());
}

}  // namespace mjbench::flow2act
