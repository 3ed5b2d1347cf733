// mjbench report end to end: an oracle and a random sweep of few_shot_10 (one shard: 4 tasks, one
// episode each) with videos, the report of both, every file it links on disk, then the pages
// opened in headless Chromium (Debian's chromium): no console error, every image decoded, every
// video played far enough to know its size and duration, the failures-only filter working. A
// screenshot of the report stays in the build tree (MJBENCH_TEST_ARTEFACTS). The browser check is
// first shown to catch a broken image, a missing video and a script error.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/cli_run.h"

#include "benchmark/record.h"
#include "benchmark/video.h"
#include "results/report.h"

namespace mjbench::results {
namespace {

namespace fs = std::filesystem;

using mjbench::testing::Mjbench;
using mjbench::testing::Output;
using mjbench::testing::Shell;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool HaveChromium() { return Shell("command -v chromium").status == 0; }

// A fresh folder under the test's temporary folder.
fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mjbench_report_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// "%2C" -> ","
std::string UrlDecode(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size()) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

// Every src="..." and href="..." of a page.
std::vector<std::string> Links(const std::string& html) {
  std::vector<std::string> out;
  static const std::regex link(R"re((?:src|href)="([^"]*)")re");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), link); it != std::sregex_iterator(); ++it) {
    out.push_back((*it)[1]);
  }
  return out;
}

// What headless Chromium saw of a page, through a harness page that loads it in an iframe (file
// pages may read each other with --allow-file-access-from-files).
struct BrowserCheck {
  bool done = false;
  std::vector<std::string> broken_images;     // src of every image that did not decode
  std::map<std::string, std::string> videos;  // href -> "ok WxH DURATION" or "error CODE"
  std::string filter;                         // "ok" when failures-only hides the successes
  std::vector<std::string> console;           // console messages (script errors among them)
  std::string log;                            // the browser's stderr, for failure messages
};

const char kHarness[] = R"(<!DOCTYPE html><html><body><pre id="result">pending</pre>
<iframe id="page" width="1200" height="800"></iframe>
<script>
const lines = [];
const frame = document.getElementById('page');
frame.addEventListener('load', async () => {
  const doc = frame.contentDocument;
  if (!doc) { document.getElementById('result').textContent = 'NO_ACCESS'; return; }
  for (const img of doc.images) {
    if (!img.complete || img.naturalWidth === 0) lines.push('BROKEN_IMAGE ' + img.getAttribute('src'));
  }
  const hrefs = new Set();
  for (const a of doc.querySelectorAll('a[href$=".mp4"], a[href$=".webm"]')) hrefs.add(a.getAttribute('href'));
  for (const href of hrefs) {
    const probe = document.createElement('video');
    probe.muted = true;
    probe.preload = 'auto';
    const result = await new Promise(done => {
      probe.onloadeddata = () => done('ok ' + probe.videoWidth + 'x' + probe.videoHeight + ' ' + probe.duration);
      probe.onerror = () => done('error ' + (probe.error ? probe.error.code : '?'));
      probe.src = new URL(href, frame.contentWindow.location.href).href;
    });
    lines.push('VIDEO ' + href + ' ' + result);
  }
  const box = doc.getElementById('failures-only');
  const solved = doc.querySelector('figure.ep.success');
  if (box && solved) {
    box.click();
    const hidden = frame.contentWindow.getComputedStyle(solved).visibility === 'hidden';
    box.click();
    const shown = frame.contentWindow.getComputedStyle(solved).visibility === 'visible';
    lines.push('FILTER ' + (hidden && shown ? 'ok' : 'broken'));
  }
  document.getElementById('result').textContent = 'DONE\n' + lines.join('\n');
});
frame.src = PAGE_URL;
</script></body></html>
)";

BrowserCheck CheckInChromium(const fs::path& page, const fs::path& work) {
  fs::create_directories(work);
  std::string harness = kHarness;
  const std::string url = "file://" + fs::absolute(page).lexically_normal().string();
  harness.replace(harness.find("PAGE_URL"), 8, "'" + url + "'");
  const fs::path harness_file = work / "harness.html";
  std::ofstream(harness_file) << harness;
  const fs::path log = work / "chromium.log";
  const Output dom = Shell(
      "timeout 120 chromium --headless --no-sandbox --disable-gpu --user-data-dir=" + (work / "profile").string() +
      " --allow-file-access-from-files --enable-logging=stderr --v=0 --virtual-time-budget=60000 --dump-dom "
      "file://" +
      fs::absolute(harness_file).string() + " 2>" + log.string());
  BrowserCheck check;
  check.log = Slurp(log);
  std::istringstream log_lines(check.log);
  for (std::string line; std::getline(log_lines, line);) {
    if (line.find(":CONSOLE") != std::string::npos) check.console.push_back(line);
  }
  const size_t start = dom.text.find("<pre id=\"result\">"), end = dom.text.find("</pre>");
  if (start == std::string::npos || end == std::string::npos) return check;
  std::istringstream result(dom.text.substr(start + 17, end - start - 17));
  for (std::string line; std::getline(result, line);) {
    line = std::regex_replace(line, std::regex("&amp;"), "&");
    if (line == "DONE") check.done = true;
    if (line.rfind("BROKEN_IMAGE ", 0) == 0) check.broken_images.push_back(line.substr(13));
    if (line.rfind("VIDEO ", 0) == 0) {
      const size_t space = line.find(' ', 6);
      check.videos[line.substr(6, space - 6)] = line.substr(space + 1);
    }
    if (line.rfind("FILTER ", 0) == 0) check.filter = line.substr(7);
  }
  return check;
}

// The checker itself: a page with a missing image, a missing video and a script error must show
// all three, or a clean report proves nothing.
TEST(ReportTest, BrowserCheckCatchesBrokenImagesMissingVideosAndScriptErrors) {
  if (!HaveChromium()) GTEST_SKIP() << "chromium is not installed (Debian: apt-get install chromium)";
  const fs::path dir = FreshDir("broken");
  std::ofstream(dir / "page.html") << "<!DOCTYPE html><html><body><img src=\"missing.png\">"
                                      "<a href=\"missing.mp4\">video</a><script>notDefined();</script></body></html>\n";
  const BrowserCheck c = CheckInChromium(dir / "page.html", dir / "browser");
  ASSERT_TRUE(c.done) << c.log;
  EXPECT_EQ(c.broken_images, std::vector<std::string>{"missing.png"});
  ASSERT_EQ(c.videos.count("missing.mp4"), 1u);
  EXPECT_EQ(c.videos.at("missing.mp4").rfind("error", 0), 0u) << c.videos.at("missing.mp4");
  ASSERT_EQ(c.console.size(), 1u) << c.log;
  EXPECT_NE(c.console[0].find("notDefined is not defined"), std::string::npos) << c.console[0];
  fs::remove_all(dir);
}

TEST(ReportTest, SweepReportLoadsInChromiumWithEveryLinkedFile) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path root = FreshDir("sweeps");
  // Shard 0 of 5 of few_shot_10 with 2 episodes per task: close_jar, sweep_to_dustpan_of_size,
  // slide_block_to_color_target and reach_and_drag, one episode each. The oracle records every
  // episode with two cameras, random only its failures.
  const std::string sweep = "sweep --protocol few_shot_10 --seeds 1 --episodes 2 --shard 0/5 --workers 2 ";
  Output o = Mjbench(sweep + "--policy oracle --video --video-cameras front,wrist --out " + (root / "oracle").string());
  ASSERT_EQ(o.status, 0) << o.text;
  o = Mjbench(sweep + "--policy random --video failures --out " + (root / "random").string());
  ASSERT_EQ(o.status, 0) << o.text;
  // Each sweep says which machine ran it, for its page.
  EXPECT_TRUE(fs::exists(root / "oracle" / "machine.json"));
  EXPECT_TRUE(fs::exists(root / "random" / "machine.json"));

