// parts::SpawnBoundary: RLBench's way of dropping objects into a rectangle.
#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "tasks/parts/spawn_boundary.h"
#include "tasks/task.h"

namespace mjbench::tasks::parts {
namespace {

// The corners of a turned footprint.
std::vector<Eigen::Vector2d> Corners(const SpawnBoundary::Placement& p, const Eigen::Vector2d& half) {
  const Eigen::Matrix2d r = Eigen::Rotation2Dd(p.yaw).toRotationMatrix();
  std::vector<Eigen::Vector2d> out;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) out.push_back(p.position + r * Eigen::Vector2d(sx * half.x(), sy * half.y()));
  }
  return out;
}

// Whether a point is inside a turned footprint (strictly, by a margin).
bool Inside(const Eigen::Vector2d& q, const SpawnBoundary::Placement& p, const Eigen::Vector2d& half) {
  const Eigen::Vector2d local = Eigen::Rotation2Dd(-p.yaw).toRotationMatrix() * (q - p.position);
  return std::abs(local.x()) < half.x() - 1e-9 && std::abs(local.y()) < half.y() - 1e-9;
}

TEST(SpawnBoundaryTest, FootprintsStayInsideApartAndFarEnough) {
  const Eigen::Vector2d centre(0.1, -0.05), half_size(0.258, 0.339), footprint(0.05, 0.05);
  for (uint64_t seed = 0; seed < 50; ++seed) {
    sim::Rng rng(seed);
    SpawnBoundary boundary(centre, half_size);
    std::vector<SpawnBoundary::Placement> placed;
    for (int k = 0; k < 3; ++k) placed.push_back(boundary.Place(rng, footprint, 0.1));
    for (size_t a = 0; a < placed.size(); ++a) {
      for (const Eigen::Vector2d& c : Corners(placed[a], footprint)) {
        EXPECT_LE((c - centre).cwiseAbs().x(), half_size.x() + 1e-12);
        EXPECT_LE((c - centre).cwiseAbs().y(), half_size.y() + 1e-12);
      }
      for (size_t b = 0; b < a; ++b) {
        EXPECT_GE((placed[a].position - placed[b].position).norm(), 0.1);
        // Two squares at least 0.1 m apart (more than either's half diagonal, 0.071 m) overlap
        // only if a corner of one is inside the other.
        for (const Eigen::Vector2d& c : Corners(placed[a], footprint)) EXPECT_FALSE(Inside(c, placed[b], footprint));
        for (const Eigen::Vector2d& c : Corners(placed[b], footprint)) EXPECT_FALSE(Inside(c, placed[a], footprint));
      }
    }
  }
}

TEST(SpawnBoundaryTest, YawsComeFromTheirRangeAndTheSameSeedGivesTheSamePlacements) {
  sim::Rng a(7), b(7);
  SpawnBoundary first(Eigen::Vector2d::Zero(), Eigen::Vector2d(0.2, 0.2));
  SpawnBoundary second(Eigen::Vector2d::Zero(), Eigen::Vector2d(0.2, 0.2));
  for (int k = 0; k < 4; ++k) {
    const auto p = first.Place(a, Eigen::Vector2d(0.02, 0.03), 0.05, -0.5, 0.25);
    const auto q = second.Place(b, Eigen::Vector2d(0.02, 0.03), 0.05, -0.5, 0.25);
    EXPECT_EQ(p.position, q.position);
    EXPECT_EQ(p.yaw, q.yaw);
    EXPECT_GE(p.yaw, -0.5);
    EXPECT_LE(p.yaw, 0.25);
  }
}

TEST(SpawnBoundaryTest, SeveralRectanglesArePickedByAreaAndAReservedFootprintIsKeptClear) {
  // A large rectangle and a small one, 9:1 in area, far apart.
  const std::vector<SpawnBoundary::Rectangle> rectangles = {{{0.0, 0.0}, {0.3, 0.3}}, {{1.0, 0.0}, {0.1, 0.1}}};
  int in_small = 0;
  for (uint64_t seed = 0; seed < 400; ++seed) {
    sim::Rng rng(seed);
    SpawnBoundary boundary(rectangles);
    boundary.Reserve(Eigen::Vector2d::Zero(), 0.0, Eigen::Vector2d(0.1, 0.1));  // the large one's middle
    const auto p = boundary.Place(rng, Eigen::Vector2d(0.02, 0.02), 0.01, 0.0, 0.0);
    const bool small = p.position.x() > 0.5;
    in_small += small ? 1 : 0;
    const Eigen::Vector2d offset =
        (p.position - (small ? Eigen::Vector2d(1.0, 0.0) : Eigen::Vector2d::Zero())).cwiseAbs();
    const double half = small ? 0.1 : 0.3;
    EXPECT_LE(offset.maxCoeff(), half - 0.02 + 1e-12);
    if (!small) {
      EXPECT_GE(offset.maxCoeff(), 0.1 + 0.02);  // clear of the reserved square
    }
  }
  // About a tenth of the first tries go to the small one (the large one also refuses some tries).
  EXPECT_GT(in_small, 25);
  EXPECT_LT(in_small, 75);
  EXPECT_THROW(SpawnBoundary(std::vector<SpawnBoundary::Rectangle>{}), std::invalid_argument);
  EXPECT_THROW(SpawnBoundary(Eigen::Vector2d::Zero(), Eigen::Vector2d(0.1, 0.0)), std::invalid_argument);
}

TEST(SpawnBoundaryTest, AnObjectThatCannotFitIsAPlacementError) {
  sim::Rng rng(1);
  // Wider than the boundary whatever its yaw.
  SpawnBoundary small(Eigen::Vector2d::Zero(), Eigen::Vector2d(0.05, 0.05));
  EXPECT_THROW(small.Place(rng, Eigen::Vector2d(0.08, 0.08)), PlacementError);
  // Room for one 0.1 m square, not for a second one beside it.
  SpawnBoundary tight(Eigen::Vector2d::Zero(), Eigen::Vector2d(0.06, 0.06));
  tight.Place(rng, Eigen::Vector2d(0.05, 0.05), 0.01, 0.0, 0.0);
  EXPECT_THROW(tight.Place(rng, Eigen::Vector2d(0.05, 0.05), 0.01, 0.0, 0.0), PlacementError);
  // After Clear() the boundary is empty again.
  tight.Clear();
  EXPECT_NO_THROW(tight.Place(rng, Eigen::Vector2d(0.05, 0.05), 0.01, 0.0, 0.0));
}

}  // namespace
}  // namespace mjbench::tasks::parts
