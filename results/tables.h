// Tables regenerated from episode records alone (benchmark/record.h), in the layouts of the
// paper's tables:
//   tasks      Tables I-III: methods as rows, tasks as columns, cell = mean +- std over seed
//              indices of the success rate (%), then Avg. Success and Avg. Rank
//   colosseum  Table IV: COLOSSEUM settings as columns, success averaged over tasks, and the
//              change against the no-perturbation setting
//   ablation   Table V: protocols as columns (average success) and inference time per action
//              (ms, from the records' policy latency)
// With reference rows, the paper's reported numbers (results/data/paper_tables.json) are added,
// marked "(reported)". The same records give byte-identical output: rows and columns are sorted,
// numbers have one decimal.
#pragma once

#include <string>
#include <vector>

#include "benchmark/record.h"

namespace mjbench::results {

enum class Format { kMarkdown, kLatex, kCsv, kHtml };
enum class Layout { kTasks, kColosseum, kAblation };
Format ParseFormat(const std::string& name);  // md | latex | csv | html; throws std::invalid_argument
Layout ParseLayout(const std::string& name);  // tasks | colosseum | ablation

// One table, before it is rendered. Cells without a value print as "-".
struct Cell {
  bool present = false;
  double mean = 0;
  double std = 0;
  bool has_std = false;
};
struct Row {
  std::string label;
  bool reported = false;
  std::vector<Cell> cells;
};
struct Table {
  std::string title;
  std::string corner = "Method";  // header of the label column
  std::vector<std::string> columns;
  std::vector<int> decimals;  // per column (default 1)
  std::vector<Row> rows;
  std::vector<std::string> notes;
};

struct TableOptions {
  Format format = Format::kMarkdown;
  Layout layout = Layout::kTasks;
  bool reference = false;      // add the paper's reported rows
  std::string reference_file;  // "" : ReferenceFile()
};

// results/data/paper_tables.json ($MJBENCH_RESULTS_DATA overrides the folder).
std::string ReferenceFile();

// The mean of v (0 when empty), and its population standard deviation (numpy's default, as
// GNFactor's compute_results uses; 0 below two values): a cell's "mean +- std" over seed indexes.
double Mean(const std::vector<double>& v);
double Std(const std::vector<double>& v);

// Row label of a record: its method, with its policy options in brackets when it has some.
std::string RowLabel(const benchmark::EpisodeRecord& record, bool with_nfe = true);

std::vector<Table> BuildTables(const std::vector<benchmark::EpisodeRecord>& records, const TableOptions& options);
std::string RenderTable(const Table& table, Format format);
// Text made safe inside HTML or SVG (XML) markup.
std::string EscapeHtml(const std::string& text);
// What makes the tables of these records an incomplete sweep, one line each, per protocol and
// row: a built-in protocol's tasks or settings without records (averages then run over the tasks
// present), and tasks with fewer episodes than others.
std::vector<std::string> CompletenessWarnings(const std::vector<benchmark::EpisodeRecord>& records);
// Every table of the layout, rendered and separated by blank lines.
std::string RenderTables(const std::vector<benchmark::EpisodeRecord>& records, const TableOptions& options);

}  // namespace mjbench::results
