#include "results/report.h"

#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <tuple>

#include <nlohmann/json.hpp>

#include "benchmark/protocol.h"
#include "benchmark/record.h"
#include "benchmark/video.h"
#include "results/output_file.h"
#include "results/plots.h"
#include "results/tables.h"

namespace mjbench::results {
namespace {

namespace fs = std::filesystem;
using benchmark::EpisodeRecord;

std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string H(const std::string& text) { return EscapeHtml(text); }

// A relative path made safe in an href or src: every byte but [A-Za-z0-9._/-] percent-encoded.
std::string UrlPath(const std::string& path) {
  std::string out;
  for (unsigned char c : path) {
    if (std::isalnum(c) || c == '.' || c == '_' || c == '/' || c == '-') {
      out += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    }
  }
  return out;
}

// A folder name safe in a URL and on every file system.
std::string SafeName(const std::string& name) {
  std::string out;
  for (unsigned char c : name) out += std::isalnum(c) || c == '.' || c == '_' || c == '-' ? static_cast<char>(c) : '_';
  if (out.empty() || out == "." || out == "..") out = "sweep";
  return out;
}

// The value on the first line of a file that starts with `key` ("model name\t: X", KEY="X"),
// "" if there is none or the file cannot be read.
std::string FileValue(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) != 0) continue;
    std::string value = line.substr(key.size());
    const size_t start = value.find_first_not_of(" \t:=\"");
    if (start == std::string::npos) return "";
    value = value.substr(start);
    while (!value.empty() && (value.back() == '"' || value.back() == ' ')) value.pop_back();
    return value;
  }
  return "";
}

struct Sweep {
  std::string folder;  // as given
  std::string name;    // its page's folder under OUT
  std::vector<EpisodeRecord> records;
  nlohmann::ordered_json machine;  // SWEEP/machine.json, null if none
  // Per record: its thumbnail and video were found and copied into OUT/<name>/.
  std::vector<bool> has_thumbnail, has_video;
};

