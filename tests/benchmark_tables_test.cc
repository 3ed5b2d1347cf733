// Tables and plots from records alone: cell statistics, averages and ranks, the paper's reported
// rows, the COLOSSEUM and ablation layouts, and byte-identical output whatever the record order.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "results/output_file.h"
#include "results/plots.h"
#include "results/tables.h"

namespace mjbench::results {
namespace {

using benchmark::EpisodeRecord;

EpisodeRecord Rec(const std::string& method, const std::string& protocol, const std::string& task, int seed,
                  int episode, bool success, const std::string& setting = "") {
  EpisodeRecord r;
  r.method = method;
  r.policy = method;
  r.protocol = protocol;
  r.task = task;
  r.seed_index = seed;
  r.episode = episode;
  r.success = success;
  r.setting = setting;
  r.timings.policy_ms_mean = method == "A" ? 2.0 : 4.0;
  return r;
}

// A: close_jar 100/50/0 over three seeds, open_drawer 100 always. B: close_jar 50, open_drawer 0.
std::vector<EpisodeRecord> FewShot() {
  std::vector<EpisodeRecord> v;
  for (int s = 0; s < 3; ++s) {
    for (int k = 0; k < 2; ++k) {
      v.push_back(Rec("A", "few_shot_10", "close_jar", s, k, k < 2 - s));
      v.push_back(Rec("A", "few_shot_10", "open_drawer", s, k, true));
      v.push_back(Rec("B", "few_shot_10", "close_jar", s, k, k == 0));
      v.push_back(Rec("B", "few_shot_10", "open_drawer", s, k, false));
    }
  }
  return v;
}

bool Contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(TablesTest, CellsAreMeanAndStdOverSeeds) {
  const std::string md = RenderTables(FewShot(), {});
  // close_jar: A = (100 + 50 + 0) / 3 = 50.0, population std 40.8; open_drawer 100; average over tasks
  // per seed (100, 75, 50) -> 75.0 +- 20.4; ranks: tied on close_jar (1.5 each), A first on open_drawer.
  EXPECT_TRUE(Contains(md, "| Method | close_jar | open_drawer | Avg. Success | Avg. Rank |")) << md;
  EXPECT_TRUE(Contains(md, "| A | 50.0 ± 40.8 | 100.0 ± 0.0 | 75.0 ± 20.4 | 1.25 |")) << md;
  EXPECT_TRUE(Contains(md, "| B | 50.0 ± 0.0 | 0.0 ± 0.0 | 25.0 ± 0.0 | 1.75 |")) << md;
  EXPECT_TRUE(Contains(md, "over 2 test episodes per cell")) << md;
}

TEST(TablesTest, OutputDoesNotDependOnRecordOrder) {
  std::vector<EpisodeRecord> records = FewShot();
  TableOptions o;
  for (Format f : {Format::kMarkdown, Format::kLatex, Format::kCsv, Format::kHtml}) {
    o.format = f;
    const std::string first = RenderTables(records, o);
    std::mt19937 rng(7);
    std::shuffle(records.begin(), records.end(), rng);
    EXPECT_EQ(RenderTables(records, o), first);
  }
  o.format = Format::kLatex;
  EXPECT_TRUE(Contains(RenderTables(records, o), "close\\_jar")) << RenderTables(records, o);
  EXPECT_TRUE(Contains(RenderTables(records, o), "$\\pm$"));
}

TEST(TablesTest, ReferenceRowsComeFromThePaper) {
  TableOptions o;
  o.reference = true;
  const std::string md = RenderTables(FewShot(), o);
  // Table III: Flow2Act close_jar 88.0 +- 0.0, open_drawer 93.3 +- 1.7, average 85.0.
  EXPECT_TRUE(Contains(md, "| Flow2Act (reported) | 88.0 ± 0.0 | 93.3 ± 1.7 |")) << md;
  EXPECT_TRUE(Contains(md, "| sweep_to_dustpan_of_size |")) << md;
  EXPECT_TRUE(Contains(md, "| 85.0 |")) << md;
  EXPECT_TRUE(Contains(md, "(reported): the paper's numbers")) << md;
}

TEST(TablesTest, ColosseumLayoutShowsSettingsAndTheDrop) {
  std::vector<EpisodeRecord> v;
  for (int k = 0; k < 4; ++k) {
    v.push_back(Rec("A", "colosseum_20", "open_drawer", 0, k, true, "no_perturbation"));
    v.push_back(Rec("A", "colosseum_20", "open_drawer", 0, k, k < 1, "mo_color"));
    v.push_back(Rec("A", "colosseum_20", "open_drawer", 0, k, k < 3, "all_perturbations"));
  }
  TableOptions o;
  o.layout = Layout::kColosseum;
  const std::string md = RenderTables(v, o);
  EXPECT_TRUE(Contains(md, "| Method | no_perturbation | all_perturbations | mo_color | Avg. Success | Avg. Rank |"))
      << md;
  EXPECT_TRUE(Contains(md, "| A | 100.0 | 75.0 | 25.0 | 50.0 | 1.00 |")) << md;
  EXPECT_TRUE(Contains(md, "| A | -25.0 | -75.0 | -50.0 |")) << md;
  o.reference = true;
  EXPECT_TRUE(Contains(RenderTables(v, o), "| RVT-2 (reported) | - | 15.6 ± 0.8 |")) << RenderTables(v, o);
}

TEST(TablesTest, AblationLayoutHasInferenceTime) {
  TableOptions o;
  o.layout = Layout::kAblation;
  const std::string md = RenderTables(FewShot(), o);
  EXPECT_TRUE(Contains(md, "| Method | few_shot_10 | Inference (ms) |")) << md;
  EXPECT_TRUE(Contains(md, "| A | 75.0 ± 20.4 | 2.0 |")) << md;
  o.reference = true;
  EXPECT_TRUE(Contains(RenderTables(FewShot(), o), "| w/o MeanFlow (reported) | 85.8 | 53.7 | 83.2 | 16.6 | 865.7 |"))
      << RenderTables(FewShot(), o);
}

TEST(TablesTest, OptionsMakeSeparateRows) {
  std::vector<EpisodeRecord> v = FewShot();
  for (EpisodeRecord& r : v) {
    if (r.method == "B") {
      r.method = "A";
      r.policy_options = {{"nfe", "4"}};
    }
  }
  const std::string md = RenderTables(v, {});
  EXPECT_TRUE(Contains(md, "| A [nfe=4] |")) << md;
  const std::string svg = NfeChartSvg(v);
  EXPECT_TRUE(Contains(svg, "<polyline")) << svg;
  EXPECT_TRUE(NfeChartSvg(FewShot()).empty());
  // The plotted method succeeds equally under its three seed indexes: no spread, no error bars.
  // When seed index 1 fails where the others succeed, each point gets one (+- the population std).
  EXPECT_FALSE(Contains(svg, "error-bar")) << svg;
  std::vector<EpisodeRecord> spread = v;
  for (EpisodeRecord& r : spread) {
    if (r.seed_index == 1 && !r.policy_options.empty()) r.success = false;
  }
  const std::string with_bars = NfeChartSvg(spread);
  EXPECT_TRUE(Contains(with_bars, "<path class=\"error-bar\"")) << with_bars;
  const std::vector<Table> tables = BuildTables(v, {});
  ASSERT_EQ(tables.size(), 1u);
  const std::string bars = BarChartSvg(tables[0]);
  EXPECT_TRUE(Contains(bars, "<svg")) << bars;
  EXPECT_TRUE(Contains(bars, "close_jar")) << bars;
  EXPECT_EQ(bars, BarChartSvg(BuildTables(v, {})[0]));
}

TEST(TablesTest, BadFormatOrLayoutIsNamed) {
  EXPECT_THROW(ParseFormat("pdf"), std::invalid_argument);
  EXPECT_THROW(ParseLayout("figure"), std::invalid_argument);
  EXPECT_EQ(ParseFormat("md"), Format::kMarkdown);
  EXPECT_TRUE(Contains(RenderTables({}, {}), "No records"));
}

// Every write, sync and close of an output is checked: a full device is an error naming the path,
// a regular file is replaced whole (no temporary file left), and a device is never renamed over.
TEST(OutputFileTest, WriteErrorsNameThePathAndFilesAreReplacedWhole) {
  const std::string path = ::testing::TempDir() + "/mjbench_output_" + std::to_string(::getpid()) + ".txt";
  WriteFileAtomically(path, "first\n");
  WriteFileAtomically(path, "second\n");
  std::ifstream in(path);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()), "second\n");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  std::filesystem::remove(path);

  for (const bool atomically : {true, false}) {
    try {
      atomically ? WriteFileAtomically("/dev/full", "table\n") : WriteFile("/dev/full", "table\n");
      ADD_FAILURE() << "wrote to /dev/full";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "cannot write /dev/full: No space left on device");
    }
  }
  EXPECT_TRUE(std::filesystem::is_character_file("/dev/full"));
  OutputFile append("/dev/full", OutputFile::Mode::kAppend);
  EXPECT_THROW(append.Write("row\n"), std::runtime_error);
  try {
    WriteFileAtomically("/nonexistent-folder/table.md", "x");
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder/table.md.tmp: No such file or directory"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace mjbench::results
