// RLBench's 20 named colours (rlbench/const.py), used by every colour variation.
#pragma once

#include <array>
#include <string>

#include "sim/mjcf.h"

namespace mjbench::tasks {

struct NamedColor {
  const char* name;
  std::array<double, 3> rgb;
  sim::Rgba rgba() const { return {rgb[0], rgb[1], rgb[2], 1.0}; }
};

inline constexpr std::array<NamedColor, 20> kColors = {{
    {"red", {1.0, 0.0, 0.0}},       {"maroon", {0.5, 0.0, 0.0}}, {"lime", {0.0, 1.0, 0.0}},
    {"green", {0.0, 0.5, 0.0}},     {"blue", {0.0, 0.0, 1.0}},   {"navy", {0.0, 0.0, 0.5}},
    {"yellow", {1.0, 1.0, 0.0}},    {"cyan", {0.0, 1.0, 1.0}},   {"magenta", {1.0, 0.0, 1.0}},
    {"silver", {0.75, 0.75, 0.75}}, {"gray", {0.5, 0.5, 0.5}},   {"orange", {1.0, 0.5, 0.0}},
    {"olive", {0.5, 0.5, 0.0}},     {"purple", {0.5, 0.0, 0.5}}, {"teal", {0.0, 0.5, 0.5}},
    {"azure", {0.0, 0.5, 1.0}},     {"violet", {0.5, 0.0, 1.0}}, {"rose", {1.0, 0.0, 0.5}},
    {"black", {0.0, 0.0, 0.0}},     {"white", {1.0, 1.0, 1.0}},
}};

}  // namespace mjbench::tasks
