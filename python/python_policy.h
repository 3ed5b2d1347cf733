// Python policies in evaluations: `mjbench eval|sweep --policy python:FILE.py:Class` (docs/python.md).
// Each worker process embeds its own interpreter, started when its runner first makes the policy
// (after the fork; the main process never starts one), and imports FILE there. The class has
//
//   reset(self, description)   # a dict: task, variation, instruction, instructions, episode_index, ...
//   act(self, obs)             # obs: RLBench's Observation fields, as mjbench.Environment gives them
//                              # -> 9 values [x, y, z, qx, qy, qz, qw, gripper_open, ignore_collisions]
//
// and is made once per worker with no arguments. What the runner does for native policies holds:
// an exception in reset or act, or an action that is not 9 numbers, fails that episode as
// policy_error (with the exception's type, message and the line that raised it), NaN as
// policy_nan, an overrun as policy_timeout, a crash of the interpreter as worker_crashed; the
// sweep goes on.
#pragma once

#include <string>

namespace mjbench::python {

inline constexpr char kPythonPolicyPrefix[] = "python:";

bool IsPythonPolicy(const std::string& policy);
// Registers `policy` ("python:FILE.py:Class") with policy::RegisterPolicy under that name, so that
// runners (and records) know it by it. Throws std::invalid_argument naming what is wrong: not of
// that form, FILE not a readable file, Class not a Python identifier.
void RegisterPythonPolicy(const std::string& policy);

}  // namespace mjbench::python