// Tasks in a built-in protocol's order where there is one, then alphabetically.
std::vector<std::string> TaskOrder(const std::vector<EpisodeRecord>& records) {
  std::set<std::string> tasks;
  std::set<std::string> protocols;
  for (const EpisodeRecord& r : records) {
    tasks.insert(r.task);
    protocols.insert(r.protocol);
  }
  std::vector<std::string> out;
  const std::vector<std::string> builtin = benchmark::BuiltinProtocolNames();
  for (const std::string& p : protocols) {
    if (std::find(builtin.begin(), builtin.end(), p) == builtin.end()) continue;
    for (const std::string& t : benchmark::LoadProtocol(p).tasks) {
      if (tasks.count(t) && std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
    }
  }
  for (const std::string& t : tasks) {
    if (std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
  }
  return out;
}

std::vector<std::string> RowLabels(const std::vector<EpisodeRecord>& records) {
  std::set<std::string> labels;
  for (const EpisodeRecord& r : records) labels.insert(RowLabel(r));
  return {labels.begin(), labels.end()};
}

const char kStyle[] = R"(<style>
body { font-family: sans-serif; font-size: 14px; margin: 24px; color: #222; max-width: 1500px; }
h1 { font-size: 22px; margin-bottom: 4px; } h2 { font-size: 18px; margin-top: 28px; border-bottom: 1px solid #ddd; }
h3 { font-size: 15px; margin: 18px 0 6px; }
nav a { margin-right: 12px; }
table { border-collapse: collapse; margin: 8px 0; font-size: 13px; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: right; white-space: nowrap; }
th:first-child, td:first-child { text-align: left; }
tr.reported td { color: #777; font-style: italic; }
caption { text-align: left; font-weight: bold; padding: 4px 0; }
table.kv td { text-align: left; white-space: normal; }
.scroll { overflow-x: auto; }
.scroll p, .note { color: #555; font-size: 12px; } .scroll p, p.note { margin: 4px 0; }
.plots img { max-width: 640px; border: 1px solid #eee; margin: 4px; vertical-align: top; }
.side { display: flex; flex-wrap: wrap; gap: 0 32px; align-items: flex-start; }
.side > div { max-width: 100%; }
table.episodes td, table.episodes th { border: none; padding: 2px; vertical-align: top; text-align: left; }
table.episodes th { font-weight: normal; color: #555; }
table.episodes th.row { font-weight: bold; color: #222; padding-right: 8px; }
figure.ep { margin: 0; width: 132px; font-size: 11px; border: 3px solid #ccc; border-radius: 4px; padding: 2px;
            white-space: normal; }
figure.ep.success { border-color: #59a14f; } figure.ep.failure { border-color: #e15759; }
figure.ep img { width: 128px; height: 128px; display: block; image-rendering: pixelated; }
.noimage { width: 128px; height: 128px; background: #eee; color: #777; display: flex; align-items: center;
           justify-content: center; }
.badge { font-weight: bold; } .success .badge { color: #2e7d32; } .failure .badge { color: #c62828; }
.instruction { color: #555; }
body.failures-only figure.ep.success { visibility: hidden; }
</style>
)";

// Hides the successful episodes of the grids, keeping the columns aligned (the page's only script).
const char kFilterScript[] = R"(<script>
document.getElementById('failures-only').addEventListener('change', function (e) {
  document.body.classList.toggle('failures-only', e.target.checked);
});
</script>
)";

std::string KeyValueTable(const std::vector<std::pair<std::string, std::string>>& rows) {
  std::string out = "<table class=\"kv\">\n";
  for (const auto& [k, v] : rows) out += "<tr><th>" + H(k) + "</th><td>" + H(v) + "</td></tr>\n";
  return out + "</table>\n";
}

std::string Joined(const std::set<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

std::string OptionsText(const std::map<std::string, std::string>& options) {
  std::string out;
  for (const auto& [k, v] : options) out += (out.empty() ? "" : ", ") + k + "=" + v;
  return out.empty() ? "(none)" : out;
}

std::string Percent(int part, int whole) { return whole > 0 ? Fixed(100.0 * part / whole, 0) + " %" : "-"; }

// The protocol and what was evaluated: the built-in protocol's definition where the records name
// one, and per method what the records themselves say.
std::string ProtocolSection(const std::vector<EpisodeRecord>& records) {
  std::string out = "<h2 id=\"protocol\">Protocol and settings</h2>\n<div class=\"side\">\n";
  std::set<std::string> protocols;
  for (const EpisodeRecord& r : records) protocols.insert(r.protocol);
  const std::vector<std::string> builtin = benchmark::BuiltinProtocolNames();
  for (const std::string& name : protocols) {
    out += "<div>\n<h3>Protocol " + H(name) + "</h3>\n";
    if (std::find(builtin.begin(), builtin.end(), name) == builtin.end()) {
      out += "<p class=\"note\">Not a built-in protocol: the methods' tables say what its records hold.</p>\n</div>\n";
      continue;
    }
    const benchmark::Protocol p = benchmark::LoadProtocol(name);
    std::string cameras, tasks, settings;
    for (const std::string& c : p.cameras) cameras += (cameras.empty() ? "" : ", ") + c;
    for (const std::string& t : p.tasks) tasks += (tasks.empty() ? "" : ", ") + t;
    for (const benchmark::Setting& s : p.settings) {
      settings += (settings.empty() ? "" : ", ") + (s.name.empty() ? std::string("(none)") : s.name);
    }
    out += KeyValueTable({{"description", p.description},
                          {"source", p.source},
                          {"tasks", std::to_string(p.tasks.size()) + ": " + tasks},
                          {"cameras", cameras},
                          {"image size", std::to_string(p.image_size) + " x " + std::to_string(p.image_size)},
                          {"episode length", std::to_string(p.episode_length) + " keyframe actions"},
                          {"test episodes", std::to_string(p.eval_episodes) + " per task and setting"},
                          {"seed indices", std::to_string(p.seeds)},
                          {"settings", settings},
                          {"reference table", p.reference.empty() ? "(none)" : p.reference}}) +
           "</div>\n";
  }
  struct Run {
    std::set<std::string> policies, options, policy_settings, checkpoints, protocols, settings, tasks, seeds, lengths,
        variation_modes, base_seeds, versions;
    int episodes = 0;
  };
  std::map<std::string, Run> runs;
  for (const EpisodeRecord& r : records) {
    Run& run = runs[RowLabel(r)];
    run.policies.insert(r.policy);
    run.options.insert(OptionsText(r.policy_options));
    run.policy_settings.insert(OptionsText(r.policy_settings));
    run.checkpoints.insert(r.checkpoint.empty() ? "(none)" : r.checkpoint + " (" + r.checkpoint_hash + ")");
    run.protocols.insert(r.protocol);
    run.settings.insert(r.setting.empty() ? "(none)" : r.setting);
    run.tasks.insert(r.task);
    run.seeds.insert(std::to_string(r.seed_index));
    run.lengths.insert(std::to_string(r.episode_length));
    run.variation_modes.insert(r.variation_mode);
    run.base_seeds.insert(std::to_string(r.base_seed));
    run.versions.insert(r.mjbench_version);
    ++run.episodes;
  }
  for (const auto& [label, run] : runs) {
    out += "<div>\n<h3>Method " + H(label) + "</h3>\n" +
           KeyValueTable({{"policy", Joined(run.policies)},
                          {"policy options", Joined(run.options)},
                          {"policy settings", Joined(run.policy_settings)},
                          {"checkpoint", Joined(run.checkpoints)},
                          {"protocol", Joined(run.protocols)},
                          {"settings", Joined(run.settings)},
                          {"tasks", std::to_string(run.tasks.size())},
                          {"episodes recorded", std::to_string(run.episodes)},
                          {"seed indices", Joined(run.seeds)},
                          {"variations", Joined(run.variation_modes)},
                          {"base seed", Joined(run.base_seeds)},
                          {"episode length", Joined(run.lengths)},
                          {"mjbench version", Joined(run.versions)}}) +
           "</div>\n";
  }
  return out + "</div>\n";
}

std::string SuccessSection(const std::vector<EpisodeRecord>& records, const ReportOptions& o) {
  std::string out = "<h2 id=\"success\">Success</h2>\n<div class=\"scroll\">\n";
  TableOptions t;
  t.format = Format::kHtml;
  t.reference = o.reference;
  t.reference_file = o.reference_file;
  t.layout = Layout::kTasks;
  for (const Table& table : BuildTables(records, t)) out += RenderTable(table, Format::kHtml);
  bool settings = false;
  for (const EpisodeRecord& r : records) settings = settings || !r.setting.empty();
  if (settings) {
    t.layout = Layout::kColosseum;
    for (const Table& table : BuildTables(records, t)) out += RenderTable(table, Format::kHtml);
  }
  return out + "</div>\n";
}

// Writes the plots into PAGE_DIR/plots and shows them.
std::string PlotsSection(const std::vector<EpisodeRecord>& records, const std::string& page_dir) {
  std::string out = "<h2 id=\"plots\">Plots</h2>\n<div class=\"plots\">\n";
  for (const std::string& file : WritePlots(records, page_dir + "/plots")) {
    const std::string name = fs::path(file).filename().string();
    out += "<img src=\"plots/" + UrlPath(name) + "\" alt=\"" + H(name) + "\">\n";
  }
  return out + "</div>\n";
}

// Episodes per outcome, one row per task and method.
std::string FailuresSection(const std::vector<EpisodeRecord>& records) {
  std::map<std::pair<std::string, std::string>, std::map<benchmark::Failure, int>> counts;
  std::set<benchmark::Failure> seen;
  for (const EpisodeRecord& r : records) {
    ++counts[{r.task, RowLabel(r)}][r.failure];
    seen.insert(r.failure);
  }
  std::vector<benchmark::Failure> columns;
  for (benchmark::Failure f : benchmark::AllFailures()) {
    if (seen.count(f)) columns.push_back(f);
  }
  std::string out =
      "<h2 id=\"failures\">Failure reasons</h2>\n<div class=\"scroll\">\n<table>\n<caption>Episodes per outcome, per "
      "task and method</caption>\n<tr><th>Task</th><th>Method</th><th>Episodes</th>";
  for (benchmark::Failure f : columns) {
    out += "<th>" + H(f == benchmark::Failure::kNone ? "success" : benchmark::FailureName(f)) + "</th>";
  }
  out += "</tr>\n";
  for (const std::string& task : TaskOrder(records)) {
    for (const std::string& label : RowLabels(records)) {
      auto it = counts.find({task, label});
      if (it == counts.end()) continue;
      int total = 0;
      for (const auto& [f, n] : it->second) total += n;
      out += "<tr><td>" + H(task) + "</td><td>" + H(label) + "</td><td>" + std::to_string(total) + "</td>";
      for (benchmark::Failure f : columns) {
        auto c = it->second.find(f);
        out += "<td>" + (c == it->second.end() ? std::string() : std::to_string(c->second)) + "</td>";
      }
      out += "</tr>\n";
    }
  }
  return out + "</table>\n</div>\n";
}

// Latency per action and wall time, per method.
std::string TimingSection(const std::vector<EpisodeRecord>& records) {
  struct Sums {
    int episodes = 0, actions = 0;
    double policy_ms = 0, policy_ms_max = 0, planning_ms = 0, render_ms = 0, wall_s = 0, sim_s = 0;
  };
  std::map<std::string, Sums> sums;
  for (const EpisodeRecord& r : records) {
    Sums& s = sums[RowLabel(r)];
    ++s.episodes;
    s.actions += r.steps;
    s.policy_ms += r.timings.policy_ms_mean;
    s.policy_ms_max = std::max(s.policy_ms_max, r.timings.policy_ms_max);
    s.planning_ms += r.timings.planning_ms_mean;
    s.render_ms += r.timings.render_ms_mean;
    s.wall_s += r.timings.wall_s;
    s.sim_s += r.timings.sim_s;
  }
  std::string out =
      "<h2 id=\"timing\">Latency and wall time</h2>\n<div class=\"scroll\">\n<table>\n<caption>Per method: "
      "milliseconds per action (mean over episodes of each episode's mean), seconds per episode</caption>\n"
      "<tr><th>Method</th><th>Episodes</th><th>Actions</th><th>Policy ms/action</th><th>Policy ms max</th>"
      "<th>Planning ms/action</th><th>Render ms/observation</th><th>Wall s/episode</th><th>Wall s total</th>"
      "<th>Simulated s total</th></tr>\n";
  for (const auto& [label, s] : sums) {
    const double n = std::max(1, s.episodes);
    out += "<tr><td>" + H(label) + "</td><td>" + std::to_string(s.episodes) + "</td><td>" + std::to_string(s.actions) +
           "</td><td>" + Fixed(s.policy_ms / n, 2) + "</td><td>" + Fixed(s.policy_ms_max, 2) + "</td><td>" +
           Fixed(s.planning_ms / n, 1) + "</td><td>" + Fixed(s.render_ms / n, 2) + "</td><td>" +
           Fixed(s.wall_s / n, 2) + "</td><td>" + Fixed(s.wall_s, 1) + "</td><td>" + Fixed(s.sim_s, 1) + "</td></tr>\n";
  }
  return out +
         "</table>\n<p>Wall time is each episode's own (set-up, policy, planning, simulation, video), summed over "
         "episodes: with several workers the sweep took less. A worker's first episode of a task does not include "
         "compiling its scene.</p>\n</div>\n";
}

std::string MachineSection(const std::vector<const Sweep*>& sweeps) {
  std::string out = "<h2 id=\"machine\">Machine</h2>\n<div class=\"side\">\n";
  bool missing = false;
  for (const Sweep* s : sweeps) {
    if (s->machine.is_object()) {
      std::vector<std::pair<std::string, std::string>> rows;
      for (auto it = s->machine.begin(); it != s->machine.end(); ++it) {
        rows.push_back({it.key(), it.value().is_string() ? it.value().get<std::string>() : it.value().dump()});
      }
      out += "<div>\n<h3>Sweep " + H(s->name) + " ran on</h3>\n" + KeyValueTable(rows) + "</div>\n";
    } else {
      missing = true;
    }
  }
  if (missing) {
    std::string names;
    for (const Sweep* s : sweeps) {
      if (!s->machine.is_object()) names += (names.empty() ? "" : ", ") + s->name;
    }
    out += "<div>\n<h3>This report was built on</h3>\n<p class=\"note\">Sweep(s) " + H(names) +
           ": no machine.json in the folder, and records do not say which machine ran them.</p>\n" +
           KeyValueTable(DescribeMachine()) + "</div>\n";
  }
  return out + "</div>\n";
}

std::string Outcome(const EpisodeRecord& r) {
  return r.success ? "success" : r.failure == benchmark::Failure::kNone ? "failure" : benchmark::FailureName(r.failure);
}

// One episode's card: thumbnail (a link to the video), outcome, actions, wall time. `media` is the
// sweep's media folder relative to the page ("" or "<sweep>/").
std::string EpisodeCard(const Sweep& sweep, size_t i, const std::string& media) {
  const EpisodeRecord& r = sweep.records[i];
  const std::string video = media + r.video;
  std::string image = sweep.has_thumbnail[i]
                          ? "<img src=\"" + UrlPath(media + benchmark::ThumbnailPath(r)) + "\" alt=\"" + H(r.task) +
                                " episode " + std::to_string(r.episode) + "\">"
                          : "<div class=\"noimage\">no thumbnail</div>";
  if (sweep.has_video[i]) image = "<a href=\"" + UrlPath(video) + "\">" + image + "</a>";
  const std::string title = r.instruction + (r.failure_detail.empty() ? "" : "\n" + r.failure_detail);
  return "<figure class=\"ep " + std::string(r.success ? "success" : "failure") + "\" title=\"" + H(title) + "\">" +
         image + "<figcaption>v" + std::to_string(r.variation) + " <span class=\"badge\">" + H(Outcome(r)) +
         "</span><br>" + std::to_string(r.steps) + (r.steps == 1 ? " action, " : " actions, ") +
         Fixed(r.timings.wall_s, 1) + " s" +
         (sweep.has_video[i] ? ", <a href=\"" + UrlPath(video) + "\">video</a>" : std::string()) +
         "<br><span class=\"instruction\">" + H(r.instruction) + "</span></figcaption></figure>";
}

// Per task, a grid of its episodes: a row per sweep, method, setting and seed index, a column per
// test episode, which is the same scene in every row.
std::string EpisodesSection(const std::vector<const Sweep*>& sweeps, bool index_page) {
  std::string out =
      "<h2 id=\"episodes\">Episodes</h2>\n<p class=\"note\">Thumbnail: the first observation (first video camera). "
      "Green: solved; red: failed, with the reason (hover for the instruction and the detail). A thumbnail links to "
      "the episode's video where there is one. Episode k is the same scene in every row.</p>\n"
      "<p><label><input type=\"checkbox\" id=\"failures-only\"> failures only</label></p>\n<div class=\"side\">\n";
  std::vector<EpisodeRecord> all;
  for (const Sweep* s : sweeps) all.insert(all.end(), s->records.begin(), s->records.end());
  using RowKey = std::tuple<size_t, std::string, std::string, int>;  // sweep, label, setting, seed index
  for (const std::string& task : TaskOrder(all)) {
    std::map<RowKey, std::map<int, std::pair<const Sweep*, size_t>>> rows;
    std::set<int> episodes;
    int solved = 0, total = 0;
    for (size_t s = 0; s < sweeps.size(); ++s) {
      for (size_t i = 0; i < sweeps[s]->records.size(); ++i) {
        const EpisodeRecord& r = sweeps[s]->records[i];
        if (r.task != task) continue;
        rows[{s, RowLabel(r), r.setting, r.seed_index}][r.episode] = {sweeps[s], i};
        episodes.insert(r.episode);
        ++total;
        solved += r.success ? 1 : 0;
      }
    }
    out += "<div>\n<h3 id=\"task-" + H(task) + "\">" + H(task) + " <span class=\"note\">" + std::to_string(solved) +
           " of " + std::to_string(total) +
           " solved</span></h3>\n<div class=\"scroll\">\n<table class=\"episodes\">\n<tr><th></th>";
    for (int e : episodes) out += "<th>episode " + std::to_string(e) + "</th>";
    out += "</tr>\n";
    for (const auto& [key, cells] : rows) {
      const auto& [s, label, setting, seed] = key;
      std::string header = H(label);
      if (!setting.empty()) header += "<br>" + H(setting);
      if (seed > 0) header += "<br>seed " + std::to_string(seed);
      if (index_page && sweeps[s]->name != label)
        header += "<br><span class=\"note\">" + H(sweeps[s]->name) + "</span>";
      out += "<tr><th class=\"row\">" + header + "</th>";
      for (int e : episodes) {
        auto it = cells.find(e);
        const std::string media = index_page ? sweeps[s]->name + "/" : "";
        out += "<td>" + (it == cells.end() ? std::string() : EpisodeCard(*it->second.first, it->second.second, media)) +
               "</td>";
      }
      out += "</tr>\n";
    }
    out += "</table>\n</div>\n</div>\n";
  }
  return out + "</div>\n";
}

// One line per method: episodes solved.
std::string Overview(const std::vector<EpisodeRecord>& records) {
  std::map<std::string, std::pair<int, int>> solved;  // label -> (solved, episodes)
  std::set<std::string> protocols, tasks;
  for (const EpisodeRecord& r : records) {
    auto& [s, n] = solved[RowLabel(r)];
    s += r.success ? 1 : 0;
    ++n;
    protocols.insert(r.protocol);
    tasks.insert(r.task);
  }
  std::string out = "<p>" + std::to_string(records.size()) + " episodes of " + std::to_string(tasks.size()) +
                    " task(s), protocol " + H(Joined(protocols)) + ". Solved: ";
  std::string parts;
  for (const auto& [label, c] : solved) {
    parts += (parts.empty() ? "" : "; ") + std::string("<b>") + H(label) + "</b> " + std::to_string(c.first) + " of " +
             std::to_string(c.second) + " (" + Percent(c.first, c.second) + ")";
  }
  return out + parts + ".</p>\n";
}

std::string Footer() {
  const std::time_t now = std::time(nullptr);
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  return std::string("<p class=\"note\">Made by <code>mjbench report</code> (mjbench ") + benchmark::Version() +
         ") from the records alone, " + when + ".</p>\n";
}

// A page of these sweeps: the one of a sweep, or the index of all of them.
std::string Page(const std::string& title, const std::string& intro, const std::vector<const Sweep*>& sweeps,
                 bool index_page, const std::string& page_dir, const ReportOptions& o) {
  std::vector<EpisodeRecord> records;
  for (const Sweep* s : sweeps) records.insert(records.end(), s->records.begin(), s->records.end());
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + H(title) + "</title>\n" +
         kStyle + "</head>\n<body>\n<h1>" + H(title) + "</h1>\n" + intro + Overview(records) +
         "<nav><a href=\"#success\">Success</a><a href=\"#episodes\">Episodes</a><a href=\"#failures\">Failure "
         "reasons</a><a href=\"#plots\">Plots</a><a href=\"#timing\">Latency and wall time</a><a "
         "href=\"#protocol\">Protocol and settings</a><a href=\"#machine\">Machine</a></nav>\n" +
         SuccessSection(records, o) + EpisodesSection(sweeps, index_page) + FailuresSection(records) +
         PlotsSection(records, page_dir) + TimingSection(records) + ProtocolSection(records) + MachineSection(sweeps) +
         Footer() + kFilterScript + "</body>\n</html>\n";
}

std::vector<Sweep> ReadSweeps(const ReportOptions& o, ReportSummary& summary) {
  if (o.sweeps.empty()) throw std::invalid_argument("no sweep folders given");
  std::vector<Sweep> sweeps;
  std::set<std::string> names;
  for (const std::string& folder : o.sweeps) {
    if (!fs::is_directory(folder)) {
      throw std::invalid_argument("sweep folder " + folder + " does not exist or is not a folder");
    }
    std::error_code ignored;
    if (fs::exists(o.out_dir) && fs::equivalent(folder, o.out_dir, ignored)) {
      throw std::invalid_argument("the report folder " + o.out_dir + " is the sweep folder " + folder +
                                  "; expected a folder of its own");
    }
    bool has_records = false;
    for (const auto& e : fs::directory_iterator(folder)) {
      const std::string name = e.path().filename().string();
      has_records = has_records || (name.starts_with("records-") && name.ends_with(".jsonl"));
    }
    if (!has_records) {
      throw std::invalid_argument("sweep folder " + folder +
                                  " holds no records-*.jsonl; expected the --out folder of mjbench sweep or eval");
    }
    Sweep s;
    s.folder = folder;
    const benchmark::RecordSet set = benchmark::ReadRecords({folder});
    for (const std::string& w : set.warnings) summary.warnings.push_back(w);
    if (set.records.empty()) {
      throw std::invalid_argument("sweep folder " + folder + " holds no readable record (see the warnings)");
    }
    s.records = set.records;
    const fs::path normal = fs::path(folder).lexically_normal();
    std::string base = normal.filename().string();
    if (base.empty()) base = normal.parent_path().filename().string();
    base = SafeName(base);
    if (base == "plots") base = "sweep_plots";  // OUT/plots holds the index's plots
    s.name = base;
    for (int k = 2; names.count(s.name); ++k) s.name = base + "_" + std::to_string(k);
    names.insert(s.name);
    const std::string machine = folder + "/machine.json";
    if (fs::exists(machine)) {
      std::ifstream in(machine);
      try {
        s.machine = nlohmann::ordered_json::parse(in);
      } catch (const nlohmann::json::exception& e) {
        summary.warnings.push_back(machine + ": not JSON, left out: " + e.what());
      }
    }
    summary.episodes += static_cast<int>(s.records.size());
    sweeps.push_back(std::move(s));
  }
  return sweeps;
}

// Copies a sweep's thumbnails and videos into OUT/<sweep>/, noting which episodes have them.
void CopyMedia(Sweep& sweep, const std::string& out_dir, ReportSummary& summary) {
  auto copy = [&](const std::string& relative) {
    const fs::path from = fs::path(sweep.folder) / relative, to = fs::path(out_dir) / sweep.name / relative;
    std::error_code error;
    fs::create_directories(to.parent_path(), error);
    if (!error) fs::copy_file(from, to, fs::copy_options::overwrite_existing, error);
    if (error) throw std::runtime_error("cannot copy " + from.string() + " to " + to.string() + ": " + error.message());
  };
  for (const EpisodeRecord& r : sweep.records) {
    const std::string thumbnail = benchmark::ThumbnailPath(r);
    const bool has_thumbnail = fs::is_regular_file(fs::path(sweep.folder) / thumbnail);
    const bool has_video = !r.video.empty() && fs::is_regular_file(fs::path(sweep.folder) / r.video);
    if (!r.video.empty() && !has_video) {
      summary.warnings.push_back(sweep.folder + ": " + r.task + " episode " + std::to_string(r.episode) +
                                 ": its record names the video " + r.video + ", which is not there");
    }
    if (has_thumbnail) {
      copy(thumbnail);
      ++summary.thumbnails;
    }
    if (has_video) {
      copy(r.video);
      ++summary.videos;
    }
    sweep.has_thumbnail.push_back(has_thumbnail);
    sweep.has_video.push_back(has_video);
  }
}

}  // namespace

ReportSummary WriteReport(const ReportOptions& o) {
  ReportSummary summary;
  std::vector<Sweep> sweeps = ReadSweeps(o, summary);
  fs::create_directories(o.out_dir);
  std::vector<const Sweep*> every;
  for (Sweep& s : sweeps) {
    CopyMedia(s, o.out_dir, summary);
    every.push_back(&s);
  }
  for (const Sweep& s : sweeps) {
    const std::string page_dir = o.out_dir + "/" + s.name;
    const std::string intro = "<p class=\"note\">Records from <code>" + H(s.folder) +
                              "</code>. <a href=\"../index.html\">Every sweep of this report</a></p>\n";
    const std::string page = page_dir + "/index.html";
    WriteFileAtomically(page, Page("Sweep " + s.name, intro, {&s}, false, page_dir, o));
    summary.pages.push_back(page);
  }
  std::string intro = "<p class=\"note\">One page per sweep:";
  for (const Sweep& s : sweeps) {
    intro += " <a href=\"" + UrlPath(s.name) + "/index.html\">" + H(s.name) + "</a> (<code>" + H(s.folder) + "</code>)";
  }
  intro += ".</p>\n";
  summary.index = o.out_dir + "/index.html";
  WriteFileAtomically(summary.index, Page("mjbench report", intro, every, true, o.out_dir, o));
  return summary;
}

std::vector<std::pair<std::string, std::string>> DescribeMachine() {
  std::vector<std::pair<std::string, std::string>> out;
  char host[256] = {0};
  if (::gethostname(host, sizeof host - 1) == 0) out.push_back({"host", host});
  const std::string cpu = FileValue("/proc/cpuinfo", "model name");
  if (!cpu.empty()) out.push_back({"CPU", cpu});
  out.push_back({"cores", std::to_string(std::thread::hardware_concurrency())});
  const std::string memory = FileValue("/proc/meminfo", "MemTotal");
  if (!memory.empty()) {
    // "16314056 kB"
    try {
      out.push_back({"memory", Fixed(std::stod(memory) / (1024.0 * 1024.0), 1) + " GiB"});
    } catch (const std::exception&) {
      out.push_back({"memory", memory});
    }
  }
  const std::string os = FileValue("/etc/os-release", "PRETTY_NAME");
  if (!os.empty()) out.push_back({"operating system", os});
  struct utsname u {};
  if (::uname(&u) == 0) out.push_back({"kernel", std::string(u.sysname) + " " + u.release + " " + u.machine});
  return out;
}

void WriteMachineFile(const std::string& dir) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [k, v] : DescribeMachine()) j[k] = v;
  WriteFileAtomically(dir + "/machine.json", j.dump(2) + "\n");
}

}  // namespace mjbench::results
