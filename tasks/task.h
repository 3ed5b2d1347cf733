// A task, described the way RLBench describes one (rlbench/backend/task.py): its name and suites,
// its variations and their instructions, the bodies it adds to the scene, how an episode is set
// up, what success means, and an expert that solves it as keyframe actions.
//
// Everything that moves with the task sits under a static "task base" body that the episode
// places in the workspace (RLBench's boundary_root) with a z-rotation inside
// base_rotation_bounds(). Free objects (with a free joint) are top-level bodies, placed by the
// task in InitEpisode().
#pragma once

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "planner/action.h"
#include "sim/random.h"
#include "sim/scene.h"
#include "sim/simulation.h"
#include "tasks/conditions.h"

namespace mjbench::tasks {

class Episode;

// COLOSSEUM's manipulated (MO) and receiver (RO) objects, as body names.
struct ColosseumObjects {
  std::vector<std::string> manipulated;
  std::vector<std::string> receivers;
};

class Task {
 public:
  virtual ~Task() = default;

  virtual std::string name() const = 0;
  virtual int variation_count() const = 0;
  // All of RLBench's instruction templates, filled for the variation (the first is PerAct's).
  virtual std::vector<std::string> Instructions(int variation) const = 0;
  // RLBench's base_rotation_bounds(): z-rotation of the task base, radians.
  virtual std::pair<double, double> base_rotation_bounds() const { return {-M_PI, M_PI}; }
  // Where the task base origin may be placed (on the table top).
  virtual sim::Bounds base_region() const { return sim::SpawnRegion(); }
  virtual ColosseumObjects colosseum_objects() const { return {}; }

  // Adds the task's bodies: children of `base` move with the task base; free bodies go to the
  // builder directly (builder.AddBody), graspable ones are registered with builder.AddGraspable.
  virtual void Build(sim::SceneBuilder& builder, sim::Body& base) const = 0;
  // Sets up the variation after the base was placed: colours, free-object placement, joints.
  // Draw every random number from `rng`. Throw PlacementError to ask for another placement.
  virtual void InitEpisode(Episode& episode, sim::Rng& rng) const = 0;
  // The success condition of the episode (built per episode: it may depend on the variation).
  virtual ConditionPtr Success(const Episode& episode) const = 0;
  // The expert's keyframes, computed from the episode's actual object poses.
  virtual std::vector<planner::KeyframeAction> Expert(const Episode& episode) const = 0;
  // RLBench's Task.step(): runs at every control tick of an episode while it is played (after the
  // physics of the tick, before success is checked and before observers see the tick), for what a
  // task changes as the episode goes: wiped dirt disappears, a bulb lights. Edits go through the
  // episode's scene, so the next reset undoes them.
  virtual void Tick(Episode& episode) const { (void)episode; }
};

// A placement that cannot work (objects overlap, a waypoint is out of reach): try another.
class PlacementError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One episode's view of the world, with the helpers task definitions use.
class Episode {
 public:
  Episode(const Task& task, sim::Simulation& sim, int variation, uint64_t seed)
      : task_(task), sim_(sim), variation_(variation), seed_(seed) {}

  const Task& task() const { return task_; }

  sim::Simulation& sim() { return sim_; }
  const sim::Simulation& sim() const { return sim_; }
  const sim::Scene& scene() const { return sim_.scene(); }
  // The scene's per-episode edits (sim::Scene): restored to the compiled model at every reset.
  sim::Scene& scene() { return sim_.scene(); }
  int variation() const { return variation_; }
  uint64_t seed() const { return seed_; }

  // The task base's world pose and conversions from its frame.
  const sim::Pose& base() const { return base_; }
  void set_base(const sim::Pose& base) { base_ = base; }
  sim::Vec3 ToWorld(const sim::Vec3& local) const { return base_.position + base_.orientation * local; }
  sim::Quat ToWorld(const sim::Quat& local) const { return base_.orientation * local; }
  double base_yaw() const;

  sim::Pose BodyPose(const std::string& body) const { return sim_.BodyPose(scene().BodyId(body)); }
  // Writes the pose of a top-level body with a free joint (velocities zero).
  void PlaceFree(const std::string& body, const sim::Vec3& position, const sim::Quat& orientation);
  // Moves a static body (no joint of its own) through the scene's edit API; the pose is relative
  // to its parent: the world for a top-level body, the task base for the base's children.
  void PlaceStatic(const std::string& body, const sim::Vec3& position, const sim::Quat& orientation);
  void SetJoint(const std::string& joint, double value);
  double Joint(const std::string& joint) const;
  // Recolours every geom of a body (every reset restores the compiled colours; set them every episode).
  void SetBodyColor(const std::string& body, const sim::Rgba& rgba);
  void SetGeomColor(const std::string& geom, const sim::Rgba& rgba);

  // Small per-episode facts a task keeps between InitEpisode, Success and Expert.
  std::map<std::string, int> choice;
  std::map<std::string, double> value;
  // What the scene modifiers (perturbation factors) set this episode, for its record: modifier
  // name -> parameter (a body, a camera, "rgb") -> values.
  std::map<std::string, std::map<std::string, std::vector<double>>> applied;

 private:
  const Task& task_;
  sim::Simulation& sim_;
  int variation_;
  uint64_t seed_;
  sim::Pose base_;
};

// A top-down tool orientation (fingers pointing down) with the hand's opening direction (tool y)
// turned by `yaw` about the world z axis; yaw 0 is RLBench's home orientation.
sim::Quat TopDownGrasp(double yaw);
// A keyframe in the 9-value sense: tool pose, gripper open, ignore collisions.
planner::KeyframeAction Keyframe(const sim::Vec3& position, const sim::Quat& orientation, bool open,
                                 bool ignore_collisions = false);

}  // namespace mjbench::tasks
