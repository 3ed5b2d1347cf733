// mjbench report: a static HTML report of sweep folders (results/report.h).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "results/report.h"

namespace mjbench::cli {
namespace {

struct ReportArgs {
  std::vector<std::string> sweeps;
  std::string out;
  bool no_reference = false;
};

void RunReport(const ReportArgs& args) {
  results::ReportOptions o;
  o.sweeps = args.sweeps;
  o.out_dir = args.out;
  o.reference = !args.no_reference;
  const results::ReportSummary s = results::WriteReport(o);
  for (const std::string& w : s.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  std::printf("report of %zu sweep(s), %d episodes (%d videos, %d thumbnails copied): open %s\n", s.pages.size(),
              s.episodes, s.videos, s.thumbnails, s.index.c_str());
  for (const std::string& page : s.pages) std::printf("  %s\n", page.c_str());
}

}  // namespace

void AddReportCommand(CLI::App& app) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "report", "Static HTML report of sweep folders: tables, plots, failures, episode grids with videos");
  cmd->add_option("sweeps", args->sweeps, "Sweep folders (the --out of mjbench sweep or eval)")->required();
  cmd->add_option("--out", args->out, "Report folder: index.html, and one page per sweep in <sweep>/index.html")
      ->required();
  cmd->add_flag("--no-reference", args->no_reference, "Leave out the paper's reported rows");
  cmd->footer(
      "Paths are relative and nothing is fetched: the folder can be copied, served, or opened from file://. "
      "Videos and thumbnails (mjbench sweep --video) are copied into it.");
  cmd->callback([args] { RunReport(*args); });
}

}  // namespace mjbench::cli
