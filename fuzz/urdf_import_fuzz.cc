// libFuzzer target: a URDF's text (sim::ImportUrdfString: urdfdom's parser, then the import into
// MJCF bodies, servos and couplings). Mesh file names resolve against fuzz/data/. A malformed
// robot must give std::runtime_error; any other exception, a crash or a sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <console_bridge/console.h>

#include "sim/urdf_import.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);  // urdfdom's parse messages
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    const mjbench::sim::ImportedRobot robot = mjbench::sim::ImportUrdfString(xml, MJBENCH_FUZZ_DATA, "fuzz.urdf");
    if (robot.links.empty() || robot.tool_link.empty()) __builtin_trap();
    if (robot.actuators.size() + robot.couplings.size() != robot.joints.size()) __builtin_trap();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
