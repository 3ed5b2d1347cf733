// Collision checking of arm configurations: the robot's URDF collision shapes against the
// world's collision geoms (FCL), plus self-collision and grasped objects.
//
// World: every geom of the compiled model that can touch the robot (by MuJoCo's contype /
// conaffinity rule against the robot's collision geoms) and is not on a robot link; boxes,
// spheres, capsules, cylinders, ellipsoids, planes (as half-spaces) and meshes (as BVHs of the
// compiled mesh). World geoms stay where the state given to SetWorld() has them: shapes and sizes
// are read when the checker is built, placements (qpos) at every SetWorld(), and the scene's
// per-episode edits (static body poses, geom sizes: sim::Scene's edit API) whenever its revision
// changed since the last SetWorld().
//
// Robot: the collision shapes of ImportedRobot, placed by forward kinematics (mj_kinematics on a
// private mjData). Links that no arm joint moves (the base) are not checked against the world.
// Self-collision is checked between links more than two links apart in the kinematic tree,
// excluding hand/finger pairs. Attached (grasped) bodies move rigidly with the hand and are
// checked against the world.
//
// Clearance: world obstacles are inflated by CollisionOptions::padding (primitives and planes;
// meshes are not inflated). With edges checked so that no robot point moves more than twice the
// padding between checks (MotionBound), a path found free keeps the robot out of contact in
// between checks too, and leaves a margin for the servos' tracking error.
//
// Start contacts: like RLBench, which temporarily disables the collidable shapes the arm already
// touches before planning, pairs (robot or attached shape, world geom) that are in contact at the
// start configuration are ignored for the rest of that query (and so are self-collision pairs
// already touching). This is finer than RLBench (which disables the whole world shape), so the arm
// may leave a contact but not hit the same shape elsewhere with another link.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>
#include <Eigen/Core>

#include "sim/scene.h"

namespace mjbench::planner {

// Checker interface the motion planner uses.
class CollisionChecker {
 public:
  virtual ~CollisionChecker() = default;
  virtual int dof() const = 0;
  // True when the arm configuration q (dof() values) is free of collisions.
  virtual bool IsCollisionFree(std::span<const double> q) = 0;
  bool IsCollisionFree(const Eigen::VectorXd& q) {
    return IsCollisionFree(std::span<const double>(q.data(), q.size()));
  }
  // "link vs geom" for the first collision found at q; empty when q is free.
  virtual std::string DescribeCollision(const Eigen::VectorXd& q) = 0;
  // An upper bound on how far any point of the robot (or of a grasped body) travels along the
  // straight joint-space segment a -> b, in metres.
  virtual double MotionBound(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const = 0;
  // Number of IsCollisionFree calls so far.
  uint64_t checks() const { return checks_; }

 protected:
  uint64_t checks_ = 0;
};

struct CollisionQuery {
  std::vector<int> ignored_bodies;    // world bodies that are not obstacles (e.g. the object to grasp)
  std::vector<int> attached_bodies;   // bodies moving rigidly with the hand (grasped)
  bool ignore_start_contacts = true;  // see the file comment
};

struct CollisionOptions {
  double padding = 0.005;  // metres added around world obstacles (not around the robot)
};

class FclCollisionChecker : public CollisionChecker {
 public:
  explicit FclCollisionChecker(const sim::Scene& scene, CollisionOptions options = {});
  ~FclCollisionChecker() override;
  FclCollisionChecker(const FclCollisionChecker&) = delete;
  FclCollisionChecker& operator=(const FclCollisionChecker&) = delete;

  // Places the world as in `state` (object poses, finger openings), attaches the query's bodies
  // at their current pose relative to the hand and, if asked, ignores the start contacts at
  // state's arm configuration. Must be called before the first check.
  void SetWorld(const mjData* state, const CollisionQuery& query = {});

  int dof() const override;
  using CollisionChecker::IsCollisionFree;
  bool IsCollisionFree(std::span<const double> q) override;
  std::string DescribeCollision(const Eigen::VectorXd& q) override;
  double MotionBound(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const override;
  // Per arm joint: the farthest any robot or grasped point can be from the joint's axis.
  const Eigen::VectorXd& joint_reach() const;

  // Pairs ignored because they touched at the start of the current query, as "a vs b".
  std::vector<std::string> IgnoredStartContacts() const;
  int world_geom_count() const;
  int robot_shape_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mjbench::planner
