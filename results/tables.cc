#include "results/tables.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "benchmark/protocol.h"

namespace mjbench::results {

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}

// Population standard deviation (numpy's default, as GNFactor's compute_results uses).
double Std(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  const double m = Mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size()));
}

namespace {

using benchmark::EpisodeRecord;
using ojson = nlohmann::ordered_json;

constexpr char kAvgSuccess[] = "Avg. Success";
constexpr char kAvgRank[] = "Avg. Rank";
constexpr char kNoPerturbation[] = "no_perturbation";

// Successes over episodes per seed index.
struct Tally {
  int episodes = 0;
  int successes = 0;
  double Rate() const { return episodes ? 100.0 * successes / episodes : 0.0; }
};
using SeedTallies = std::map<int, Tally>;

Cell FromSamples(const std::vector<double>& per_seed) {
  Cell c;
  if (per_seed.empty()) return c;
  c.present = true;
  c.mean = Mean(per_seed);
  c.std = Std(per_seed);
  c.has_std = per_seed.size() > 1;
  return c;
}

Cell FromTallies(const SeedTallies& t) {
  std::vector<double> rates;
  for (const auto& [seed, tally] : t) rates.push_back(tally.Rate());
  return FromSamples(rates);
}

// Per seed, the mean over columns of their rates; then mean +- std over seeds.
Cell AverageOverColumns(const std::vector<const SeedTallies*>& columns) {
  std::map<int, std::vector<double>> by_seed;
  for (const SeedTallies* t : columns) {
    if (!t) continue;
    for (const auto& [seed, tally] : *t) by_seed[seed].push_back(tally.Rate());
  }
  std::vector<double> per_seed;
  for (const auto& [seed, rates] : by_seed) per_seed.push_back(Mean(rates));
  return FromSamples(per_seed);
}

double Round1(double v) { return std::round(v * 10.0) / 10.0; }

// Average rank per row over the given columns (1 = best; ties share the mean of their ranks).
std::vector<Cell> AverageRanks(const std::vector<Row>& rows, const std::vector<size_t>& columns) {
  std::vector<std::vector<double>> ranks(rows.size());
  for (size_t c : columns) {
    std::vector<std::pair<double, size_t>> present;
    for (size_t r = 0; r < rows.size(); ++r) {
      if (c < rows[r].cells.size() && rows[r].cells[c].present) present.push_back({Round1(rows[r].cells[c].mean), r});
    }
    for (const auto& [value, r] : present) {
      int better = 0, equal = 0;
      for (const auto& [other, r2] : present) {
        if (other > value) ++better;
        if (other == value) ++equal;
      }
      ranks[r].push_back(better + (equal + 1) / 2.0);
    }
  }
  std::vector<Cell> out(rows.size());
  for (size_t r = 0; r < rows.size(); ++r) {
    if (ranks[r].empty()) continue;
    out[r].present = true;
    out[r].mean = Mean(ranks[r]);
  }
  return out;
}

void AppendRanks(Table& t, const std::vector<size_t>& columns) {
  const std::vector<Cell> ranks = AverageRanks(t.rows, columns);
  t.columns.push_back(kAvgRank);
  t.decimals.push_back(2);
  for (size_t r = 0; r < t.rows.size(); ++r) t.rows[r].cells.push_back(ranks[r]);
}

// The paper's reference tables, keys in the file's order.
ojson LoadReference(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read the reference results " + file);
  try {
    return ojson::parse(in);
  } catch (const ojson::parse_error& e) {
    throw std::runtime_error("reference results " + file + ": invalid JSON: " + e.what());
  }
}

// The built-in protocol of that name, if there is one.
bool BuiltinProtocol(const std::string& name, benchmark::Protocol* out) {
  const auto names = benchmark::BuiltinProtocolNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) return false;
  *out = benchmark::LoadProtocol(name);
  return true;
}

