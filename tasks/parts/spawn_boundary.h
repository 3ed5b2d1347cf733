// RLBench's SpawnBoundary on a plane (rlbench/backend/spawn_boundary.py): objects are dropped one
// by one at random inside one of its rectangles of the task base, each turned by a random yaw, kept
// wholly inside the rectangle, clear of the objects placed before and at least `min_distance` from
// their centres.
//
// As RLBench does it, for each try: a rectangle is picked with a probability proportional to its
// area; a yaw is drawn from [min_yaw, max_yaw]; the object's footprint
// (its bounding rectangle, centred on its origin) turned by that yaw gives an axis-aligned box
// that must fit in the boundary; the position is drawn uniformly where that box fits; the try
// fails if the turned footprint overlaps one placed before, or the centres are closer than
// min_distance. After 100 failed tries of either kind, Place() throws PlacementError (RLBench's
// BoundaryError, after which it resets the episode again).
//
// Simplified: RLBench tests the objects' actual shapes against each other; footprints here are
// their bounding rectangles, which is exact for the boxes and squares tasks place and slightly
// conservative for round objects. RLBench checks an object only against those placed in the same
// rectangle, so objects in two touching rectangles can start interpenetrating; here every object
// placed is checked, whichever rectangle it went to (MuJoCo would launch interpenetrating boxes).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "sim/random.h"

namespace mjbench::tasks::parts {

class SpawnBoundary {
 public:
  // A rectangle's centre and half sizes, in the task base's frame (metres).
  struct Rectangle {
    Eigen::Vector2d centre;
    Eigen::Vector2d half_size;
  };
  SpawnBoundary(const Eigen::Vector2d& centre, const Eigen::Vector2d& half_size);
  // Throws std::invalid_argument without a rectangle or with one of no area.
  explicit SpawnBoundary(std::vector<Rectangle> rectangles);

  struct Placement {
    Eigen::Vector2d position;  // the object's origin, in the task base's frame
    double yaw = 0.0;          // its turn about the base's z
  };
  // Places an object whose footprint has these half sizes (along its own x and y). RLBench's
  // defaults: any yaw, min_distance 0.01.
  Placement Place(sim::Rng& rng, const Eigen::Vector2d& footprint_half, double min_distance = 0.01,
                  double min_yaw = -3.14, double max_yaw = 3.14);
  // Keeps later objects clear of a footprint that is not placed here (a fixed part of the task),
  // as if it had been placed: no draw, no minimum distance to it.
  void Reserve(const Eigen::Vector2d& position, double yaw, const Eigen::Vector2d& footprint_half);
  void Clear() { placed_.clear(); }

 private:
  struct Placed {
    Placement at;
    Eigen::Vector2d half;
    bool keeps_distance = true;  // false for a reserved footprint
  };
  std::vector<Rectangle> rectangles_;
  double total_area_ = 0.0;
  std::vector<Placed> placed_;
};

}  // namespace mjbench::tasks::parts
