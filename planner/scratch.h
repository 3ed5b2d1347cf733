// A private mjData for kinematics-only work (IK, collision placement), never a Simulation's.
//
// It runs on a copy of the scene's model without constraint memory: the scene's njmax sizes
// every mjData at tens of megabytes (and tens of milliseconds to create), none of which
// mj_kinematics, mj_comPos or mj_jacSite use.
#pragma once

#include <mujoco/mujoco.h>

namespace mjbench::planner {

class ScratchData {
 public:
  explicit ScratchData(const mjModel* model);
  ~ScratchData();
  ScratchData(const ScratchData&) = delete;
  ScratchData& operator=(const ScratchData&) = delete;

  const mjModel* model() const { return model_; }
  // Copies the body placements and geom sizes from the model the copy was made of, which the
  // scene's per-episode edits change (sim::Scene::revision() says when).
  void SyncEdits(const mjModel* source);
  mjData* data() { return data_; }
  const mjData* data() const { return data_; }

 private:
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
};

}  // namespace mjbench::planner
