// Subcommands of the mjbench CLI. Each Add*Command registers its flags and its callback.
#pragma once

#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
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
inline CLI::Validator IntegerInRange(long long min, long long max) {
  return CLI::Validator(
      [min, max](std::string& text) -> std::string {
        size_t used = 0;
        long long v = 0;
        try {
          v = std::stoll(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size() || v < min || v > max) {
          std::string expected = min == 1 ? "a positive integer" : "an integer >= " + std::to_string(min);
          if (max != std::numeric_limits<long long>::max()) expected += " up to " + std::to_string(max);
          return "expected " + expected + ", not '" + text.substr(0, 40) + "'";
        }
        return "";
      },
      min == 1 ? "POSITIVE" : "INT>=" + std::to_string(min));
}
inline CLI::Validator IntegerAtLeast(long long min) {
  return IntegerInRange(min, std::numeric_limits<long long>::max());
}
// Episode counts: a protocol allows up to a million per task and setting, and so do the flags
// (more would only end in an allocation failure while planning).
constexpr long long kMaxEpisodes = 1000000;

// Seeds: decimal 0..2^64-1. (CLI11 reads "-1" into a uint64_t as 2^64-1, and a longer number
// as its last 64 bits.)
inline CLI::Validator SeedValue() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        bool ok = !text.empty() && text.size() <= 20 && text.find_first_not_of("0123456789") == std::string::npos;
        if (ok && text.size() == 20) ok = text <= "18446744073709551615";
        return ok ? "" : "expected a seed in 0..18446744073709551615, not '" + text.substr(0, 40) + "'";
      },
      "SEED");
}

// Seconds and other real-valued flags: a finite number >= min ("nan" and "inf" are refused).
inline CLI::Validator FiniteAtLeast(double min) {
  return CLI::Validator(
      [min](std::string& text) -> std::string {
        size_t used = 0;
        double v = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size() || !std::isfinite(v) || v < min) {
          return "expected a finite number >= " + CLI::detail::to_string(min) + ", not '" + text.substr(0, 40) + "'";
        }
        return "";
      },
      "NUMBER>=" + CLI::detail::to_string(min));
}

// --variation: "all" (-1) or an index 0..count-1 of the task's variations; throws
// std::invalid_argument naming the text and the valid range.
inline int ParseVariationFlag(const std::string& text, int count) {
  if (text == "all") return -1;
  const bool digits = !text.empty() && text.size() <= 9 && text.find_first_not_of("0123456789") == std::string::npos;
  const int v = digits ? std::stoi(text) : -1;
  if (v < 0 || v >= count) {
    throw std::invalid_argument("--variation '" + text.substr(0, 40) + "': expected 'all' or 0.." +
                                std::to_string(count - 1));
  }
  return v;
}

void AddRenderCommand(CLI::App& app);
void AddTasksCommand(CLI::App& app);
void AddDemosCommand(CLI::App& app);
void AddEvalCommand(CLI::App& app);
void AddSweepCommand(CLI::App& app);
void AddStatusCommand(CLI::App& app);
void AddTablesCommand(CLI::App& app);
void AddReportCommand(CLI::App& app);
void AddTrainCommand(CLI::App& app);
void AddExportCommand(CLI::App& app);

}  // namespace mjbench::cli
