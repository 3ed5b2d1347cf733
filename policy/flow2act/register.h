// The learned policies built on Flow2Act, in the policy registry (plain C++: no libtorch here):
//   flow2act   a MeanFlow checkpoint, sampled with `nfe` evaluations (default 1, Algorithm 2)
//   flowmatch  a flow-matching checkpoint of the same network, `nfe` Euler steps (default 16)
// Both take --checkpoint RUN_DIR/checkpoint.pt and options nfe, ema (default 1: the EMA weights)
// and seed (mixed into every episode's noise seed).
//
// Two ways in. A program linked with the Flow2Act library (mjbench_flow2act: tests, tools) calls
// RegisterFlow2ActPolicies(). The mjbench CLI does not link libtorch: Debian's libtorch_cpu maps
// close to 300 shared libraries (OpenCV, FFmpeg, MPI...) and took about a second at the start of
// every command, `mjbench status` and an oracle sweep included. It calls
// RegisterFlow2ActPoliciesOnDemand(), whose factories load the Flow2Act module
// (mjbench_flow2act_module, a shared object with the library and libtorch in it) with dlopen the
// first time one of these policies is made; `mjbench train` loads it the same way.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "policy/flow2act/train_api.h"
#include "policy/registry.h"

namespace mjbench::flow2act {

// flow2act and flowmatch as the registry lists them: name, description, options (no factory).
std::vector<policy::PolicyInfo> Flow2ActPolicyInfos();

// Defined in the Flow2Act library (libtorch).
void RegisterFlow2ActPolicies();
// The policy `name` (flow2act or flowmatch) from its config; throws as MakePolicy does.
std::unique_ptr<policy::Policy> MakeFlow2ActFamilyPolicy(const std::string& name, const policy::PolicyConfig& config);

// What the module gives its loader (policy/flow2act/module.cc).
struct Flow2ActModule {
  int version;  // kFlow2ActModuleVersion
  std::unique_ptr<policy::Policy> (*make_policy)(const std::string& name, const policy::PolicyConfig& config);
  TrainReport (*run_training)(const TrainRequest& request);
};
constexpr int kFlow2ActModuleVersion = 1;

// Defined in the loader (no libtorch). The module, loaded once; throws std::runtime_error naming
// its path and why it did not load.
const Flow2ActModule& LoadFlow2ActModule();
void RegisterFlow2ActPoliciesOnDemand();

}  // namespace mjbench::flow2act
