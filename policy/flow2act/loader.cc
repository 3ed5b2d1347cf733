// The Flow2Act module's loader and the on-demand registration (register.h): plain C++, linked
// into the CLI in place of the Flow2Act library.
#include "policy/flow2act/register.h"
#include "sim/plugin_module.h"

namespace mjbench::flow2act {

const Flow2ActModule& LoadFlow2ActModule() {
  return sim::LoadPluginModule<Flow2ActModule>(MJBENCH_FLOW2ACT_MODULE, "mjbench_flow2act_module",
                                               kFlow2ActModuleVersion, "the Flow2Act module (libtorch)",
                                               "mjbench_flow2act_module");
}

void RegisterFlow2ActPoliciesOnDemand() {
  for (policy::PolicyInfo info : Flow2ActPolicyInfos()) {
    info.factory = [name = info.name](const policy::PolicyConfig& config) {
      return LoadFlow2ActModule().make_policy(name, config);
    };
    policy::RegisterPolicy(std::move(info));
  }
}

}  // namespace mjbench::flow2act
