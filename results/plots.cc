#include "results/plots.h"

#include "results/output_file.h"
#include "results/tables.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace mjbench::results {
namespace {

const char* kColors[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                         "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};

std::string F(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

// The frame both charts share: y axis 0..100 % with grid lines, title, legend.
struct Frame {
  double left = 60, top = 50, plot_w = 600, plot_h = 260, bottom = 150;
  double width() const { return left + plot_w + 220; }
  double height() const { return top + plot_h + bottom; }
  double Y(double percent) const { return top + plot_h * (1 - percent / 100.0); }
};

void Open(std::ostringstream& o, const Frame& f, const std::string& title, const std::string& y_label) {
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << F(f.width()) << "\" height=\"" << F(f.height())
    << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << F(f.left) << "\" y=\"24\" font-size=\"14\">" << EscapeHtml(title) << "</text>\n";
  for (int p = 0; p <= 100; p += 20) {
    o << "<line x1=\"" << F(f.left) << "\" x2=\"" << F(f.left + f.plot_w) << "\" y1=\"" << F(f.Y(p)) << "\" y2=\""
      << F(f.Y(p)) << "\" stroke=\"#dddddd\"/>\n"
      << "<text x=\"" << F(f.left - 6) << "\" y=\"" << F(f.Y(p) + 4) << "\" text-anchor=\"end\">" << p << "</text>\n";
  }
  o << "<text transform=\"translate(16," << F(f.top + f.plot_h / 2) << ") rotate(-90)\" text-anchor=\"middle\">"
    << EscapeHtml(y_label) << "</text>\n"
    << "<line x1=\"" << F(f.left) << "\" x2=\"" << F(f.left) << "\" y1=\"" << F(f.top) << "\" y2=\""
    << F(f.top + f.plot_h) << "\" stroke=\"black\"/>\n"
    << "<line x1=\"" << F(f.left) << "\" x2=\"" << F(f.left + f.plot_w) << "\" y1=\"" << F(f.top + f.plot_h)
    << "\" y2=\"" << F(f.top + f.plot_h) << "\" stroke=\"black\"/>\n";
}

void Legend(std::ostringstream& o, const Frame& f, const std::vector<std::string>& labels) {
  for (size_t i = 0; i < labels.size(); ++i) {
    const double y = f.top + 16.0 * static_cast<double>(i);
    o << "<rect x=\"" << F(f.left + f.plot_w + 16) << "\" y=\"" << F(y) << "\" width=\"10\" height=\"10\" fill=\""
      << kColors[i % 10] << "\"/>\n"
      << "<text x=\"" << F(f.left + f.plot_w + 32) << "\" y=\"" << F(y + 9) << "\">" << EscapeHtml(labels[i])
      << "</text>\n";
  }
}

}  // namespace

std::string BarChartSvg(const Table& table) {
  std::vector<size_t> columns;
  for (size_t c = 0; c < table.columns.size(); ++c) {
    if (table.columns[c].rfind("Avg.", 0) != 0) columns.push_back(c);
  }
  Frame f;
  const size_t bars = std::max<size_t>(1, table.rows.size());
  const double bar_w = 10, gap = 14;
  const double group_w = bar_w * static_cast<double>(bars) + gap;
  f.plot_w = std::max(300.0, group_w * static_cast<double>(columns.size()) + gap);
  std::ostringstream o;
  Open(o, f, table.title, "success rate (%)");
  for (size_t g = 0; g < columns.size(); ++g) {
    const double x0 = f.left + gap + group_w * static_cast<double>(g);
    for (size_t r = 0; r < table.rows.size(); ++r) {
      const Cell& cell = table.rows[r].cells[columns[g]];
      if (!cell.present) continue;
      const double v = std::clamp(cell.mean, 0.0, 100.0);
      const double x = x0 + bar_w * static_cast<double>(r);
      o << "<rect x=\"" << F(x) << "\" y=\"" << F(f.Y(v)) << "\" width=\"" << F(bar_w - 1) << "\" height=\""
        << F(f.Y(0) - f.Y(v)) << "\" fill=\"" << kColors[r % 10] << "\"><title>" << EscapeHtml(table.rows[r].label)
        << ", " << EscapeHtml(table.columns[columns[g]]) << ": " << F(cell.mean) << "</title></rect>\n";
      if (cell.has_std && cell.std > 0) {
        const double cx = x + (bar_w - 1) / 2;
        o << "<line x1=\"" << F(cx) << "\" x2=\"" << F(cx) << "\" y1=\"" << F(f.Y(std::min(100.0, v + cell.std)))
          << "\" y2=\"" << F(f.Y(std::max(0.0, v - cell.std))) << "\" stroke=\"black\"/>\n";
      }
    }
    const double cx = x0 + bar_w * static_cast<double>(bars) / 2;
    o << "<text transform=\"translate(" << F(cx) << "," << F(f.top + f.plot_h + 10) << ") rotate(45)\">"
      << EscapeHtml(table.columns[columns[g]]) << "</text>\n";
  }
  std::vector<std::string> labels;
  for (const Row& r : table.rows) labels.push_back(r.label);
  Legend(o, f, labels);
  o << "</svg>\n";
  return o.str();
}

std::string NfeChartSvg(const std::vector<benchmark::EpisodeRecord>& records) {
  // label -> nfe -> (protocol/task) -> seed -> (episodes, successes)
  std::map<std::string, std::map<double, std::map<std::string, std::map<int, std::pair<int, int>>>>> data;
  for (const benchmark::EpisodeRecord& r : records) {
    auto it = r.policy_options.find("nfe");
    if (it == r.policy_options.end()) continue;
    double nfe = 0;
    try {
      nfe = std::stod(it->second);
    } catch (const std::exception&) {
      continue;
    }
    auto& t = data[RowLabel(r, false)][nfe][r.protocol + "/" + r.task + "/" + r.setting][r.seed_index];
    ++t.first;
    t.second += r.success ? 1 : 0;
  }
  if (data.empty()) return "";
  std::set<double> nfes;
  for (const auto& [label, by_nfe] : data) {
    for (const auto& [nfe, tasks] : by_nfe) nfes.insert(nfe);
  }
  const std::vector<double> xs(nfes.begin(), nfes.end());
  Frame f;
  auto X = [&](double nfe) {
    const size_t i = static_cast<size_t>(std::find(xs.begin(), xs.end(), nfe) - xs.begin());
    return xs.size() < 2 ? f.left + f.plot_w / 2
                         : f.left + 20 + (f.plot_w - 40) * static_cast<double>(i) / (xs.size() - 1);
  };
  std::ostringstream o;
  Open(o, f, "Success rate against the number of function evaluations (NFE)", "success rate (%)");
  for (double nfe : xs) {
    o << "<text x=\"" << F(X(nfe)) << "\" y=\"" << F(f.top + f.plot_h + 16) << "\" text-anchor=\"middle\">" << F(nfe)
      << "</text>\n";
  }
  o << "<text x=\"" << F(f.left + f.plot_w / 2) << "\" y=\"" << F(f.top + f.plot_h + 36)
    << "\" text-anchor=\"middle\">NFE</text>\n";
  std::vector<std::string> labels;
  size_t line = 0;
  for (const auto& [label, by_nfe] : data) {
    labels.push_back(label);
    std::string points;
    for (const auto& [nfe, tasks] : by_nfe) {
      // Per seed, the mean over tasks; then the mean over seeds.
      std::map<int, std::vector<double>> per_seed;
      for (const auto& [task, seeds] : tasks) {
        for (const auto& [seed, t] : seeds) per_seed[seed].push_back(100.0 * t.second / t.first);
      }
      std::vector<double> seed_means;
      for (const auto& [seed, rates] : per_seed) seed_means.push_back(Mean(rates));
      const double mean = Mean(seed_means), sd = Std(seed_means);
      const double y = f.Y(mean);
      // Each method a little to the side of the others, so error bars at one NFE do not overlap.
      const double x = X(nfe) + 4.0 * (static_cast<double>(line) - 0.5 * static_cast<double>(data.size() - 1));
      if (!points.empty()) points += ' ';
      points += F(x);
      points += ',';
      points += F(y);
      if (sd > 0) {  // +- the population standard deviation over seed indexes, as the tables' cells
        const double lo = f.Y(std::max(0.0, mean - sd)), hi = f.Y(std::min(100.0, mean + sd));
        o << "<path class=\"error-bar\" d=\"M" << F(x) << ' ' << F(lo) << " V" << F(hi) << " M" << F(x - 3) << ' '
          << F(lo) << " H" << F(x + 3) << " M" << F(x - 3) << ' ' << F(hi) << " H" << F(x + 3) << "\" stroke=\""
          << kColors[line % 10] << "\"/>\n";
      }
      o << "<circle cx=\"" << F(x) << "\" cy=\"" << F(y) << "\" r=\"3\" fill=\"" << kColors[line % 10] << "\"/>\n";
    }
    o << "<polyline points=\"" << points << "\" fill=\"none\" stroke=\"" << kColors[line % 10] << "\"/>\n";
    ++line;
  }
  Legend(o, f, labels);
  o << "</svg>\n";
  return o.str();
}

std::vector<std::string> WritePlots(const std::vector<benchmark::EpisodeRecord>& records, const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> written;
  auto write = [&](const std::string& name, const std::string& svg) {
    const std::string path = dir + "/" + name;
    WriteFileAtomically(path, svg);
    written.push_back(path);
  };
  TableOptions o;
  o.layout = Layout::kTasks;
  for (const Table& t : BuildTables(records, o)) {
    // Title: "Protocol NAME[, setting S]: ..." -> file name from the protocol and setting.
    std::string name = t.title.substr(9, t.title.find(':') - 9);
    for (char& c : name) {
      if (c == ',' || c == ' ') c = '_';
    }
    std::string clean;
    for (char c : name) {
      if (!(c == '_' && !clean.empty() && clean.back() == '_')) clean += c;
    }
    write("success_" + clean + ".svg", BarChartSvg(t));
  }
  const std::string nfe = NfeChartSvg(records);
  if (!nfe.empty()) write("success_vs_nfe.svg", nfe);
  return written;
}

}  // namespace mjbench::results