  const fs::path report = root / "report";
  o = Mjbench("report " + (root / "oracle").string() + " " + (root / "random").string() + " --out " + report.string());
  ASSERT_EQ(o.status, 0) << o.text;
  EXPECT_EQ(o.text.find("warning"), std::string::npos) << o.text;

  // Every record's episode is on its sweep's page, with its outcome, thumbnail and video.
  std::map<std::string, benchmark::RecordSet> sets = {{"oracle", benchmark::ReadRecords({(root / "oracle").string()})},
                                                      {"random", benchmark::ReadRecords({(root / "random").string()})}};
  ASSERT_EQ(sets["oracle"].records.size(), 4u);
  ASSERT_EQ(sets["random"].records.size(), 4u);
  int random_videos = 0;
  for (const auto& [name, set] : sets) {
    const std::string html = Slurp(report / name / "index.html");
    ASSERT_FALSE(html.empty()) << name;
    const std::vector<std::string> links = Links(html);
    const std::set<std::string> linked(links.begin(), links.end());
    for (const benchmark::EpisodeRecord& r : set.records) {
      SCOPED_TRACE(name + " " + r.task);
      EXPECT_TRUE(linked.count(benchmark::ThumbnailPath(r)));
      if (name == "oracle") {
        EXPECT_TRUE(r.success) << r.failure_detail;
        EXPECT_TRUE(r.video.ends_with("_success.mp4")) << r.video;
      } else if (r.success) {
        EXPECT_EQ(r.video, "");  // --video failures: no video of a success
      } else {
        EXPECT_TRUE(r.video.ends_with("_fail.mp4")) << r.video;
        EXPECT_NE(html.find(benchmark::FailureName(r.failure)), std::string::npos);
        ++random_videos;
      }
      if (!r.video.empty()) {
        EXPECT_TRUE(linked.count(r.video));
      }
    }
  }
  // Every page links only files that are in the report folder (relative paths, no network).
  for (const fs::path& page :
       {report / "index.html", report / "oracle" / "index.html", report / "random" / "index.html"}) {
    SCOPED_TRACE(page.string());
    const std::string html = Slurp(page);
    EXPECT_NE(html.find("(reported)"), std::string::npos);  // the paper's rows of few_shot_10
    int images = 0;
    for (const std::string& link : Links(html)) {
      if (link.rfind('#', 0) == 0) continue;
      EXPECT_EQ(link.find("//"), std::string::npos) << link;
      const fs::path target = page.parent_path() / UrlDecode(link);
      EXPECT_TRUE(fs::is_regular_file(target)) << link;
      EXPECT_TRUE(fs::canonical(target).string().rfind(fs::canonical(report).string(), 0) == 0) << link;
      images += link.ends_with(".png") || link.ends_with(".svg") ? 1 : 0;
    }
    EXPECT_GE(images, 5) << "thumbnails and plots";
  }
  EXPECT_NE(Slurp(report / "oracle" / "index.html").find("Sweep oracle ran on"), std::string::npos);
  EXPECT_NE(Slurp(report / "random" / "index.html").find("Sweep random ran on"), std::string::npos);
  // A folder without machine.json (records copied from elsewhere) says whose machine it shows.
  fs::remove(root / "random" / "machine.json");
  o = Mjbench("report " + (root / "random").string() + " --out " + (root / "report_copied").string());
  ASSERT_EQ(o.status, 0) << o.text;
  EXPECT_NE(Slurp(root / "report_copied" / "random" / "index.html").find("This report was built on"),
            std::string::npos);

