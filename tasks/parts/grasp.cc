#include "tasks/parts/grasp.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tasks/parts/hand.h"

namespace mjbench::tasks::parts {

double GraspClearance(const sim::Vec3& grasp, double yaw, const std::vector<Column>& columns) {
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
  return clearance;
}

double ClearestGraspYaw(const sim::Vec3& grasp, const std::vector<double>& yaws, const std::vector<Column>& columns) {
  double best_yaw = yaws.front();
  double best = -std::numeric_limits<double>::infinity();
  for (double yaw : yaws) {
    const double clearance = GraspClearance(grasp, yaw, columns);
    if (clearance > best + 1e-9) {
      best = clearance;
      best_yaw = yaw;
    }
  }
  return best_yaw;
}

}  // namespace mjbench::tasks::parts
