// Subcommands of the mjbench CLI. Each Add*Command registers its flags and its callback.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace mjbench::cli {

// "a, b, c": lists of names in help texts and messages.
inline std::string Join(const std::vector<std::string>& items, const char* separator = ", ") {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : separator) + s;
  return out;
}

void AddRenderCommand(CLI::App& app);
void AddTasksCommand(CLI::App& app);
void AddDemosCommand(CLI::App& app);
void AddEvalCommand(CLI::App& app);
void AddSweepCommand(CLI::App& app);
void AddTablesCommand(CLI::App& app);
void AddTrainCommand(CLI::App& app);

}  // namespace mjbench::cli
