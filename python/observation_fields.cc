#include "python/observation_fields.h"

#include <pybind11/stl.h>

#include <cmath>

#include "sim/scene.h"

namespace py = pybind11;

namespace mjbench::python {
namespace {

template <class Derived>
py::array_t<double> MatrixToArray(const Eigen::MatrixBase<Derived>& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto w = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) w(i, j) = m(i, j);
  }
  return a;
}

py::array_t<double> VectorToArray(const Eigen::VectorXd& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::memcpy(a.mutable_data(), v.data(), static_cast<size_t>(v.size()) * sizeof(double));
  return a;
}

}  // namespace

py::dict ObservationFields(const sim::Observation& o, const ImageKinds& kinds, int variation,
                           double ignore_collisions) {
  py::dict fields, misc;
  for (const std::string& name : sim::AllCameraNames()) {
    py::object rgb = py::none(), depth = py::none(), points = py::none(), mask = py::none();
    for (const sim::CameraFrame& f : o.cameras) {
      if (f.camera.name != name) continue;
      const py::ssize_t h = f.camera.height, w = f.camera.width;
      if (kinds.rgb && !f.rgb.empty()) rgb = ToArray(f.rgb, {h, w, 3});
      if (kinds.depth && !f.depth.empty()) depth = ToArray(f.depth, {h, w});
      if (kinds.point_cloud && !f.points.empty()) points = ToArray(f.points, {h, w, 3});
      if (kinds.mask && !f.mask.empty()) mask = ToArray(f.mask, {h, w});
      misc[py::str(name + "_camera_intrinsics")] = MatrixToArray(f.camera.Intrinsics());
      misc[py::str(name + "_camera_extrinsics")] = MatrixToArray(f.camera.extrinsics);
      misc[py::str(name + "_camera_near")] = f.camera.near;
      misc[py::str(name + "_camera_far")] = f.camera.far;
    }
    fields[py::str(name + "_rgb")] = rgb;
    fields[py::str(name + "_depth")] = depth;
    fields[py::str(name + "_point_cloud")] = points;
    fields[py::str(name + "_mask")] = mask;
  }
  misc["variation_index"] = variation;
  const sim::LowDimState& l = o.low_dim;
  fields["joint_positions"] = VectorToArray(l.joint_positions);
  fields["joint_velocities"] = VectorToArray(l.joint_velocities);
  fields["joint_forces"] = py::none();
  fields["gripper_open"] = l.gripper_open ? 1.0 : 0.0;
  const sim::Quat& q = l.gripper_orientation;
  fields["gripper_pose"] = ToArray<double>(
      {l.gripper_position.x(), l.gripper_position.y(), l.gripper_position.z(), q.x(), q.y(), q.z(), q.w()}, {7});
  Eigen::Matrix4d gripper = Eigen::Matrix4d::Identity();
  gripper.topLeftCorner<3, 3>() = q.toRotationMatrix();
  gripper.topRightCorner<3, 1>() = l.gripper_position;
  fields["gripper_matrix"] = MatrixToArray(gripper);
  fields["gripper_joint_positions"] = ToArray<double>({l.finger_positions[0], l.finger_positions[1]}, {2});
  fields["gripper_touch_forces"] = py::none();
  fields["task_low_dim_state"] = py::none();
  fields["ignore_collisions"] = ignore_collisions;
  fields["time"] = o.time;
  fields["misc"] = misc;
  return fields;
}

std::array<double, planner::KeyframeAction::kVectorSize> ActionValues(const py::handle& value) {
  using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
  Array a;
  try {
    a = Array::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!a) {
    PyErr_Clear();
    throw planner::InvalidActionError("action " + std::string(py::repr(value)) +
                                      " is not an array of numbers; expected 9 values [x, y, z, qx, qy, qz, qw, "
                                      "gripper_open, ignore_collisions]");
  }
  constexpr int n = planner::KeyframeAction::kVectorSize;
  if (a.ndim() != 1 || a.shape(0) != n) {
    std::string shape = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(a.shape(d));
    shape += a.ndim() == 1 ? ",)" : ")";
    throw planner::InvalidActionError("action has shape " + shape +
                                      "; expected (9,): [x, y, z, qx, qy, qz, qw, gripper_open, ignore_collisions]");
  }
  std::array<double, n> v;
  std::memcpy(v.data(), a.data(), sizeof v);
  return v;
}

planner::KeyframeAction UncheckedAction(const std::array<double, planner::KeyframeAction::kVectorSize>& v) {
  planner::KeyframeAction a;
  a.position = sim::Vec3(v[0], v[1], v[2]);
  a.orientation = sim::Quat(v[6], v[3], v[4], v[5]);  // Eigen's constructor takes w first
  if (std::abs(a.orientation.norm() - 1.0) <= planner::KeyframeAction::kQuaternionTolerance) a.orientation.normalize();
  a.gripper_open = v[7] > 0.5;
  a.ignore_collisions = v[8] > 0.5;
  return a;
}

}  // namespace mjbench::python