  if (!HaveChromium())
    GTEST_SKIP() << "chromium is not installed (Debian: apt-get install chromium): files checked, "
                    "pages not opened";
  for (const std::string page : {"index.html", "oracle/index.html", "random/index.html"}) {
    SCOPED_TRACE(page);
    const BrowserCheck c = CheckInChromium(report / page, root / ("browser_" + std::to_string(page.size())));
    ASSERT_TRUE(c.done) << c.log;
    EXPECT_TRUE(c.broken_images.empty()) << c.broken_images.size() << " broken, first " << c.broken_images[0];
    EXPECT_TRUE(c.console.empty()) << c.console[0];
    // The filter is checked where there is a solved episode to hide (random may solve none).
    const bool solved = Slurp(report / page).find("<figure class=\"ep success\"") != std::string::npos;
    EXPECT_EQ(c.filter, solved ? "ok" : "");
    const size_t expected = page == "index.html" ? 4 + random_videos : page == "oracle/index.html" ? 4 : random_videos;
    EXPECT_EQ(c.videos.size(), expected);
    for (const auto& [href, result] : c.videos) {
      // 128-pixel renders scaled to 256, over a caption strip: front and wrist for the oracle.
      const std::string size =
          href.find("oracle/") != std::string::npos || page == "oracle/index.html" ? "512x322" : "256x322";
      EXPECT_EQ(result.rfind("ok " + size + " ", 0), 0u) << href << ": " << result;
    }
  }
  // The screenshot: a test artefact, kept in the build tree.
  fs::create_directories(MJBENCH_TEST_ARTEFACTS);
  const fs::path shot = fs::path(MJBENCH_TEST_ARTEFACTS) / "report_index.png";
  fs::remove(shot);
  o = Shell("timeout 120 chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --user-data-dir=" +
            (root / "profile_shot").string() + " --window-size=1400,1800 --screenshot=" + shot.string() + " file://" +
            fs::absolute(report / "index.html").string() + " 2>&1");
  ASSERT_TRUE(fs::is_regular_file(shot)) << o.text;
  EXPECT_GT(fs::file_size(shot), 20000u);
  std::printf("report screenshot: %s (%.0f s for the sweeps, the report and the browser)\n", shot.c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  fs::remove_all(root);
}

TEST(ReportTest, BadInputGetsAOneLineErrorNamingIt) {
  const fs::path dir = FreshDir("bad");
  fs::create_directories(dir / "empty");
  Output o = Mjbench("report " + (dir / "empty").string() + " --out " + (dir / "report").string());
  EXPECT_EQ(o.status, 1);
  EXPECT_EQ(o.text, "mjbench: sweep folder " + (dir / "empty").string() +
                        " holds no records-*.jsonl; expected the --out folder of mjbench sweep or eval\n");
  o = Mjbench("report " + (dir / "none").string() + " --out " + (dir / "report").string());
  EXPECT_EQ(o.status, 1);
  EXPECT_EQ(o.text, "mjbench: sweep folder " + (dir / "none").string() + " does not exist or is not a folder\n");
  // A folder of records, and a report written into it.
  benchmark::EpisodeRecord r;
  r.method = r.policy = "oracle";
  r.protocol = "few_shot_10";
  r.task = "close_jar";
  r.success = true;
  fs::create_directories(dir / "sweep");
  std::ofstream(dir / "sweep" / "records-0of1.jsonl") << benchmark::SerializeRecord(r);
  o = Mjbench("report " + (dir / "sweep").string() + " --out " + (dir / "sweep").string());
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.text.find("is the sweep folder"), std::string::npos) << o.text;
  o = Mjbench("report " + (dir / "sweep").string() + " --out " + (dir / "report").string());
  EXPECT_EQ(o.status, 0) << o.text;
  EXPECT_TRUE(fs::is_regular_file(dir / "report" / "sweep" / "index.html"));
  // A corrupt line is reported and skipped; a folder with nothing readable is refused.
  std::ofstream(dir / "sweep" / "records-0of1.jsonl") << "{not json\n";
  o = Mjbench("report " + (dir / "sweep").string() + " --out " + (dir / "report").string());
  EXPECT_EQ(o.status, 1);
  EXPECT_NE(o.text.find("holds no readable record"), std::string::npos) << o.text;
  // --video takes 'all' or 'failures'.
  o = Mjbench("eval --task reach_target --policy oracle --episodes 1 --video failed --out " + (dir / "eval").string());
  EXPECT_EQ(o.status, 1);
  EXPECT_EQ(o.text, "mjbench: --video 'failed': expected 'all' (every episode, the default) or 'failures'\n");
  EXPECT_FALSE(fs::exists(dir / "eval" / "records-0of1.jsonl"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mjbench::results
