#include "tasks/pick_parts.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mjbench::tasks::pick {
namespace {

// The Panda hand's collision box: half sizes across (along the opening) and along the pads.
constexpr double kHandHalfWidth = 0.1025;
constexpr double kHandHalfDepth = 0.02;

}  // namespace

sim::Geom Part(const std::string& name, sim::GeomType type, const sim::Vec3& size, const sim::Vec3& pos,
               const sim::Rgba& rgba) {
  sim::Geom g;
  g.name = name;
  g.type = type;
  g.size = size;
  g.pos = pos;
  g.rgba = rgba;
  return g;
}

sim::Geom Visual(sim::Geom geom) {
  geom.contype = geom.conaffinity = 0;
  return geom;
}

sim::Geom Hidden(sim::Geom geom) {
  geom.group = 3;
  return geom;
}

double NearestTurn(double angle, double period, double reference) {
  return reference + std::remainder(angle - reference, period);
}

double ClearestGraspYaw(const sim::Vec3& grasp, const std::vector<double>& yaws, const std::vector<Column>& columns) {
  double best_yaw = yaws.front();
  double best = -std::numeric_limits<double>::infinity();
  for (double yaw : yaws) {
    const sim::Vec3 across(-std::sin(yaw), std::cos(yaw), 0.0);  // TopDownGrasp's opening direction
    const sim::Vec3 along(std::cos(yaw), std::sin(yaw), 0.0);
    // A column is clear when it lies beyond the hand's box in either direction.
    double clearance = std::numeric_limits<double>::infinity();
    for (const Column& c : columns) {
      sim::Vec3 d = c.centre - grasp;
      d.z() = 0.0;
      clearance = std::min(clearance, std::max(std::abs(d.dot(across)) - kHandHalfWidth - c.radius,
                                               std::abs(d.dot(along)) - kHandHalfDepth - c.radius));
    }
    if (clearance > best + 1e-9) {
      best = clearance;
      best_yaw = yaw;
    }
  }
  return best_yaw;
}

}  // namespace mjbench::tasks::pick
