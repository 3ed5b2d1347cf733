// Subcommands of the mjbench CLI. Each Add*Command registers its flags and its callback.
#pragma once

#include <CLI/CLI.hpp>

namespace mjbench::cli {

void AddRenderCommand(CLI::App& app);
void AddTasksCommand(CLI::App& app);
void AddDemosCommand(CLI::App& app);
void AddEvalCommand(CLI::App& app);
void AddSweepCommand(CLI::App& app);
void AddTablesCommand(CLI::App& app);

}  // namespace mjbench::cli
