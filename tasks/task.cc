#include "tasks/task.h"

#include <stdexcept>

namespace mjbench::tasks {

double Episode::base_yaw() const {
  const sim::Vec3 x = base_.orientation * sim::Vec3::UnitX();
  return std::atan2(x.y(), x.x());
}

void Episode::PlaceFree(const std::string& body, const sim::Vec3& position, const sim::Quat& orientation) {
  const mjModel* m = sim_.model();
  const int b = scene().BodyId(body);
  const int j = m->body_jntadr[b];
  if (j < 0 || m->jnt_type[j] != mjJNT_FREE) throw std::invalid_argument("body '" + body + "' has no free joint");
  double* q = sim_.data()->qpos + m->jnt_qposadr[j];
  const sim::Quat n = orientation.normalized();
  q[0] = position.x();
  q[1] = position.y();
  q[2] = position.z();
  q[3] = n.w();
  q[4] = n.x();
  q[5] = n.y();
  q[6] = n.z();
  double* v = sim_.data()->qvel + m->jnt_dofadr[j];
  for (int k = 0; k < 6; ++k) v[k] = 0.0;
}

void Episode::PlaceStatic(const std::string& body, const sim::Vec3& position, const sim::Quat& orientation) {
  scene().SetStaticBodyPose(scene().BodyId(body), position, orientation);
}

void Episode::SetJoint(const std::string& joint, double value) {
  const int j = mj_name2id(sim_.model(), mjOBJ_JOINT, joint.c_str());
  if (j < 0) throw std::invalid_argument("unknown joint '" + joint + "'");
  sim_.data()->qpos[sim_.model()->jnt_qposadr[j]] = value;
  sim_.data()->qvel[sim_.model()->jnt_dofadr[j]] = 0.0;
}

double Episode::Joint(const std::string& joint) const {
  const int j = mj_name2id(sim_.model(), mjOBJ_JOINT, joint.c_str());
  if (j < 0) throw std::invalid_argument("unknown joint '" + joint + "'");
  return sim_.data()->qpos[sim_.model()->jnt_qposadr[j]];
}

void Episode::SetBodyColor(const std::string& body, const sim::Rgba& rgba) {
  scene().SetBodyRgba(scene().BodyId(body), rgba);
}

void Episode::SetGeomColor(const std::string& geom, const sim::Rgba& rgba) {
  scene().SetGeomRgba(scene().GeomId(geom), rgba);
}

sim::Quat TopDownGrasp(double yaw) {
  // Home tool frame: z down, x towards the robot (-x world), y = +y world.
  Eigen::Matrix3d home;
  home.col(0) = sim::Vec3(-1, 0, 0);
  home.col(1) = sim::Vec3(0, 1, 0);
  home.col(2) = sim::Vec3(0, 0, -1);
  return (Eigen::AngleAxisd(yaw, sim::Vec3::UnitZ()) * sim::Quat(home)).normalized();
}

planner::KeyframeAction Keyframe(const sim::Vec3& position, const sim::Quat& orientation, bool open,
                                 bool ignore_collisions) {
  planner::KeyframeAction a;
  a.position = position;
  a.orientation = orientation.normalized();
  a.gripper_open = open;
  a.ignore_collisions = ignore_collisions;
  return a;
}

}  // namespace mjbench::tasks
