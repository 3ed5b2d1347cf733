#include "sim/gripper.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace mjbench::sim {
namespace {

// Axis-aligned box in some frame.
struct Box3 {
  Vec3 min = Vec3::Constant(1e300);
  Vec3 max = Vec3::Constant(-1e300);
  void Add(const Vec3& center, const Vec3& half) {
    min = min.cwiseMin(center - half);
    max = max.cwiseMax(center + half);
  }
  bool Empty() const { return (min.array() > max.array()).any(); }
  bool Overlaps(const Box3& o) const {
    return (min.array() < o.max.array()).all() && (o.min.array() < max.array()).all();
  }
};

Eigen::Matrix3d XMat(const mjtNum* m9) {
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R(i, j) = m9[3 * i + j];
  }
  return R;
}

// A geom's bounding box in the frame (p, R): exact for boxes, conservative for the other types.
// Planes (infinite) return false.
bool GeomBoxInFrame(const mjModel* m, const mjData* d, int g, const Vec3& p, const Eigen::Matrix3d& R, Vec3* center,
                    Vec3* half) {
  const Vec3 c(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
  const Eigen::Matrix3d Rg = R.transpose() * XMat(d->geom_xmat + 9 * g);
  const Vec3 s(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]);
  *center = R.transpose() * (c - p);
  switch (m->geom_type[g]) {
    case mjGEOM_PLANE:
    case mjGEOM_HFIELD:
      return false;
    case mjGEOM_BOX:
    case mjGEOM_ELLIPSOID:
      *half = Rg.cwiseAbs() * s;
      return true;
    case mjGEOM_SPHERE:
      *half = Vec3::Constant(s.x());
      return true;
    case mjGEOM_CAPSULE:
    case mjGEOM_CYLINDER:
      *half = Rg.col(2).cwiseAbs() * s.y() + Vec3::Constant(s.x());
      return true;
    default:
      *half = Vec3::Constant(m->geom_rbound[g]);
      return true;
  }
}

}  // namespace

Gripper::Gripper(Simulation& sim, GripperOptions options) : sim_(sim), options_(options) {}

bool Gripper::IsOpen() const {
  const double width = sim_.scene().robot().gripper_open_width;
  if (!sim_.has_gripper() || width <= 0) return true;
  return sim_.FingerOpening() > options_.open_fraction * width;
}

bool Gripper::StepTicks(int ticks, const StepCallback& callback) {
  for (int t = 0; t < ticks; ++t) {
    sim_.Step(options_.steps_per_tick);
    if (callback && callback(sim_)) return true;
  }
  return false;
}

bool Gripper::MoveFingers(double opening, const StepCallback& callback) {
  const RobotIndex& r = sim_.scene().robot();
  const int dof = sim_.model()->jnt_dofadr[r.gripper_joints.front()];
  sim_.SetGripperTarget(opening);
  const double start = sim_.time();
  const int steps = std::max(1, options_.steps_per_tick);
  int step = 0;
  while (sim_.time() - start < options_.timeout_s) {
    sim_.Step(1);
    if (++step % steps == 0 && callback && callback(sim_)) return true;
    // Reached, or stopped by contact (a grasped object, an obstacle).
    if (std::abs(sim_.FingerOpening() - opening) < 1e-3) break;
    if (sim_.time() - start >= options_.stall_after_s && std::abs(sim_.data()->qvel[dof]) < options_.stall_speed) break;
  }
  return false;
}

bool Gripper::Close(const StepCallback& callback) {
  if (!sim_.has_gripper()) return false;
  if (MoveFingers(0.0, callback)) return true;
  for (int body : BodiesBetweenFingers()) Attach(body);
  return false;
}

bool Gripper::Open(const StepCallback& callback) {
  if (!sim_.has_gripper()) return false;
  ReleaseAll();
  if (MoveFingers(sim_.scene().robot().gripper_open_width, callback)) return true;
  return StepTicks(options_.drop_ticks, callback);
}

