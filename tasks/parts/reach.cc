#include "tasks/parts/reach.h"

#include <cmath>

namespace mjbench::tasks::parts {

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
