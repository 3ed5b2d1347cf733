// The conversions that the Python module (module.cc) and Python policies in sweeps
// (python_policy.cc) share: an observation as RLBench's Observation fields (numpy arrays), and a
// 9-value action from Python. Both sides build Python objects from the same fields, so a policy
// sees in a sweep what it saw through mjbench.Environment.
#pragma once

#include <array>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "planner/action.h"
#include "sim/observation.h"

namespace mjbench::python {

// A numpy array of `shape` holding a copy of `values` (which must fill it).
template <class T>
pybind11::array_t<T> ToArray(const std::vector<T>& values, const std::vector<pybind11::ssize_t>& shape) {
  pybind11::array_t<T> a(shape);
  if (static_cast<size_t>(a.size()) != values.size()) {
    throw std::logic_error(std::to_string(values.size()) + " values for an array of " + std::to_string(a.size()));
  }
  std::memcpy(a.mutable_data(), values.data(), values.size() * sizeof(T));
  return a;
}

// Which images the cameras give (RLBench's CameraConfig switches): the others are None.
struct ImageKinds {
  bool rgb = true, depth = true, point_cloud = true, mask = true;
};

// RLBench's Observation (rlbench/backend/observation.py) as name -> value: per camera of
// sim::AllCameraNames() CAM_rgb [H, W, 3] uint8, CAM_depth [H, W] float32 metres, CAM_point_cloud
// [H, W, 3] float32 world frame, CAM_mask [H, W] int32 body ids (None where the camera or the kind
// is not rendered); the robot's state; misc with each rendered camera's CAM_camera_intrinsics,
// extrinsics, near and far, and variation_index; time.
pybind11::dict ObservationFields(const sim::Observation& observation, const ImageKinds& kinds, int variation,
                                 double ignore_collisions);

// The action's 9 values [x, y, z, qx, qy, qz, qw, gripper_open, ignore_collisions] from any
// array-like of numbers; throws planner::InvalidActionError naming what is wrong (not an array of
// numbers, a shape other than (9,)). Values are not checked: NaN and non-unit quaternions pass.
std::array<double, planner::KeyframeAction::kVectorSize> ActionValues(const pybind11::handle& value);

// The 9 values as an action without the checks of KeyframeAction::FromVector: a non-finite or
// non-unit one stays so, for the evaluation to record (policy_nan, invalid_action); a quaternion
// within its tolerance of unit is normalised, as there.
planner::KeyframeAction UncheckedAction(const std::array<double, planner::KeyframeAction::kVectorSize>& v);

}  // namespace mjbench::python
