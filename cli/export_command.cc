// mjbench export: demos (HDF5, `mjbench demos`) to another dataset layout; RLBench's for now
// (benchmark/rlbench_export.h).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "benchmark/rlbench_export.h"
#include "cli/commands.h"

namespace mjbench::cli {
namespace {

struct ExportArgs {
  std::string format;
  std::vector<std::string> demos;
  std::string out;
  bool all_variations = false;
};

void RunExport(const ExportArgs& args) {
  const std::vector<std::string> files = benchmark::FindDemoFiles(args.demos);
  benchmark::RlbenchExportOptions options;
  options.out = args.out;
  options.all_variations = args.all_variations;
  const benchmark::RlbenchExportSummary summary = benchmark::ExportRlbench(files, options);
  std::printf("exported %zu demos to %s in RLBench's layout (%s)\n", summary.episode_dirs.size(), args.out.c_str(),
              args.all_variations ? "TASK/all_variations/episodes/episodeN" : "TASK/variationV/episodes/episodeN");
}

}  // namespace

void AddExportCommand(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand("export", "Export demos (HDF5 from `mjbench demos`) to RLBench's on-disk layout");
  cmd->add_option("--format", args->format, "Dataset layout: rlbench (what RLBench's get_stored_demos reads)")
      ->required()
      ->check(CLI::IsMember({"rlbench"}));
  cmd->add_option("--demos", args->demos, "Demo files (.h5) or folders searched for them (mjbench demos' --out)")
      ->required();
  cmd->add_option("--out", args->out, "Dataset root: OUT/TASK/variationV/episodes/episodeN/")->required();
  cmd->add_flag("--all-variations", args->all_variations,
                "Write OUT/TASK/all_variations/episodes/episodeN/ (PerAct's layout), numbered across variations");
  cmd->callback([args] { RunExport(*args); });
}

}  // namespace mjbench::cli
