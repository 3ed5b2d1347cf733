// The Flow2Act module's loader and the on-demand registration (register.h): plain C++, linked
// into the CLI in place of the Flow2Act library.
#include <dlfcn.h>

#include <mutex>
#include <stdexcept>

#include "policy/flow2act/register.h"

namespace mjbench::flow2act {

const Flow2ActModule& LoadFlow2ActModule() {
  static const Flow2ActModule* module = nullptr;
  static std::string error;
  static std::once_flag once;
  std::call_once(once, [] {
    void* handle = ::dlopen(MJBENCH_FLOW2ACT_MODULE, RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = ::dlerror();
      error = std::string("cannot load the Flow2Act module (libtorch): ") + (why ? why : MJBENCH_FLOW2ACT_MODULE);
      return;
    }
    using Entry = const Flow2ActModule* (*)();
    const auto entry = reinterpret_cast<Entry>(::dlsym(handle, "mjbench_flow2act_module"));
    if (!entry || !entry() || entry()->version != kFlow2ActModuleVersion) {
      error = std::string("the Flow2Act module ") + MJBENCH_FLOW2ACT_MODULE +
              " is not this build's (rebuild the target mjbench_flow2act_module)";
      return;
    }
    module = entry();
  });
  if (!module) throw std::runtime_error(error);
  return *module;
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
