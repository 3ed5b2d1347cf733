#include "tasks/registry.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace mjbench::tasks {

using TaskFactory = std::unique_ptr<Task> (*)();

// One line per task: declares its factory and lists it. Kept out of clang-format so that the
// backslashes stay one space after each name: adding a task changes one line.
// clang-format off
#define MJBENCH_TASKS(X) \
  X(reach_target) \
  X(close_jar) \
  X(meat_off_grill) \
  X(stack_blocks) \
  X(open_drawer) \
  X(push_buttons) \
  X(slide_block_to_color_target) \
  X(put_item_in_drawer) \
  X(turn_tap) \
  X(reach_and_drag) \
  X(sweep_to_dustpan_of_size) \
  X(light_bulb_in) \
  X(put_money_in_safe) \
  X(place_wine_at_rack_location) \
  X(insert_onto_square_peg) \
  X(stack_cups) \
  X(place_cups) \
  X(place_shape_in_shape_sorter) \
  X(put_groceries_in_cupboard) \
  X(unplug_charger) \
  X(put_umbrella_in_umbrella_stand) \
  X(setup_checkers) \
  X(insert_usb_in_computer) \
  X(screw_nail) \
  X(plug_charger_in_power_supply) \
  X(slide_block_to_target) \
  X(meat_on_grill) \
  X(close_laptop_lid) \
  X(turn_oven_on) \
  X(get_ice_from_fridge) \
  X(close_box) \
  X(wipe_desk) \
  X(straighten_rope) \
  X(basketball_in_hoop) \
  X(hockey) \
  X(scoop_with_spatula) \
  X(move_hanger) \
  X(empty_dishwasher) \
  X(setup_chess) \
  /* end of the task list */
// clang-format on

#define MJBENCH_DECLARE(name) std::unique_ptr<Task> Make_##name();
MJBENCH_TASKS(MJBENCH_DECLARE)
#undef MJBENCH_DECLARE

namespace {

const std::vector<std::pair<std::string, TaskFactory>>& Registry() {
#define MJBENCH_ENTRY(name) {#name, &Make_##name},
  static const std::vector<std::pair<std::string, TaskFactory>> registry = {MJBENCH_TASKS(MJBENCH_ENTRY)};
#undef MJBENCH_ENTRY
  return registry;
}

}  // namespace

std::vector<std::string> TaskNames() {
  std::vector<std::string> names;
  for (const auto& [name, factory] : Registry()) names.push_back(name);
  return names;
}

bool HasTask(const std::string& name) {
  const auto names = TaskNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::unique_ptr<Task> MakeTask(const std::string& name) {
  for (const auto& [n, factory] : Registry()) {
    if (n == name) return factory();
  }
  std::string valid;
  for (const std::string& n : TaskNames()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown task '" + name + "'; registered tasks: " + valid);
}

}  // namespace mjbench::tasks
