// Adds the learned policies built on Flow2Act to the policy registry (plain C++: no libtorch here):
//   flow2act   a MeanFlow checkpoint, sampled with `nfe` evaluations (default 1, Algorithm 2)
//   flowmatch  a flow-matching checkpoint of the same network, `nfe` Euler steps (default 16)
// Both take --checkpoint RUN_DIR/checkpoint.pt and options nfe, ema (default 1: the EMA weights)
// and seed (mixed into every episode's noise seed).
#pragma once

namespace mjbench::flow2act {

void RegisterFlow2ActPolicies();

}  // namespace mjbench::flow2act
