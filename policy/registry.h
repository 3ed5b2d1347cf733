// Policies by name: `MakePolicy("random", options)`. Built in: `oracle` (replays the task
// expert's keyframes) and `random` (uniform actions in the workspace). Learned policies add
// themselves with one line in registry.cc; tests may RegisterPolicy() their own.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "policy/policy.h"

namespace mjbench::policy {

// What a policy is built from: its options and, for learned ones, a checkpoint file.
struct PolicyConfig {
  PolicyOptions options;
  std::string checkpoint;  // empty: none
};

using PolicyFactory = std::function<std::unique_ptr<Policy>(const PolicyConfig&)>;

struct PolicyInfo {
  std::string name;
  std::string description;
  std::vector<std::string> options;  // accepted option keys (others are an error)
  PolicyFactory factory;
};

std::vector<std::string> PolicyNames();
bool HasPolicy(const std::string& name);
const PolicyInfo& GetPolicyInfo(const std::string& name);  // throws like MakePolicy
// Throws std::invalid_argument naming an unknown policy (listing the registered ones) or an
// option the policy does not take.
std::unique_ptr<Policy> MakePolicy(const std::string& name, const PolicyConfig& config = {});
// Adds (or replaces) a policy at run time; not thread-safe.
void RegisterPolicy(PolicyInfo info);

// The built-in policies' factories (defined in their own files).
std::unique_ptr<Policy> MakeOraclePolicy(const PolicyConfig& config);
std::unique_ptr<Policy> MakeRandomPolicy(const PolicyConfig& config);

}  // namespace mjbench::policy
