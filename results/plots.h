// SVG plots written by hand from episode records: grouped bars of the success rate per task and
// method (one plot per protocol), and success against the number of function evaluations when
// records carry an `nfe` policy option (the paper's Fig. 6). Deterministic, like the tables.
#pragma once

#include <string>
#include <vector>

#include "benchmark/record.h"
#include "results/tables.h"

namespace mjbench::results {

// Grouped bars: one group per column of the table (Avg. columns excluded), one bar per row.
std::string BarChartSvg(const Table& table);
// Success (%) averaged over every task against nfe, one line per method, with error bars of +- the
// population standard deviation over seed indexes where they differ; "" without nfe records.
std::string NfeChartSvg(const std::vector<benchmark::EpisodeRecord>& records);
// Writes DIR/success_<protocol>.svg per protocol and DIR/success_vs_nfe.svg when there is nfe
// data; returns the files written.
std::vector<std::string> WritePlots(const std::vector<benchmark::EpisodeRecord>& records, const std::string& dir);

}  // namespace mjbench::results
