// RLBench's SpawnBoundary on a plane (rlbench/backend/spawn_boundary.py): objects are dropped one
// by one at random inside a rectangle of the task base, each turned by a random yaw, kept wholly
// inside the rectangle, clear of the objects placed before and at least `min_distance` from their
// centres.
//
// As RLBench does it, for each try: a yaw is drawn from [min_yaw, max_yaw]; the object's footprint
// (its bounding rectangle, centred on its origin) turned by that yaw gives an axis-aligned box
// that must fit in the boundary; the position is drawn uniformly where that box fits; the try
// fails if the turned footprint overlaps one placed before, or the centres are closer than
// min_distance. After 100 failed tries of either kind, Place() throws PlacementError (RLBench's
// BoundaryError, after which it resets the episode again).
//
// Simplified: RLBench tests the objects' actual shapes against each other; footprints here are
// their bounding rectangles, which is exact for the boxes and squares tasks place and slightly
// conservative for round objects.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "sim/random.h"

namespace mjbench::tasks::parts {

class SpawnBoundary {
 public:
  // The rectangle's centre and half sizes, in the task base's frame (metres).
  SpawnBoundary(const Eigen::Vector2d& centre, const Eigen::Vector2d& half_size);

  struct Placement {
    Eigen::Vector2d position;  // the object's origin, in the task base's frame
    double yaw = 0.0;          // its turn about the base's z
  };
  // Places an object whose footprint has these half sizes (along its own x and y). RLBench's
  // defaults: any yaw, min_distance 0.01.
  Placement Place(sim::Rng& rng, const Eigen::Vector2d& footprint_half, double min_distance = 0.01,
                  double min_yaw = -3.14, double max_yaw = 3.14);
  void Clear() { placed_.clear(); }

 private:
  struct Placed {
    Placement at;
    Eigen::Vector2d half;
  };
  Eigen::Vector2d centre_, half_size_;
  std::vector<Placed> placed_;
};

}  // namespace mjbench::tasks::parts
