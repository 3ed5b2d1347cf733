// Articulated parts: joints are written with designated initialisers on sim::Joint itself
// (`sim::Joint{.name = "lid_hinge", .type = sim::JointType::kHinge, .axis = {0, 1, 0}, .range = {{0, 1.6}}}`);
// this file holds what else an articulated fixture needs.
#pragma once

#include <string>

#include "sim/scene.h"

namespace mjbench::tasks::parts {

// A moving part (drawer, handle, button) hinged or sliding inside a static body of the task base
// touches that body everywhere it fits closely. MuJoCo skips parent-child contacts only when the
// parent has a joint of its own (its parent filter), so a static parent needs the pair excluded
// by hand.
inline void ExcludeStaticParentContact(sim::SceneBuilder& builder, const std::string& static_parent,
                                       const std::string& moving_child) {
  builder.document().excludes.push_back({static_parent, moving_child});
}

}  // namespace mjbench::tasks::parts
