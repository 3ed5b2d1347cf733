#include "tasks/push_parts.h"

#include <cmath>

namespace mjbench::tasks::parts {

sim::Geom Box(const std::string& name, const sim::Vec3& half, const sim::Vec3& pos, const sim::Rgba& rgba) {
  sim::Geom g;
  g.name = name;
  g.type = sim::GeomType::kBox;
  g.size = half;
  g.pos = pos;
  g.rgba = rgba;
  g.friction = kFriction;
  return g;
}

sim::Geom Cylinder(const std::string& name, double radius, double half_length, const sim::Vec3& pos,
                   const sim::Rgba& rgba, const sim::Quat& quat) {
  sim::Geom g;
  g.name = name;
  g.type = sim::GeomType::kCylinder;
  g.size = sim::Vec3(radius, half_length, 0);
  g.pos = pos;
  g.quat = quat;
  g.rgba = rgba;
  g.friction = kFriction;
  return g;
}

sim::Geom Visual(sim::Geom geom) {
  geom.contype = 0;
  geom.conaffinity = 0;
  geom.mass = 0.0;
  return geom;
}

sim::Quat Yaw(double yaw) { return sim::Quat(Eigen::AngleAxisd(yaw, sim::Vec3::UnitZ())); }

double WrapAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a < 0) a += 2.0 * M_PI;
  return a - M_PI;
}

double SymmetricYaw(double yaw) {
  yaw = WrapAngle(yaw);
  if (yaw >= M_PI / 2) yaw -= M_PI;
  if (yaw < -M_PI / 2) yaw += M_PI;
  return yaw;
}

void RequireReach(const Episode& e, const sim::Vec3& p, double min_radius, double max_radius) {
  sim::Vec3 d = p - e.scene().options().robot_base;
  d.z() = 0;
  if (d.norm() < min_radius || d.norm() > max_radius) throw PlacementError("a tool target is out of comfortable reach");
}

double WristEstimate(const Episode& e, const sim::Vec3& p, double yaw) {
  const sim::Vec3 d = p - e.scene().options().robot_base;
  return 0.785 - yaw + 1.3 * std::atan2(d.y(), d.x());
}

}  // namespace mjbench::tasks::parts
