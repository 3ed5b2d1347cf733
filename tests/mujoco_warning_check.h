// See mujoco_warning_check.cc: tests fail on any MuJoCo warning unless they expect them.
#pragma once

namespace mjbench::testing {

// From here to the end of the current test, MuJoCo warnings are expected (an instability provoked on purpose).
void ExpectMujocoWarnings();

}  // namespace mjbench::testing
