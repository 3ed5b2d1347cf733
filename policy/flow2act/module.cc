// The Flow2Act module (register.h): the Flow2Act library and libtorch behind one exported table,
// loaded by the mjbench CLI when a flow2act or flowmatch policy is made or `train` runs.
//
// The module carries its own copy of the harness libraries it needs (tasks, sim, policy), linked
// with --exclude-libs so that they stay private to it: nothing of it interposes on the CLI's
// copies, and nothing it holds is shared state (the CLI makes policies through this table, not
// through the module's registry). Objects cross the boundary as the C++ types of register.h and
// train_api.h: both sides are built together, by one compiler.
#include "policy/flow2act/register.h"

namespace {

const mjbench::flow2act::Flow2ActModule kModule = {mjbench::flow2act::kFlow2ActModuleVersion,
                                                   mjbench::flow2act::MakeFlow2ActFamilyPolicy,
                                                   mjbench::flow2act::RunTraining};

}  // namespace

extern "C" __attribute__((visibility("default"))) const mjbench::flow2act::Flow2ActModule* mjbench_flow2act_module() {
  return &kModule;
}
