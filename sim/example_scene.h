// The embedded default scene: the table with a few coloured blocks placed from a seed.
// It is what `mjbench render` shows without a task and what the sim tests measure against.
#pragma once

#include <cstdint>

#include "sim/scene.h"

namespace mjbench::sim {

constexpr double kExampleBlockHalfSize = 0.025;

// Adds blocks "block0".."block{n-1}" (free bodies, graspable) at seeded places on the table,
// at least 0.1 m apart.
void AddExampleBlocks(SceneBuilder& builder, uint64_t seed, int count = 3);

}  // namespace mjbench::sim
