#include "tasks/parts/geometry.h"

#include <cmath>
#include <stdexcept>

namespace mjbench::tasks::parts {
namespace {

sim::Geom Make(const std::string& name, sim::GeomType type, const sim::Vec3& size, const sim::Vec3& pos,
               const sim::Quat& quat, const sim::Rgba& rgba, const std::optional<double>& mass) {
  if (name.empty()) throw std::invalid_argument("a task geom needs a name (masks and scene edits find geoms by name)");
  if (!size.allFinite() || (size.array() < 0).any()) {
    throw std::invalid_argument("geom '" + name + "': sizes must be finite and non-negative");
  }
  sim::Geom g;
  g.name = name;
  g.type = type;
  g.size = size;
  g.pos = pos;
  g.quat = quat;
  g.rgba = rgba;
  g.mass = mass;
  return g;
}

}  // namespace

sim::Geom Box(const BoxShape& s) { return Make(s.name, sim::GeomType::kBox, s.half, s.pos, s.quat, s.rgba, s.mass); }

sim::Geom Cylinder(const CylinderShape& s) {
  return Make(s.name, sim::GeomType::kCylinder, sim::Vec3(s.radius, s.half_length, 0), s.pos, s.quat, s.rgba, s.mass);
}

sim::Geom Capsule(const CapsuleShape& s) {
  return Make(s.name, sim::GeomType::kCapsule, sim::Vec3(s.radius, s.half_length, 0), s.pos, s.quat, s.rgba, s.mass);
}

sim::Geom Sphere(const SphereShape& s) {
  return Make(s.name, sim::GeomType::kSphere, sim::Vec3(s.radius, 0, 0), s.pos, sim::Quat::Identity(), s.rgba, s.mass);
}

sim::Geom Ellipsoid(const EllipsoidShape& s) {
  return Make(s.name, sim::GeomType::kEllipsoid, s.radii, s.pos, s.quat, s.rgba, s.mass);
}

sim::Geom BoxBetween(const std::string& name, const sim::Vec3& lo, const sim::Vec3& hi, const sim::Rgba& rgba) {
  return Box({.name = name, .half = (hi - lo) / 2, .pos = (hi + lo) / 2, .rgba = rgba});
}

void AddCutBox(sim::Body& body, const std::string& name, const sim::Vec3& lo, const sim::Vec3& hi,
               const std::array<int, 3>& pieces, const sim::Rgba& rgba) {
  const sim::Vec3 step = (hi - lo).cwiseQuotient(sim::Vec3(pieces[0], pieces[1], pieces[2]));
  for (int i = 0; i < pieces[0]; ++i) {
    for (int j = 0; j < pieces[1]; ++j) {
      for (int k = 0; k < pieces[2]; ++k) {
        const sim::Vec3 a = lo + sim::Vec3(i, j, k).cwiseProduct(step);
        body.geoms.push_back(
            BoxBetween(name + std::to_string(i) + std::to_string(j) + std::to_string(k), a, a + step, rgba));
      }
    }
  }
}

sim::Geom VisualOnly(sim::Geom geom) {
  geom.contype = 0;
  geom.conaffinity = 0;
  geom.mass = 0.0;
  return geom;
}

sim::Geom VisualShell(sim::Geom geom) {
  geom.contype = 0;
  geom.conaffinity = 0;
  return geom;
}

sim::Geom CollisionOnly(sim::Geom geom) {
  geom.group = 3;
  return geom;
}

sim::Quat Yaw(double yaw) { return sim::Quat(Eigen::AngleAxisd(yaw, sim::Vec3::UnitZ())); }

sim::Quat AxisAngle(const sim::Vec3& axis, double angle) { return sim::Quat(Eigen::AngleAxisd(angle, axis)); }

double WrapAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a < 0) a += 2.0 * M_PI;
  return a - M_PI;
}

sim::Quat FromAxes(const sim::Vec3& x, const sim::Vec3& y, const sim::Vec3& z) {
  Eigen::Matrix3d m;
  m.col(0) = x;
  m.col(1) = y;
  m.col(2) = z;
  return sim::Quat(m).normalized();
}

double NearestTurn(double angle, double period, double reference) {
  return reference + std::remainder(angle - reference, period);
}

double SymmetricYaw(double yaw) {
  yaw = WrapAngle(yaw);
  if (yaw >= M_PI / 2) yaw -= M_PI;
  if (yaw < -M_PI / 2) yaw += M_PI;
  return yaw;
}

}  // namespace mjbench::tasks::parts
