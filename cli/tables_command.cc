// mjbench tables: Tables I-V and SVG plots regenerated from records alone.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "benchmark/record.h"
#include "cli/commands.h"
#include "results/output_file.h"
#include "results/plots.h"
#include "results/tables.h"

namespace mjbench::cli {
namespace {

struct TablesArgs {
  std::vector<std::string> paths;
  std::string format = "md";
  std::string reference;
  std::string layout = "tasks";
  std::string out;
  std::string plots;
};

void RunTables(const TablesArgs& args) {
  results::TableOptions o;
  o.format = results::ParseFormat(args.format);
  o.layout = results::ParseLayout(args.layout);
  if (!args.reference.empty() && args.reference != "paper") {
    throw std::invalid_argument("--reference '" + args.reference + "': expected 'paper'");
  }
  o.reference = args.reference == "paper";
  const benchmark::RecordSet set = benchmark::ReadRecords(args.paths);
  for (const std::string& w : set.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  for (const std::string& w : results::CompletenessWarnings(set.records)) {
    std::fprintf(stderr, "warning: incomplete: %s\n", w.c_str());
  }
  const std::string text = results::RenderTables(set.records, o);
  if (args.out.empty()) {
    // `mjbench tables DIR > FILE` on a full disk must fail too, not exit 0 with half a table.
    if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0) {
      throw results::FileError("write the tables to", "standard output");
    }
  } else {
    results::WriteFileAtomically(args.out, text);
    std::fprintf(stderr, "wrote %s (%zu records)\n", args.out.c_str(), set.records.size());
  }
  if (!args.plots.empty()) {
    for (const std::string& f : results::WritePlots(set.records, args.plots))
      std::fprintf(stderr, "wrote %s\n", f.c_str());
  }
}

}  // namespace

void AddTablesCommand(CLI::App& app) {
  auto args = std::make_shared<TablesArgs>();
  CLI::App* cmd = app.add_subcommand("tables", "Result tables (and SVG plots) from the records in DIR...");
  cmd->add_option("dirs", args->paths, "Records folders (every records-*.jsonl inside) or files")->required();
  cmd->add_option("--format", args->format, "md, latex, csv or html")
      ->check(CLI::IsMember({"md", "latex", "csv", "html"}));
  cmd->add_option("--reference", args->reference, "'paper': add the paper's reported rows, marked (reported)");
  cmd->add_option("--layout", args->layout,
                  "tasks (Tables I-III), colosseum (Table IV: settings, drop vs no perturbation) or ablation "
                  "(Table V: protocols and inference ms)")
      ->check(CLI::IsMember({"tasks", "colosseum", "ablation"}));
  cmd->add_option("--out", args->out, "Write the tables to FILE instead of stdout");
  cmd->add_option("--plots", args->plots, "Also write SVG plots to this folder (success per task; success vs nfe)");
  cmd->callback([args] { RunTables(*args); });
}

}  // namespace mjbench::cli
