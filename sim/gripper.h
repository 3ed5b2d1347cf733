// RLBench's discrete gripper on a Simulation: open/close the fingers, and grasp by attachment.
//
// Grasping is kinematic, as in RLBench (its tasks register graspable objects, and PyRep's
// Gripper.grasp attaches them to the gripper): after closing, every body registered with
// SceneBuilder::AddGraspable that lies between the finger pads is welded to the hand at its
// current relative pose; opening releases the welds first, then opens, then steps the world a
// few control ticks so released objects can drop.
//
// MuJoCo 2.2 keeps the weld switch (eq_active) and its relative pose (eq_data) in the mjModel, so
// the grasp state belongs to the Scene: a Scene must not be shared by two Simulations that grasp.
// Call ReleaseAll() whenever the world is reset.
#pragma once

#include <functional>
#include <vector>

#include "sim/simulation.h"

namespace mjbench::sim {

// Called every control tick; returning true stops the motion early (for example: task solved).
using StepCallback = std::function<bool(const Simulation&)>;

struct GripperOptions {
  int steps_per_tick = 25;          // physics steps per control tick (RLBench: 50 ms at 2 ms steps)
  double timeout_s = 2.0;           // sim time allowed for the fingers to close or open
  int drop_ticks = 10;              // ticks stepped after opening (RLBench "allow objects to drop")
  double stall_speed = 0.005;       // finger speed (m/s) below which moving fingers count as stopped
  double stall_after_s = 0.1;       // ... once they have had this long to get going
  double open_fraction = 0.9;       // IsOpen(): opening above this fraction of the full width
  double proximity_margin = 0.003;  // metres added around the gap between the finger pads
};

class Gripper {
 public:
  explicit Gripper(Simulation& sim, GripperOptions options = {});

  const GripperOptions& options() const { return options_; }

  // True when the fingers are (nearly) fully open, RLBench's discrete "open" state.
  bool IsOpen() const;

  // Drives the fingers closed until they stop (contact) or close, then attaches the graspable
  // bodies between them. Returns true when the callback stopped it early (nothing attached then).
  bool Close(const StepCallback& callback = {});
  // Releases every grasp, drives the fingers open, then steps drop_ticks more ticks.
  // Returns true when the callback stopped it early.
  bool Open(const StepCallback& callback = {});

  // Graspable bodies that currently overlap the volume between the finger pads.
  std::vector<int> BodiesBetweenFingers() const;
  // Welds a graspable body to the hand at its current relative pose; false if it is not graspable.
  bool Attach(int body_id);
  void Release(int body_id);
  void ReleaseAll();

  bool NothingGrasped() const;
  bool Grasped(int body_id) const;
  std::vector<int> GraspedBodies() const;

 private:
  // Drives the leader finger towards `opening` until it is within 1 mm of it, or stalls, or the
  // timeout; true if the callback asked to stop.
  bool MoveFingers(double opening, const StepCallback& callback);
  bool StepTicks(int ticks, const StepCallback& callback);

  Simulation& sim_;
  GripperOptions options_;
};

// Bodies currently welded to the hand, read from the model's weld switches.
std::vector<int> GraspedBodies(const Scene& scene);

}  // namespace mjbench::sim