// Orders names by a preferred list first, the rest alphabetically.
std::vector<std::string> Ordered(const std::set<std::string>& names, const std::vector<std::string>& preferred) {
  std::vector<std::string> out;
  for (const std::string& p : preferred) {
    if (names.count(p)) out.push_back(p);
  }
  for (const std::string& n : names) {
    if (std::find(out.begin(), out.end(), n) == out.end()) out.push_back(n);
  }
  return out;
}

Cell ReportedCell(const ojson& method, size_t index) {
  Cell c;
  if (!method.contains("mean") || index >= method["mean"].size()) return c;
  c.present = true;
  c.mean = method["mean"][index].get<double>();
  if (method.contains("std") && index < method["std"].size()) {
    c.std = method["std"][index].get<double>();
    c.has_std = true;
  }
  return c;
}

std::string EpisodesNote(const std::map<std::string, std::map<std::string, SeedTallies>>& cells) {
  int lo = -1, hi = -1;
  std::set<int> seeds;
  for (const auto& [row, columns] : cells) {
    for (const auto& [column, tallies] : columns) {
      for (const auto& [seed, tally] : tallies) {
        seeds.insert(seed);
        lo = lo < 0 ? tally.episodes : std::min(lo, tally.episodes);
        hi = std::max(hi, tally.episodes);
      }
    }
  }
  const std::string episodes = lo == hi ? std::to_string(lo) : std::to_string(lo) + "-" + std::to_string(hi);
  return "Success rate (%) over " + episodes +
         " test episodes per cell and seed index; mean +- std (population) over " + std::to_string(seeds.size()) +
         " seed index(es).";
}

const char kReportedNote[] =
    "(reported): the paper's numbers (CoppeliaSim/RLBench), for side-by-side reference only. Avg. Rank is over the "
    "rows shown.";

// Tables I-III: one table per (protocol, setting).
std::vector<Table> TaskTables(const std::vector<EpisodeRecord>& records, const TableOptions& o,
                              const ojson* reference) {
  // protocol -> setting -> row -> task -> seed tallies
  std::map<std::string, std::map<std::string, std::map<std::string, std::map<std::string, SeedTallies>>>> data;
  for (const EpisodeRecord& r : records) {
    Tally& t = data[r.protocol][r.setting][RowLabel(r)][r.task][r.seed_index];
    ++t.episodes;
    t.successes += r.success ? 1 : 0;
  }
  std::vector<Table> tables;
  for (const auto& [protocol, settings] : data) {
    benchmark::Protocol builtin;
    const bool known = BuiltinProtocol(protocol, &builtin);
    for (const auto& [setting, rows] : settings) {
      const ojson* paper = nullptr;
      if (o.reference && reference && known && setting.empty() && !builtin.reference.empty() &&
          reference->contains(builtin.reference)) {
        paper = &(*reference)[builtin.reference];
      }
      std::set<std::string> task_set;
      for (const auto& [row, tasks] : rows) {
        for (const auto& [task, tallies] : tasks) task_set.insert(task);
      }
      if (paper) {
        for (const auto& t : (*paper)["tasks"]) task_set.insert(t.get<std::string>());
      }
      Table t;
      t.title = "Protocol " + protocol + (setting.empty() ? "" : ", setting " + setting) + ": success rate (%)";
      t.columns = Ordered(task_set, known ? builtin.tasks : std::vector<std::string>{});
      t.decimals.assign(t.columns.size(), 1);
      std::vector<size_t> task_columns;
      for (size_t c = 0; c < t.columns.size(); ++c) task_columns.push_back(c);
      if (paper) {
        const auto& tasks = (*paper)["tasks"];
        for (auto it = (*paper)["methods"].begin(); it != (*paper)["methods"].end(); ++it) {
          Row row;
          row.label = it.key() + " (reported)";
          row.reported = true;
          for (const std::string& column : t.columns) {
            size_t index = tasks.size();
            for (size_t i = 0; i < tasks.size(); ++i) {
              if (tasks[i].get<std::string>() == column) index = i;
            }
            row.cells.push_back(ReportedCell(it.value(), index));
          }
          Cell avg;
          avg.present = it.value().contains("avg");
          if (avg.present) avg.mean = it.value()["avg"].get<double>();
          row.cells.push_back(avg);
          t.rows.push_back(row);
        }
      }
      for (const auto& [label, tasks] : rows) {
        Row row;
        row.label = label;
        std::vector<const SeedTallies*> present;
        for (const std::string& column : t.columns) {
          auto it = tasks.find(column);
          row.cells.push_back(it == tasks.end() ? Cell{} : FromTallies(it->second));
          if (it != tasks.end()) present.push_back(&it->second);
        }
        row.cells.push_back(AverageOverColumns(present));
        t.rows.push_back(row);
      }
      t.columns.push_back(kAvgSuccess);
      t.decimals.push_back(1);
      AppendRanks(t, task_columns);
      t.notes.push_back(EpisodesNote(rows));
      bool partial = false;
      for (const auto& [label, tasks] : rows) partial |= tasks.size() < task_set.size();
      if (partial) t.notes.push_back("Avg. Success of a row is over the tasks it has (\"-\": no records).");
      if (paper) t.notes.push_back(kReportedNote);
      tables.push_back(t);
    }
  }
  return tables;
}

