#include "tasks/parts/spawn_boundary.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Geometry>

#include "tasks/task.h"

namespace mjbench::tasks::parts {
namespace {

constexpr int kMaxTries = 100;  // RLBench's SpawnBoundary.MAX_SAMPLES

Eigen::Matrix2d Rotation(double yaw) { return Eigen::Rotation2Dd(yaw).toRotationMatrix(); }

// Do two turned rectangles overlap? Separating axes: the four edge directions.
bool Overlap(const Eigen::Vector2d& pa, double ya, const Eigen::Vector2d& ha, const Eigen::Vector2d& pb, double yb,
             const Eigen::Vector2d& hb) {
  const Eigen::Matrix2d ra = Rotation(ya), rb = Rotation(yb);
  const Eigen::Vector2d d = pb - pa;
  for (const Eigen::Matrix2d* r : {&ra, &rb}) {
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d axis = r->col(k);
      const double reach_a = std::abs(ra.col(0).dot(axis)) * ha.x() + std::abs(ra.col(1).dot(axis)) * ha.y();
      const double reach_b = std::abs(rb.col(0).dot(axis)) * hb.x() + std::abs(rb.col(1).dot(axis)) * hb.y();
      if (std::abs(d.dot(axis)) >= reach_a + reach_b) return false;
    }
  }
  return true;
}

}  // namespace

SpawnBoundary::SpawnBoundary(const Eigen::Vector2d& centre, const Eigen::Vector2d& half_size)
    : SpawnBoundary(std::vector<Rectangle>{{centre, half_size}}) {}

SpawnBoundary::SpawnBoundary(std::vector<Rectangle> rectangles) : rectangles_(std::move(rectangles)) {
  for (const Rectangle& r : rectangles_) {
    if (!(r.half_size.x() > 0 && r.half_size.y() > 0)) {
      throw std::invalid_argument("a spawn boundary rectangle has half sizes (" + std::to_string(r.half_size.x()) +
                                  ", " + std::to_string(r.half_size.y()) + "); expected both > 0");
    }
    total_area_ += 4 * r.half_size.x() * r.half_size.y();
  }
  if (rectangles_.empty()) throw std::invalid_argument("a spawn boundary needs at least one rectangle");
}

void SpawnBoundary::Reserve(const Eigen::Vector2d& position, double yaw, const Eigen::Vector2d& footprint_half) {
  placed_.push_back({{position, yaw}, footprint_half, false});
}

SpawnBoundary::Placement SpawnBoundary::Place(sim::Rng& rng, const Eigen::Vector2d& footprint_half, double min_distance,
                                              double min_yaw, double max_yaw) {
  int boundary_fails = kMaxTries, collision_fails = kMaxTries;
  while (boundary_fails > 0 && collision_fails > 0) {
    // One draw picks the rectangle by area (a single rectangle draws nothing).
    const Rectangle* in = &rectangles_.back();
    if (rectangles_.size() > 1) {
      double pick = rng.Uniform() * total_area_;
      for (const Rectangle& r : rectangles_) {
        pick -= 4 * r.half_size.x() * r.half_size.y();
        if (pick < 0) {
          in = &r;
          break;
        }
      }
    }
    const Eigen::Vector2d& centre = in->centre;
    const Eigen::Vector2d& half_size = in->half_size;
    Placement p;
    p.yaw = rng.Uniform(min_yaw, max_yaw);
    const Eigen::Matrix2d r = Rotation(p.yaw);
    const Eigen::Vector2d box = r.cwiseAbs() * footprint_half;  // half sizes of the turned footprint's box
    if ((box.array() > half_size.array()).any()) {
      --boundary_fails;
      continue;
    }
    const Eigen::Vector2d room = half_size - box;
    p.position = centre + Eigen::Vector2d(rng.Uniform(-room.x(), room.x()), rng.Uniform(-room.y(), room.y()));
    bool collides = false, too_close = false;
    for (const Placed& q : placed_) {
      collides = collides || Overlap(p.position, p.yaw, footprint_half, q.at.position, q.at.yaw, q.half);
      too_close = too_close || (q.keeps_distance && (p.position - q.at.position).norm() < min_distance);
    }
    if (collides) {
      --collision_fails;
    } else if (too_close) {
      --boundary_fails;  // as RLBench counts it
    } else {
      placed_.push_back({p, footprint_half, true});
      return p;
    }
  }
  throw PlacementError(boundary_fails <= 0 ? "an object does not fit the spawn boundary"
                                           : "an object collides with the others in the spawn boundary");
}

}  // namespace mjbench::tasks::parts
