// What gets into a sweep and what a resume keeps: checkpoints hashed by content, a resume refused
// when the recorded episodes were evaluated differently (checkpoint, cameras, image size, episode
// length), records and protocols read strictly (a key twice, a last line without its newline,
// scene bounds, variation indices), CLI numbers checked, and tables that say when a sweep is
// incomplete.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/cli_run.h"

#include "benchmark/checkpoint_hash.h"
#include "benchmark/protocol.h"
#include "benchmark/record.h"
#include "benchmark/sweep.h"
#include "results/tables.h"

namespace mjbench::benchmark {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mjbench_inputs_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

using mjbench::testing::Mjbench;
using mjbench::testing::Output;

// --- checkpoint hashes ---------------------------------------------------------------------

uint32_t Crc32(const std::string& data) {
  uint32_t crc = 0xffffffffu;
  for (unsigned char c : data) {
    crc ^= c;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

void Put16(std::string& out, uint32_t v) {
  out += static_cast<char>(v & 0xff);
  out += static_cast<char>((v >> 8) & 0xff);
}
void Put32(std::string& out, uint32_t v) {
  Put16(out, v & 0xffff);
  Put16(out, v >> 16);
}

// A stored (uncompressed) zip archive of `entries` in the order given, as libtorch writes one.
std::string Zip(const std::vector<std::pair<std::string, std::string>>& entries) {
  std::string out, directory;
  for (const auto& [name, data] : entries) {
    const uint32_t offset = static_cast<uint32_t>(out.size()), crc = Crc32(data);
    const uint32_t size = static_cast<uint32_t>(data.size());
    out += "PK\x03\x04";
    Put16(out, 20), Put16(out, 0), Put16(out, 0), Put16(out, 0), Put16(out, 0);
    Put32(out, crc), Put32(out, size), Put32(out, size);
    Put16(out, static_cast<uint32_t>(name.size())), Put16(out, 0);
    out += name + data;
    directory += "PK\x01\x02";
    Put16(directory, 20), Put16(directory, 20), Put16(directory, 0), Put16(directory, 0), Put16(directory, 0),
        Put16(directory, 0);
    Put32(directory, crc), Put32(directory, size), Put32(directory, size);
    Put16(directory, static_cast<uint32_t>(name.size())), Put16(directory, 0), Put16(directory, 0);
    Put16(directory, 0), Put16(directory, 0), Put32(directory, 0), Put32(directory, offset);
    directory += name;
  }
  const uint32_t directory_offset = static_cast<uint32_t>(out.size());
  out += directory;
  out += "PK\x05\x06";
  Put16(out, 0), Put16(out, 0);
  Put16(out, static_cast<uint32_t>(entries.size())), Put16(out, static_cast<uint32_t>(entries.size()));
  Put32(out, static_cast<uint32_t>(directory.size())), Put32(out, directory_offset), Put16(out, 0);
  return out;
}

void WriteBytes(const fs::path& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

TEST(CheckpointHashTest, ArchivesHashByEntriesNotByOrderOrFolderName) {
  const fs::path dir = FreshDir("hash");
  WriteBytes(dir / "a.pt", Zip({{"a/data.pkl", "weights"}, {"a/data/0", "tensor zero"}, {"a/version", "3\n"}}));
  // The same entries in another order, in the folder libtorch names after another file name.
  WriteBytes(dir / "b.pt", Zip({{"b/version", "3\n"}, {"b/data/0", "tensor zero"}, {"b/data.pkl", "weights"}}));
  WriteBytes(dir / "c.pt", Zip({{"a/data.pkl", "weights"}, {"a/data/0", "tensor one!"}, {"a/version", "3\n"}}));
  WriteBytes(dir / "plain.bin", "not an archive");
  const std::string a = CheckpointHash((dir / "a.pt").string());
  EXPECT_EQ(a.rfind("zip-", 0), 0u) << a;
  EXPECT_EQ(a.size(), 4u + 16u);
  EXPECT_EQ(CheckpointHash((dir / "b.pt").string()), a);
  EXPECT_NE(CheckpointHash((dir / "c.pt").string()), a);
  EXPECT_NE(FileHash((dir / "b.pt").string()), FileHash((dir / "a.pt").string()));
  // Anything else is hashed over its bytes, as every hash was before.
  EXPECT_EQ(CheckpointHash((dir / "plain.bin").string()), FileHash((dir / "plain.bin").string()));
  // A record written before archives were hashed by entry holds the byte hash: it still matches.
  const std::string path = (dir / "a.pt").string();
  int byte_hashes = 0;  // the file is read only for a record that holds a byte hash
  auto file_hash = [&] {
    ++byte_hashes;
    return FileHash(path);
  };
  EXPECT_TRUE(RecordedHashMatches(FileHash(path), a, file_hash));
  EXPECT_EQ(byte_hashes, 1);
  EXPECT_TRUE(RecordedHashMatches(a, a, file_hash));
  EXPECT_FALSE(RecordedHashMatches(CheckpointHash((dir / "c.pt").string()), a, file_hash));
  EXPECT_EQ(byte_hashes, 1);
  EXPECT_FALSE(RecordedHashMatches(FileHash((dir / "b.pt").string()), a, file_hash));
  // A truncated archive is not walked past its end: its bytes are hashed.
  const std::string bytes = Zip({{"a/data.pkl", "weights"}});
  WriteBytes(dir / "cut.pt", bytes.substr(0, bytes.size() - 5));
  EXPECT_EQ(CheckpointHash((dir / "cut.pt").string()), FileHash((dir / "cut.pt").string()));
  EXPECT_THROW(CheckpointHash((dir / "none.pt").string()), std::runtime_error);
  fs::remove_all(dir);
}

// --- what a resume compares ----------------------------------------------------------------

EpisodeRecord Planned() {
  EpisodeRecord r;
  r.method = r.policy = "flow2act";
  r.protocol = "few_shot_10";
  r.task = "turn_tap";
  r.checkpoint = "runs/a/checkpoint.pt";
  r.checkpoint_hash = "zip-00000000000000aa";
  r.cameras = {"front"};
  r.image_size = 128;
  r.episode_length = 25;
  return r;
}

TEST(ResumeTest, DifferencesNameEachFieldWithBothValues) {
  const EpisodeRecord recorded = Planned();
  EXPECT_TRUE(ResultConditionDifferences(recorded, Planned()).empty());
  EpisodeRecord now = Planned();
  now.checkpoint = "runs/b/checkpoint.pt";
  now.checkpoint_hash = "zip-00000000000000bb";
  now.cameras = {"front", "wrist"};
  now.image_size = 64;
  now.episode_length = 10;
  now.perturbations = {"MO_Color"};
  const std::vector<std::string> d = ResultConditionDifferences(recorded, now);
  ASSERT_EQ(d.size(), 5u);
  EXPECT_EQ(d[0],
            "checkpoint: recorded 'zip-00000000000000aa (runs/a/checkpoint.pt)', this run 'zip-00000000000000bb "
            "(runs/b/checkpoint.pt)'");
  EXPECT_EQ(d[1], "cameras: recorded 'front', this run 'front,wrist'");
  EXPECT_EQ(d[2], "image_size: recorded '128', this run '64'");
  EXPECT_EQ(d[3], "episode_length: recorded '25', this run '10'");
  EXPECT_EQ(d[4], "perturbations: recorded '', this run 'MO_Color'");
  // The same weights under another path are the same policy.
  now = Planned();
  now.checkpoint = "copy.pt";
  EXPECT_TRUE(ResultConditionDifferences(recorded, now).empty());
  // A record from before cameras and image size were recorded is not compared on them.
  EpisodeRecord old = Planned();
  old.cameras.clear();
  old.image_size = 0;
  now = Planned();
  now.image_size = 64;
  EXPECT_TRUE(ResultConditionDifferences(old, now).empty());
  const EpisodeRecord back = RecordFromJson(ToJson(recorded));
  EXPECT_EQ(back.cameras, recorded.cameras);
  EXPECT_EQ(back.image_size, 128);
}

// Through the CLI: eval into a folder recorded by another evaluation is refused, naming what
// differs; the same weights under another name, or another --method, run.
TEST(ResumeTest, EvalRefusesAFolderRecordedDifferently) {
  const fs::path dir = FreshDir("resume");
  WriteBytes(dir / "a.pt", Zip({{"a/data.pkl", "weights a"}}));
  WriteBytes(dir / "b.pt", Zip({{"b/data.pkl", "weights b"}}));
  WriteBytes(dir / "a_copy.pt", Zip({{"a_copy/data.pkl", "weights a"}}));
  const std::string out = (dir / "out").string();
  auto eval = [&](const std::string& extra) {
    const std::string length = extra.find("--episode-length") == std::string::npos ? "--episode-length 3 " : "";
    return Mjbench("eval --task reach_target --policy oracle --episodes 2 --cameras front " + length + extra +
                   " --out " + out);
  };
  const Output first = eval("--size 32 --checkpoint " + (dir / "a.pt").string());
  ASSERT_EQ(first.status, 0) << first.text;
  const Output other = eval("--size 32 --checkpoint " + (dir / "b.pt").string());
  EXPECT_NE(other.status, 0);
  EXPECT_NE(other.text.find("2 episode(s) recorded in " + out + " were evaluated differently"), std::string::npos)
      << other.text;
  EXPECT_NE(other.text.find("checkpoint: recorded 'zip-"), std::string::npos) << other.text;
  EXPECT_NE(other.text.find("b.pt)'"), std::string::npos) << other.text;
  EXPECT_NE(other.text.find("--method NAME"), std::string::npos) << other.text;
  EXPECT_EQ(other.text.find('\n'), other.text.size() - 1) << other.text;  // one line

  const Output smaller = eval("--size 48 --checkpoint " + (dir / "a.pt").string());
  EXPECT_NE(smaller.status, 0);
  EXPECT_NE(smaller.text.find("image_size: recorded '32', this run '48'"), std::string::npos) << smaller.text;
  const Output longer = eval("--size 32 --episode-length 4 --checkpoint " + (dir / "a.pt").string());
  EXPECT_NE(longer.status, 0);
  EXPECT_NE(longer.text.find("episode_length: recorded '3', this run '4'"), std::string::npos) << longer.text;

  const Output copy = eval("--size 32 --checkpoint " + (dir / "a_copy.pt").string());
  EXPECT_EQ(copy.status, 0) << copy.text;
  EXPECT_NE(copy.text.find("0 episodes run"), std::string::npos) << copy.text;
  EXPECT_NE(copy.text.find("2 already recorded"), std::string::npos) << copy.text;

  const Output own_row = eval("--size 32 --method oracle_b --checkpoint " + (dir / "b.pt").string());
  EXPECT_EQ(own_row.status, 0) << own_row.text;
  EXPECT_NE(own_row.text.find("2 episodes run"), std::string::npos) << own_row.text;
  const RecordSet set = ReadRecords({out});
  EXPECT_EQ(set.records.size(), 4u);
  EXPECT_TRUE(set.warnings.empty());
  for (const EpisodeRecord& r : set.records) {
    EXPECT_EQ(r.cameras, std::vector<std::string>{"front"});
    EXPECT_EQ(r.image_size, 32);
  }
  // Records from before archives were hashed by entry hold the file's byte hash: they still match.
  {
    const fs::path file = fs::path(out) / RecordsFileName(0, 1);
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    std::string records = text.str();
    const std::string hash = CheckpointHash((dir / "a.pt").string());
    for (size_t at = records.find(hash); at != std::string::npos; at = records.find(hash)) {
      records.replace(at, hash.size(), FileHash((dir / "a.pt").string()));
    }
    std::ofstream(file, std::ios::trunc) << records;
    const Output legacy = eval("--size 32 --checkpoint " + (dir / "a.pt").string());
    EXPECT_EQ(legacy.status, 0) << legacy.text;
    EXPECT_NE(legacy.text.find("2 already recorded"), std::string::npos) << legacy.text;
  }
  fs::remove_all(dir);
}

// --- records and protocols read strictly -----------------------------------------------------

TEST(StrictReadTest, RecordLineWithAKeyTwiceIsCorrupt) {
  std::string line = SerializeRecord(Planned());
  line.pop_back();
  EXPECT_NO_THROW(ParseRecordLine(line));
  const std::string twice = "{\"episode\": 7, " + line.substr(1);  // "episode" again later in the line
  try {
    ParseRecordLine(twice);
    ADD_FAILURE() << "read a record with 'episode' twice";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "duplicate key 'episode'");
  }
}

TEST(StrictReadTest, LastRecordLackingOnlyItsNewlineIsKept) {
  const fs::path dir = FreshDir("newline");
  const fs::path file = dir / RecordsFileName(0, 1);
  EpisodeRecord a = Planned(), b = Planned();
  b.episode = 1;
  std::string text = SerializeRecord(a) + SerializeRecord(b);
  text.pop_back();  // an editor that strips the final newline
  WriteBytes(file, text);
  RecordSet set = ReadRecords({dir.string()});
  EXPECT_EQ(set.records.size(), 2u);
  EXPECT_TRUE(set.warnings.empty()) << set.warnings[0];
  {
    RecordWriter w(file.string());  // completes the line instead of cutting it off
    EpisodeRecord c = Planned();
    c.episode = 2;
    w.Append(c);
  }
  set = ReadRecords({file.string()});
  EXPECT_EQ(set.records.size(), 3u);
  EXPECT_TRUE(set.warnings.empty());
  fs::remove_all(dir);
}

TEST(StrictReadTest, ProtocolKeysTwiceBoundsAndVariationIndicesAreChecked) {
  auto error_of = [](const std::string& text) {
    try {
      ParseProtocol(text, "p.json");
    } catch (const ProtocolError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string head = R"({"name": "p", "tasks": ["reach_target"], "episode_length": 3, )";
  EXPECT_EQ(error_of(head + R"("eval_episodes": 25})"), "");
  EXPECT_EQ(error_of(head + R"("eval_episodes": 25, "eval_episodes": 1})"),
            "protocol file p.json: duplicate key 'eval_episodes'");
  EXPECT_EQ(error_of(head + R"("eval_episodes": 2, "settings": [{"name": "a", "name": "b"}]})"),
            "protocol file p.json: duplicate key 'name'");
  // The same key in two objects is not a duplicate.
  EXPECT_EQ(error_of(head + R"("eval_episodes": 2, "settings": [{"name": "a"}, {"name": "b"}]})"), "");
  EXPECT_EQ(error_of(head + R"("eval_episodes": 2, "scene_bounds": [-0.3, -0.5, 0.6, 0.7, 0.5, 1.6]})"), "");
  EXPECT_EQ(error_of(head + R"("eval_episodes": 2, "scene_bounds": [0.7, -0.5, 0.6, -0.3, 0.5, 1.6]})"),
            "protocol file p.json: field 'scene_bounds': x min 0.7 is not below its max -0.3");
  EXPECT_NE(error_of(head + R"("eval_episodes": 2, "variations": 4294967296})").find("must be \"all\" or a variation"),
            std::string::npos);
  // An index past the task's variations is refused before the sweep starts, naming the range.
  Protocol p = ParseProtocol(head + R"("eval_episodes": 2, "variations": 25})", "p.json");
  SweepOptions o;
  o.protocol = p;
  o.runner.out_dir = FreshDir("variation").string();
  o.progress = false;
  try {
    RunSweep(o);
    ADD_FAILURE() << "swept variation 25 of reach_target";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("variation 25 of task reach_target is out of range; expected 0..19"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(fs::path(o.runner.out_dir) / RecordsFileName(0, 1)));
  fs::remove_all(o.runner.out_dir);
}

TEST(StrictReadTest, APlanTooLargeToHoldIsRefusedBeforeAllocating) {
  Protocol p =
      ParseProtocol(R"({"name": "p", "tasks": ["reach_target"], "episode_length": 3, "eval_episodes": 2})", "p.json");
  EXPECT_EQ(PlanEpisodes(p, 1, 2, 0).size(), 2u);
  try {
    PlanEpisodes(p, 1000, 1000000, 0);
    ADD_FAILURE() << "planned a billion episodes";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the plan has 1000000000 episodes"), std::string::npos) << e.what();
  }
}

// --- CLI numbers -----------------------------------------------------------------------------

TEST(CliNumbersTest, SeedsTimeoutsVariationsAndEpisodeCountsAreChecked) {
  const std::string eval = "eval --task reach_target --policy oracle --out none ";
  for (const std::string& args :
       {eval + "--seed -1", eval + "--seed 18446744073709551616", eval + "--seed 123456789012345678901234",
        eval + "--act-timeout nan", eval + "--act-timeout -1", eval + "--act-timeout inf",
        eval + "--episodes 100000000", std::string("demos --task reach_target --out none --variation 1abc"),
        std::string("demos --task reach_target --out none --seed -5"),
        std::string("sweep --protocol few_shot_10 --policy oracle --out none --episodes 99999999999")}) {
    const Output o = Mjbench(args);
    EXPECT_NE(o.status, 0) << args;
    EXPECT_NE(o.text.find("expected"), std::string::npos) << args << ": " << o.text;
    EXPECT_LT(o.text.size(), 200u) << args << ": " << o.text;
    EXPECT_EQ(o.text.find('\n'), o.text.size() - 1) << args << ": " << o.text;
  }
  EXPECT_FALSE(fs::exists("none"));
  // The largest seed is a seed.
  const fs::path dir = FreshDir("max_seed");
  const Output max_seed =
      Mjbench("demos --task reach_target --episodes 1 --size 32 --cameras front --seed 18446744073709551615 --out " +
              dir.string());
  EXPECT_EQ(max_seed.status, 0) << max_seed.text;
  EXPECT_TRUE(fs::exists(dir / "reach_target" / "train" / "episode0.h5"));
  fs::remove_all(dir);
}

// --- tables of an incomplete sweep -----------------------------------------------------------

TEST(TablesTest, IncompleteSweepIsSaid) {
  std::vector<EpisodeRecord> records;
  for (const char* task : {"turn_tap", "close_jar"}) {
    for (int k = 0; k < (std::string(task) == "turn_tap" ? 3 : 2); ++k) {
      EpisodeRecord r = Planned();
      r.method = r.policy = "oracle";
      r.protocol = "few_shot_10";
      r.task = task;
      r.episode = k;
      records.push_back(r);
    }
  }
  const std::vector<std::string> w = results::CompletenessWarnings(records);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[0].find("protocol few_shot_10, oracle: records of 2 of its 10 tasks (missing "), std::string::npos)
      << w[0];
  EXPECT_NE(w[1].find("episodes per task differ, from 2 (close_jar) to 3 (turn_tap)"), std::string::npos) << w[1];
  // A complete eval folder says nothing.
  for (EpisodeRecord& r : records) r.protocol = "eval";
  records.pop_back();
  records.pop_back();
  records.pop_back();
  EXPECT_TRUE(results::CompletenessWarnings(records).empty());
}

}  // namespace
}  // namespace mjbench::benchmark
