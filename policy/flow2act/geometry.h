// Action and point geometry: workspace normalisation and the continuous 6D rotation.
//
// Positions are mapped to [-1, 1] per axis by the workspace bounds, as 3D Diffuser Actor's and
// FlowRAM's code do (p_hat = 2 (p - min) / (max - min) - 1, the same map for actions, gripper
// history and points). Rotations are the first two columns of R, stacked as
// (R00 R10 R20 R01 R11 R21); Gram-Schmidt recovers R from any 6 numbers.
#pragma once

#include <array>

#include <torch/torch.h>

namespace mjbench::flow2act {

struct Workspace {
  std::array<double, 3> min = {0, 0, 0};
  std::array<double, 3> max = {1, 1, 1};

  // [..., 3] metres <-> normalised. Any leading shape; dtype kept.
  torch::Tensor Normalize(const torch::Tensor& p) const;
  torch::Tensor Denormalize(const torch::Tensor& p_hat) const;
  // A metric length in normalised units along the widest axis (for reporting radii).
  double Scale() const;
};

// The action bounds plus a margin (after 3D Diffuser Actor's gripper bounds, in its code).
Workspace DefaultWorkspace(double margin);

// [..., 3, 3] -> [..., 6] and back. Rotation6D of an orthonormal R round-trips exactly up to rounding.
torch::Tensor RotationTo6D(const torch::Tensor& R);
torch::Tensor RotationFrom6D(const torch::Tensor& six);
// Quaternions as (w, x, y, z) [..., 4] <-> rotation matrices.
torch::Tensor QuaternionToRotation(const torch::Tensor& q);
torch::Tensor RotationToQuaternion(const torch::Tensor& R);  // w >= 0

}  // namespace mjbench::flow2act