// Table IV: settings as columns, success averaged over tasks, and the change vs no perturbation.
std::vector<Table> ColosseumTables(const std::vector<EpisodeRecord>& records, const TableOptions& o,
                                   const ojson* reference) {
  // protocol -> row -> setting -> task -> seed tallies
  std::map<std::string, std::map<std::string, std::map<std::string, std::map<std::string, SeedTallies>>>> data;
  for (const EpisodeRecord& r : records) {
    if (r.setting.empty()) continue;
    Tally& t = data[r.protocol][RowLabel(r)][r.setting][r.task][r.seed_index];
    ++t.episodes;
    t.successes += r.success ? 1 : 0;
  }
  std::vector<Table> tables;
  const ojson* paper = o.reference && reference && reference->contains("table_IV_colosseum")
                           ? &(*reference)["table_IV_colosseum"]
                           : nullptr;
  std::vector<std::string> paper_settings;
  if (paper) {
    for (const auto& s : (*paper)["settings"]) paper_settings.push_back(s.get<std::string>());
  } else {
    paper_settings = {"all_perturbations", "mo_color",      "ro_color",   "mo_texture",
                      "ro_texture",        "mo_size",       "ro_size",    "light_color",
                      "table_color",       "table_texture", "distractor", "background_texture",
                      "rlbench",           "camera_pose"};
  }
  std::vector<std::string> preferred = {kNoPerturbation};
  preferred.insert(preferred.end(), paper_settings.begin(), paper_settings.end());
  for (const auto& [protocol, rows] : data) {
    std::set<std::string> setting_set;
    std::map<std::string, std::map<std::string, SeedTallies>> flat;  // for the note: row -> setting/task
    for (const auto& [row, settings] : rows) {
      for (const auto& [setting, tasks] : settings) {
        setting_set.insert(setting);
        for (const auto& [task, tallies] : tasks) flat[row][setting + "/" + task] = tallies;
      }
    }
    const bool with_paper = paper && protocol.rfind("colosseum", 0) == 0;
    if (with_paper) setting_set.insert(paper_settings.begin(), paper_settings.end());
    Table absolute;
    absolute.title = "Protocol " + protocol + ": success rate (%) per COLOSSEUM setting, averaged over tasks";
    absolute.corner = "Method";
    absolute.columns = Ordered(setting_set, preferred);
    absolute.decimals.assign(absolute.columns.size(), 1);
    std::vector<size_t> perturbed;
    for (size_t c = 0; c < absolute.columns.size(); ++c) {
      if (absolute.columns[c] != kNoPerturbation) perturbed.push_back(c);
    }
    Table change = absolute;
    change.title = "Protocol " + protocol + ": change in success rate (points) against " + kNoPerturbation;
    change.columns.clear();
    for (size_t c : perturbed) change.columns.push_back(absolute.columns[c]);
    change.decimals.assign(change.columns.size(), 1);
    if (with_paper) {
      for (auto it = (*paper)["methods"].begin(); it != (*paper)["methods"].end(); ++it) {
        Row row;
        row.label = it.key() + " (reported)";
        row.reported = true;
        for (const std::string& column : absolute.columns) {
          size_t index = paper_settings.size();
          for (size_t i = 0; i < paper_settings.size(); ++i) {
            if (paper_settings[i] == column) index = i;
          }
          row.cells.push_back(ReportedCell(it.value(), index));
        }
        Cell avg;
        avg.present = it.value().contains("avg");
        if (avg.present) avg.mean = it.value()["avg"].get<double>();
        row.cells.push_back(avg);
        absolute.rows.push_back(row);
      }
    }
    for (const auto& [label, settings] : rows) {
      Row row;
      row.label = label;
      for (const std::string& column : absolute.columns) {
        auto it = settings.find(column);
        if (it == settings.end()) {
          row.cells.push_back(Cell{});
          continue;
        }
        std::vector<const SeedTallies*> tasks;
        for (const auto& [task, tallies] : it->second) tasks.push_back(&tallies);
        row.cells.push_back(AverageOverColumns(tasks));
      }
      std::vector<double> means;
      for (size_t c : perturbed) {
        if (row.cells[c].present) means.push_back(row.cells[c].mean);
      }
      Cell avg;
      avg.present = !means.empty();
      avg.mean = Mean(means);
      // The change table: setting minus no perturbation, per row.
      Row delta;
      delta.label = label;
      auto base = std::find(absolute.columns.begin(), absolute.columns.end(), kNoPerturbation);
      const Cell* none = base == absolute.columns.end() ? nullptr : &row.cells[base - absolute.columns.begin()];
      std::vector<double> deltas;
      for (size_t c : perturbed) {
        Cell d;
        if (none && none->present && row.cells[c].present) {
          d.present = true;
          d.mean = row.cells[c].mean - none->mean;
          deltas.push_back(d.mean);
        }
        delta.cells.push_back(d);
      }
      Cell avg_delta;
      avg_delta.present = !deltas.empty();
      avg_delta.mean = Mean(deltas);
      delta.cells.push_back(avg_delta);
      change.rows.push_back(delta);
      row.cells.push_back(avg);
      absolute.rows.push_back(row);
    }
    absolute.columns.push_back(kAvgSuccess);
    absolute.decimals.push_back(1);
    AppendRanks(absolute, perturbed);
    change.columns.push_back("Avg. Change");
    change.decimals.push_back(1);
    absolute.notes.push_back(EpisodesNote(flat));
    absolute.notes.push_back(
        "Avg. Success and Avg. Rank are over the perturbed settings (" + std::string(kNoPerturbation) +
        " excluded); a setting's average is over the tasks it applies to and that the records hold.");
    if (with_paper) absolute.notes.push_back(kReportedNote);
    change.notes.push_back("Negative: the setting lowers the success rate.");
    tables.push_back(absolute);
    tables.push_back(change);
  }
  return tables;
}

