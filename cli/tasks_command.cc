// mjbench tasks [show T]: what tasks exist, their suites, variations and instructions.
#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "tasks/registry.h"

namespace mjbench::cli {
namespace {

void ListTasks() {
  std::printf("%-32s %-10s %s\n", "task", "variations", "suites");
  for (const std::string& name : tasks::TaskNames()) {
    auto task = tasks::MakeTask(name);
    std::printf("%-32s %-10d %s\n", name.c_str(), task->variation_count(), Join(task->suites(), ", ").c_str());
  }
}

void ShowTask(const std::string& name) {
  auto task = tasks::MakeTask(name);
  const auto [lo, hi] = task->base_rotation_bounds();
  std::printf("%s: %d variations; suites: %s; base rotation [%.3f, %.3f] rad\n", name.c_str(), task->variation_count(),
              Join(task->suites(), ", ").c_str(), lo, hi);
  const tasks::ColosseumObjects objects = task->colosseum_objects();
  if (!objects.manipulated.empty() || !objects.receivers.empty()) {
    std::printf("COLOSSEUM objects: manipulated [%s], receivers [%s]\n", Join(objects.manipulated, ", ").c_str(),
                Join(objects.receivers, ", ").c_str());
  }
  for (int v = 0; v < task->variation_count(); ++v) {
    std::printf("variation %d:\n", v);
    for (const std::string& s : task->Instructions(v)) std::printf("  - %s\n", s.c_str());
  }
}

}  // namespace

void AddTasksCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("tasks", "List the registered tasks (or `tasks show T`)");
  auto name = std::make_shared<std::string>();
  CLI::App* show = cmd->add_subcommand("show", "Variations and instruction templates of one task");
  show->add_option("task", *name, "Task name")->required();
  show->callback([name] { ShowTask(*name); });
  cmd->callback([cmd] {
    if (cmd->get_subcommands().empty()) ListTasks();
  });
}

}  // namespace mjbench::cli
