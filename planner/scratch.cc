#include "planner/scratch.h"

#include <algorithm>

#include "sim/mujoco_guard.h"

namespace mjbench::planner {

ScratchData::ScratchData(const mjModel* model) {
  sim::InstallMujocoHandlers();
  sim::RunGuarded([&] {
    model_ = mj_copyModel(nullptr, model);
    // No contacts or constraints are ever computed here.
    model_->njmax = 1;
    model_->nconmax = 1;
    model_->nstack = std::min(model_->nstack, 100000);
    data_ = mj_makeData(model_);
  });
}

void ScratchData::SyncEdits(const mjModel* source) {
  mju_copy(model_->body_pos, source->body_pos, 3 * source->nbody);
  mju_copy(model_->body_quat, source->body_quat, 4 * source->nbody);
  mju_copy(model_->geom_size, source->geom_size, 3 * source->ngeom);
  mju_copy(model_->geom_rbound, source->geom_rbound, source->ngeom);
  mju_copy(model_->geom_pos, source->geom_pos, 3 * source->ngeom);
  mju_copy(model_->geom_quat, source->geom_quat, 4 * source->ngeom);
  mju_copy(model_->jnt_pos, source->jnt_pos, 3 * source->njnt);
  std::copy(source->geom_sameframe, source->geom_sameframe + source->ngeom, model_->geom_sameframe);
}

ScratchData::~ScratchData() {
  if (data_ != nullptr) mj_deleteData(data_);
  if (model_ != nullptr) mj_deleteModel(model_);
}

}  // namespace mjbench::planner