// Table V: protocols as columns, plus inference time.
std::vector<Table> AblationTables(const std::vector<EpisodeRecord>& records, const TableOptions& o,
                                  const ojson* reference) {
  const std::map<std::string, std::string> paper_columns = {{"multi_task_18", "multi_task"},
                                                            {"high_precision_7", "high_precision"},
                                                            {"few_shot_10", "few_shot"},
                                                            {"colosseum_20", "disturbances_all"}};
  // row -> column -> task -> seed tallies; row -> latencies
  std::map<std::string, std::map<std::string, std::map<std::string, SeedTallies>>> data;
  std::map<std::string, std::vector<double>> latency;
  for (const EpisodeRecord& r : records) {
    std::string column;
    if (r.protocol.rfind("colosseum", 0) == 0) {
      if (r.setting != "all_perturbations") continue;
      column = r.protocol + " (all perturbations)";
    } else if (r.setting.empty()) {
      column = r.protocol;
    } else {
      continue;
    }
    Tally& t = data[RowLabel(r)][column][r.task][r.seed_index];
    ++t.episodes;
    t.successes += r.success ? 1 : 0;
    latency[RowLabel(r)].push_back(r.timings.policy_ms_mean);
  }
  std::set<std::string> column_set;
  for (const auto& [row, columns] : data) {
    for (const auto& [column, tasks] : columns) column_set.insert(column);
  }
  const ojson* paper =
      o.reference && reference && reference->contains("table_V_ablation") ? &(*reference)["table_V_ablation"] : nullptr;
  if (paper) {
    for (const auto& [protocol, name] : paper_columns) {
      column_set.insert(protocol.rfind("colosseum", 0) == 0 ? protocol + " (all perturbations)" : protocol);
    }
  }
  Table t;
  t.title = "Average success rate (%) per protocol and inference time per action (ablation layout)";
  t.columns =
      Ordered(column_set, {"multi_task_18", "high_precision_7", "few_shot_10", "colosseum_20 (all perturbations)"});
  t.decimals.assign(t.columns.size(), 1);
  if (paper) {
    std::vector<std::string> paper_cols;
    for (const auto& c : (*paper)["columns"]) paper_cols.push_back(c.get<std::string>());
    for (auto it = (*paper)["rows"].begin(); it != (*paper)["rows"].end(); ++it) {
      Row row;
      row.label = it.key() + " (reported)";
      row.reported = true;
      auto value = [&](const std::string& name) {
        Cell c;
        for (size_t i = 0; i < paper_cols.size(); ++i) {
          if (paper_cols[i] == name && i < it.value().size()) {
            c.present = true;
            c.mean = it.value()[i].get<double>();
          }
        }
        return c;
      };
      for (const std::string& column : t.columns) {
        std::string protocol = column.substr(0, column.find(' '));
        auto pc = paper_columns.find(protocol);
        row.cells.push_back(pc == paper_columns.end() ? Cell{} : value(pc->second));
      }
      row.cells.push_back(value("infer_ms"));
      t.rows.push_back(row);
    }
  }
  std::map<std::string, std::map<std::string, SeedTallies>> flat;
  for (const auto& [label, columns] : data) {
    Row row;
    row.label = label;
    for (const std::string& column : t.columns) {
      auto it = columns.find(column);
      if (it == columns.end()) {
        row.cells.push_back(Cell{});
        continue;
      }
      std::vector<const SeedTallies*> tasks;
      for (const auto& [task, tallies] : it->second) {
        tasks.push_back(&tallies);
        flat[label][column + "/" + task] = tallies;
      }
      row.cells.push_back(AverageOverColumns(tasks));
    }
    Cell ms;
    ms.present = true;
    ms.mean = Mean(latency[label]);
    row.cells.push_back(ms);
    t.rows.push_back(row);
  }
  t.columns.push_back("Inference (ms)");
  t.decimals.push_back(1);
  t.notes.push_back(EpisodesNote(flat));
  t.notes.push_back("Inference (ms): mean over episodes of the policy's mean latency per Act() call on this machine.");
  if (paper) t.notes.push_back("(reported): the paper's numbers; its inference times are on one RTX 3090.");
  return {t};
}

