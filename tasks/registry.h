// The explicit list of tasks. Adding one: write tasks/<name>.cc defining
// `std::unique_ptr<Task> Make_<name>()` and add one X(<name>) line to the MJBENCH_TASKS list in registry.cc.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tasks/task.h"

namespace mjbench::tasks {

std::vector<std::string> TaskNames();
bool HasTask(const std::string& name);
// Throws std::invalid_argument naming the unknown task and listing the registered ones.
std::unique_ptr<Task> MakeTask(const std::string& name);

}  // namespace mjbench::tasks
