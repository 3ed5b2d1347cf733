// Static HTML reports of sweeps, from their records alone (benchmark/record.h): no server, no
// network, every path relative, so the report folder can be copied, served or opened from file://.
//
//   OUT/index.html          every sweep given, side by side: the success tables with the paper's
//                           reference rows, the plots, failure reasons per task and method,
//                           latency, wall time, and a link to each sweep's page
//   OUT/<sweep>/index.html  one page per sweep folder: its protocol and settings, the same
//                           sections for its records alone, and per task a grid of its episodes
//                           (thumbnail of the first observation, success or the failure reason,
//                           a link to the video)
//   OUT/<sweep>/videos/     the sweep's videos and thumbnails (benchmark/video.h), copied
//   OUT/plots/, OUT/<sweep>/plots/   the SVG plots (results/plots.h)
//
// <sweep> is the folder's name (made unique, and safe in a URL). The machine a sweep ran on comes
// from SWEEP/machine.json (WriteMachineFile; mjbench sweep and eval write it when they end);
// records do not carry it, so without that file the page says so and describes the machine that
// built the report.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace mjbench::results {

struct ReportOptions {
  std::vector<std::string> sweeps;  // sweep folders (each with records-*.jsonl)
  std::string out_dir;
  bool reference = true;       // the paper's reported rows in the success tables
  std::string reference_file;  // "": ReferenceFile()
};

struct ReportSummary {
  std::string index;               // OUT/index.html
  std::vector<std::string> pages;  // OUT/<sweep>/index.html, in the order of the sweeps
  int episodes = 0;
  int videos = 0;      // copied
  int thumbnails = 0;  // copied
  // Records skipped as corrupt, and videos the records name that are not on disk.
  std::vector<std::string> warnings;
};

// Writes the report. Throws std::invalid_argument naming the folder for a sweep folder that does
// not exist, holds no records-*.jsonl or no readable record, or is the output folder, and
// std::runtime_error naming the path when a file cannot be written or copied.
ReportSummary WriteReport(const ReportOptions& options);

// This machine, as label -> value: host, CPU model, cores, memory, operating system, kernel.
std::vector<std::pair<std::string, std::string>> DescribeMachine();
// Writes DIR/machine.json (DescribeMachine) for a sweep folder's report to show.
void WriteMachineFile(const std::string& dir);

}  // namespace mjbench::results