std::string Number(double v, int decimals) {
  if (std::fabs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0;  // no "-0.0"
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string CellText(const Cell& c, int decimals, const char* pm) {
  if (!c.present) return "-";
  std::string s = Number(c.mean, decimals);
  if (c.has_std) s += std::string(pm) + Number(c.std, decimals);
  return s;
}

std::string EscapeLatex(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '_' || c == '%' || c == '&' || c == '#' || c == '$' || c == '{' || c == '}') out += '\\';
    out += c;
  }
  return out;
}

std::string EscapeCsv(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string EscapeMarkdown(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

int Decimals(const Table& t, size_t c) { return c < t.decimals.size() ? t.decimals[c] : 1; }

}  // namespace

Format ParseFormat(const std::string& name) {
  if (name == "md" || name == "markdown") return Format::kMarkdown;
  if (name == "latex" || name == "tex") return Format::kLatex;
  if (name == "csv") return Format::kCsv;
  if (name == "html") return Format::kHtml;
  throw std::invalid_argument("--format '" + name + "': expected md, latex, csv or html");
}

Layout ParseLayout(const std::string& name) {
  if (name == "tasks") return Layout::kTasks;
  if (name == "colosseum") return Layout::kColosseum;
  if (name == "ablation") return Layout::kAblation;
  throw std::invalid_argument("--layout '" + name + "': expected tasks, colosseum or ablation");
}

std::string ReferenceFile() {
  if (const char* env = std::getenv("MJBENCH_RESULTS_DATA"); env && *env)
    return std::string(env) + "/paper_tables.json";
  return std::string(MJBENCH_RESULTS_DATA) + "/paper_tables.json";
}

std::string RowLabel(const EpisodeRecord& r, bool with_nfe) {
  std::string options;
  for (const auto& [k, v] : r.policy_options) {
    if (!with_nfe && k == "nfe") continue;
    options += (options.empty() ? "" : ", ") + k + "=" + v;
  }
  return options.empty() ? r.method : r.method + " [" + options + "]";
}

std::vector<Table> BuildTables(const std::vector<EpisodeRecord>& records, const TableOptions& o) {
  ojson reference;
  const ojson* ref = nullptr;
  if (o.reference) {
    reference = LoadReference(o.reference_file.empty() ? ReferenceFile() : o.reference_file);
    ref = &reference;
  }
  switch (o.layout) {
    case Layout::kTasks:
      return TaskTables(records, o, ref);
    case Layout::kColosseum:
      return ColosseumTables(records, o, ref);
    case Layout::kAblation:
      return AblationTables(records, o, ref);
  }
  return {};
}

std::string RenderTable(const Table& t, Format format) {
  std::ostringstream out;
  switch (format) {
    case Format::kMarkdown: {
      out << "### " << EscapeMarkdown(t.title) << "\n\n| " << EscapeMarkdown(t.corner);
      for (const std::string& c : t.columns) out << " | " << EscapeMarkdown(c);
      out << " |\n|---";
      for (size_t c = 0; c < t.columns.size(); ++c) out << "|---:";
      out << "|\n";
      for (const Row& r : t.rows) {
        out << "| " << EscapeMarkdown(r.label);
        for (size_t c = 0; c < r.cells.size(); ++c) out << " | " << CellText(r.cells[c], Decimals(t, c), " ± ");
        out << " |\n";
      }
      if (!t.notes.empty()) out << "\n";
      for (const std::string& n : t.notes) out << EscapeMarkdown(n) << "\n";
      break;
    }
    case Format::kLatex: {
      out << "% " << t.title << "\n\\begin{tabular}{l" << std::string(t.columns.size(), 'r') << "}\n\\toprule\n"
          << EscapeLatex(t.corner);
      for (const std::string& c : t.columns) out << " & " << EscapeLatex(c);
      out << " \\\\\n\\midrule\n";
      for (const Row& r : t.rows) {
        out << EscapeLatex(r.label);
        for (size_t c = 0; c < r.cells.size(); ++c) out << " & " << CellText(r.cells[c], Decimals(t, c), "$\\pm$");
        out << " \\\\\n";
      }
      out << "\\bottomrule\n\\end{tabular}\n";
      for (const std::string& n : t.notes) out << "% " << n << "\n";
      break;
    }
    case Format::kCsv: {
      // Wide: one row per method, a mean and a std column per table column.
      out << "# " << t.title << "\n" << EscapeCsv(t.corner);
      for (const std::string& c : t.columns) out << "," << EscapeCsv(c) << "," << EscapeCsv(c + " std");
      out << "\n";
      for (const Row& r : t.rows) {
        out << EscapeCsv(r.label);
        for (size_t c = 0; c < r.cells.size(); ++c) {
          const Cell& cell = r.cells[c];
          out << "," << (cell.present ? Number(cell.mean, Decimals(t, c) + 1) : "") << ","
              << (cell.present && cell.has_std ? Number(cell.std, Decimals(t, c) + 1) : "");
        }
        out << "\n";
      }
      break;
    }
    case Format::kHtml: {
      out << "<table>\n<caption>" << EscapeHtml(t.title) << "</caption>\n<tr><th>" << EscapeHtml(t.corner) << "</th>";
      for (const std::string& c : t.columns) out << "<th>" << EscapeHtml(c) << "</th>";
      out << "</tr>\n";
      for (const Row& r : t.rows) {
        out << "<tr" << (r.reported ? " class=\"reported\"" : "") << "><td>" << EscapeHtml(r.label) << "</td>";
        for (size_t c = 0; c < r.cells.size(); ++c) {
          out << "<td>" << EscapeHtml(CellText(r.cells[c], Decimals(t, c), " ± ")) << "</td>";
        }
        out << "</tr>\n";
      }
      out << "</table>\n";
      for (const std::string& n : t.notes) out << "<p>" << EscapeHtml(n) << "</p>\n";
      break;
    }
  }
  return out.str();
}

std::vector<std::string> CompletenessWarnings(const std::vector<EpisodeRecord>& records) {
  struct Group {
    std::set<std::string> tasks, settings;
    std::map<std::string, int> episodes;  // "task" or "task/setting" -> records
  };
  std::map<std::pair<std::string, std::string>, Group> groups;  // (protocol, row label)
  for (const EpisodeRecord& r : records) {
    Group& g = groups[{r.protocol, RowLabel(r)}];
    g.tasks.insert(r.task);
    g.settings.insert(r.setting);
    ++g.episodes[r.setting.empty() ? r.task : r.task + "/" + r.setting];
  }
  const std::vector<std::string> builtin = benchmark::BuiltinProtocolNames();
  std::vector<std::string> warnings;
  auto list = [](const std::vector<std::string>& items) {
    std::string out;
    for (size_t i = 0; i < items.size() && i < 8; ++i) out += (i ? ", " : "") + items[i];
    if (items.size() > 8) out += ", ... (" + std::to_string(items.size() - 8) + " more)";
    return out;
  };
  for (const auto& [id, g] : groups) {
    const std::string who = "protocol " + id.first + ", " + id.second + ": ";
    if (std::find(builtin.begin(), builtin.end(), id.first) != builtin.end()) {
      const benchmark::Protocol p = benchmark::LoadProtocol(id.first);
      std::vector<std::string> missing_tasks, missing_settings;
      for (const std::string& t : p.tasks) {
        if (!g.tasks.count(t)) missing_tasks.push_back(t);
      }
      for (const benchmark::Setting& s : p.settings) {
        if (!g.settings.count(s.name)) missing_settings.push_back(s.name.empty() ? "(none)" : s.name);
      }
      if (!missing_tasks.empty()) {
        warnings.push_back(who + "records of " + std::to_string(p.tasks.size() - missing_tasks.size()) + " of its " +
                           std::to_string(p.tasks.size()) + " tasks (missing " + list(missing_tasks) +
                           "): its averages are over the tasks present");
      }
      if (!missing_settings.empty()) {
        warnings.push_back(who + "no records of setting(s) " + list(missing_settings));
      }
    }
    const auto [fewest, most] = std::minmax_element(g.episodes.begin(), g.episodes.end(),
                                                    [](const auto& a, const auto& b) { return a.second < b.second; });
    if (fewest->second != most->second) {
      warnings.push_back(who + "episodes per task differ, from " + std::to_string(fewest->second) + " (" +
                         fewest->first + ") to " + std::to_string(most->second) + " (" + most->first +
                         "): the sweep looks incomplete");
    }
  }
  return warnings;
}

std::string RenderTables(const std::vector<EpisodeRecord>& records, const TableOptions& o) {
  const std::vector<Table> tables = BuildTables(records, o);
  std::string out;
  for (size_t i = 0; i < tables.size(); ++i) {
    if (i > 0) out += "\n";
    out += RenderTable(tables[i], o.format);
  }
  if (tables.empty()) {
    out = o.format == Format::kCsv || o.format == Format::kLatex ? "# no records for this layout\n"
                                                                 : "No records for this layout.\n";
  }
  return out;
}

std::string EscapeHtml(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace mjbench::results
