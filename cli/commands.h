// Subcommands of the mjbench CLI. Each Add*Command registers its flags and its callback.
#pragma once

#include <exception>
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

// Integer flags checked with a one-line message naming the value (CLI11's own range checks print
// a 309-digit bound): "expected a positive integer, not '0'".
inline CLI::Validator IntegerAtLeast(long long min) {
  return CLI::Validator(
      [min](std::string& text) -> std::string {
        size_t used = 0;
        long long v = 0;
        try {
          v = std::stoll(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size() || v < min) {
          return std::string(min == 1 ? "expected a positive integer"
                                      : "expected an integer >= " + std::to_string(min)) +
                 ", not '" + text.substr(0, 40) + "'";
        }
        return "";
      },
      min == 1 ? "POSITIVE" : "INT>=" + std::to_string(min));
}

void AddRenderCommand(CLI::App& app);
void AddTasksCommand(CLI::App& app);
void AddDemosCommand(CLI::App& app);
void AddEvalCommand(CLI::App& app);
void AddSweepCommand(CLI::App& app);
void AddTablesCommand(CLI::App& app);
void AddTrainCommand(CLI::App& app);

}  // namespace mjbench::cli
