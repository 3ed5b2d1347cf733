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

ScratchData::~ScratchData() {
  if (data_ != nullptr) mj_deleteData(data_);
  if (model_ != nullptr) mj_deleteModel(model_);
}

}  // namespace mjbench::planner