std::vector<int> Gripper::BodiesBetweenFingers() const {
  const mjModel* m = sim_.model();
  const mjData* d = sim_.data();
  const RobotIndex& r = sim_.scene().robot();
  std::vector<int> found;
  if (r.hand_body < 0 || r.gripper_joints.size() < 2) return found;
  const Vec3 hp(d->xpos[3 * r.hand_body], d->xpos[3 * r.hand_body + 1], d->xpos[3 * r.hand_body + 2]);
  const Eigen::Matrix3d hR = XMat(d->xmat + 9 * r.hand_body);

  // Bounding box of each finger's collision geoms in the hand frame.
  std::array<Box3, 2> fingers;
  for (int k = 0; k < 2; ++k) {
    const int body = m->jnt_bodyid[r.gripper_joints[k]];
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_bodyid[g] != body || m->geom_contype[g] == 0) continue;
      Vec3 c, h;
      if (GeomBoxInFrame(m, d, g, hp, hR, &c, &h)) fingers[k].Add(c, h);
    }
  }
  if (fingers[0].Empty() || fingers[1].Empty()) return found;

  // The gap: along the axis that separates the fingers, between their inner faces; across it,
  // the extent the pads share.
  const Vec3 c0 = 0.5 * (fingers[0].min + fingers[0].max);
  const Vec3 c1 = 0.5 * (fingers[1].min + fingers[1].max);
  int axis = 0;
  (c1 - c0).cwiseAbs().maxCoeff(&axis);
  const Box3& lo = c0[axis] < c1[axis] ? fingers[0] : fingers[1];
  const Box3& hi = c0[axis] < c1[axis] ? fingers[1] : fingers[0];
  Box3 gap;
  gap.min = fingers[0].min.cwiseMax(fingers[1].min);
  gap.max = fingers[0].max.cwiseMin(fingers[1].max);
  gap.min[axis] = std::min(lo.max[axis], hi.min[axis]);
  gap.max[axis] = std::max(lo.max[axis], hi.min[axis]);
  gap.min -= Vec3::Constant(options_.proximity_margin);
  gap.max += Vec3::Constant(options_.proximity_margin);

  for (const auto& [body, weld] : sim_.scene().grasp_welds()) {
    (void)weld;
    const Vec3 origin = hR.transpose() * (Vec3(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]) - hp);
    bool inside = (origin.array() > gap.min.array()).all() && (origin.array() < gap.max.array()).all();
    for (int g = 0; g < m->ngeom && !inside; ++g) {
      if (m->geom_bodyid[g] != body) continue;
      Vec3 c, h;
      if (!GeomBoxInFrame(m, d, g, hp, hR, &c, &h)) continue;
      Box3 box;
      box.Add(c, h);
      inside = box.Overlaps(gap);
    }
    if (inside) found.push_back(body);
  }
  return found;
}

bool Gripper::Attach(int body_id) {
  const int weld = sim_.scene().GraspWeld(body_id);
  if (weld < 0) return false;
  const mjData* d = sim_.data();
  // eq_data of a 2.2 weld: anchor (3), relative pose of body2 in body1 (3 + 4), torque scale.
  const mjModel* m = sim_.model();
  const int b1 = m->eq_obj1id[weld];
  const int b2 = m->eq_obj2id[weld];
  mjtNum inv_pos[3], inv_quat[4];
  mju_negPose(inv_pos, inv_quat, d->xpos + 3 * b1, d->xquat + 4 * b1);
  mjtNum rel_pos[3], rel_quat[4];
  mju_mulPose(rel_pos, rel_quat, inv_pos, inv_quat, d->xpos + 3 * b2, d->xquat + 4 * b2);
  sim_.scene().ActivateWeld(weld, Vec3(rel_pos[0], rel_pos[1], rel_pos[2]),
                            Quat(rel_quat[0], rel_quat[1], rel_quat[2], rel_quat[3]));
  return true;
}

void Gripper::Release(int body_id) {
  const int weld = sim_.scene().GraspWeld(body_id);
  if (weld >= 0) sim_.scene().DeactivateWeld(weld);
}

void Gripper::ReleaseAll() {
  for (const auto& [body, weld] : sim_.scene().grasp_welds()) {
    (void)body;
    sim_.scene().DeactivateWeld(weld);
  }
}

bool Gripper::NothingGrasped() const { return GraspedBodies().empty(); }

bool Gripper::Grasped(int body_id) const {
  const int weld = sim_.scene().GraspWeld(body_id);
  return weld >= 0 && sim_.scene().WeldActive(weld);
}

std::vector<int> Gripper::GraspedBodies() const { return sim::GraspedBodies(sim_.scene()); }

std::vector<int> GraspedBodies(const Scene& scene) {
  std::vector<int> bodies;
  for (const auto& [body, weld] : scene.grasp_welds()) {
    if (scene.model()->eq_active[weld] != 0) bodies.push_back(body);
  }
  return bodies;
}

}  // namespace mjbench::sim
