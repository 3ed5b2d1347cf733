#include "policy/registry.h"

#include <algorithm>
#include <stdexcept>

namespace mjbench::policy {
namespace {

std::vector<PolicyInfo>& Registry() {
  // The built-in list; RegisterPolicy() appends to it.
  static std::vector<PolicyInfo> registry = {
      {"oracle",
       "replays the task expert's keyframes for the episode (privileged; the upper bound)",
       {},
       &MakeOraclePolicy},
      {"random",
       "uniform positions in the workspace, uniform unit quaternions, random gripper",
       {"seed"},
       &MakeRandomPolicy},
  };
  return registry;
}

}  // namespace

std::vector<std::string> PolicyNames() {
  std::vector<std::string> names;
  for (const PolicyInfo& p : Registry()) names.push_back(p.name);
  return names;
}

bool HasPolicy(const std::string& name) {
  const auto& r = Registry();
  return std::any_of(r.begin(), r.end(), [&](const PolicyInfo& p) { return p.name == name; });
}

const PolicyInfo& GetPolicyInfo(const std::string& name) {
  for (const PolicyInfo& p : Registry()) {
    if (p.name == name) return p;
  }
  std::string valid;
  for (const std::string& n : PolicyNames()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown policy '" + name + "'; registered policies: " + valid);
}

std::unique_ptr<Policy> MakePolicy(const std::string& name, const PolicyConfig& config) {
  const PolicyInfo& info = GetPolicyInfo(name);
  config.options.CheckKnown(name, info.options);
  return info.factory(config);
}

void RegisterPolicy(PolicyInfo info) {
  for (PolicyInfo& p : Registry()) {
    if (p.name == info.name) {
      p = std::move(info);
      return;
    }
  }
  Registry().push_back(std::move(info));
}

}  // namespace mjbench::policy
