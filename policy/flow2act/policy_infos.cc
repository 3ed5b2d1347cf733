// flow2act and flowmatch as the policy registry lists them (register.h), shared by the library's
// registration and the CLI's on-demand one.
#include "policy/flow2act/register.h"

namespace mjbench::flow2act {

std::vector<policy::PolicyInfo> Flow2ActPolicyInfos() {
  return {
      {"flow2act",
       "Flow2Act (MeanFlow head) from a checkpoint of mjbench train; nfe evaluations (default 1)",
       {"nfe", "ema", "seed"},
       {}},
      {"flowmatch",
       "the same network trained with flow matching (Table V w/o MeanFlow); nfe Euler steps (default 16)",
       {"nfe", "ema", "seed"},
       {}},
  };
}

}  // namespace mjbench::flow2act
