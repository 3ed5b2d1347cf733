// Records: round trip, crash-safe appends, corrupt and truncated lines reported with their line
// numbers; checkpoint hashes.
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "benchmark/checkpoint_hash.h"
#include "benchmark/record.h"

namespace mjbench::benchmark {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("mjbench_records_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

EpisodeRecord Sample(int episode) {
  EpisodeRecord r;
  r.method = "oracle";
  r.policy = "oracle";
  r.policy_options = {{"nfe", "2"}};
  r.protocol = "test";
  r.task = "reach_target";
  r.variation = 3;
  r.episode = episode;
  r.seed = 12345678901234567ull + static_cast<uint64_t>(episode);
  r.success = episode % 2 == 0;
  r.steps = 2;
  r.failure = r.success ? Failure::kNone : Failure::kMaxSteps;
  r.action_status = {"ok", "unsettled"};
  r.instruction = "reach the red target";
  r.timings.policy_ms_mean = 0.125;
  r.timings.wall_s = 1.0 / 3.0;
  return r;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(RecordTest, RoundTripsThroughJsonExactly) {
  const EpisodeRecord r = Sample(3);
  const std::string line = SerializeRecord(r);
  ASSERT_EQ(line.back(), '\n');
  EXPECT_EQ(line.find('\n'), line.size() - 1);
  const EpisodeRecord back = RecordFromJson(nlohmann::json::parse(line));
  EXPECT_EQ(SerializeRecord(back), line);
  EXPECT_EQ(back.seed, r.seed);
  EXPECT_EQ(back.timings.wall_s, r.timings.wall_s);
  EXPECT_EQ(RecordKey(back), RecordKey(r));
  EXPECT_NE(RecordKey(Sample(4)), RecordKey(r));
  EXPECT_FALSE(r.mjbench_version.empty());
}

TEST(RecordTest, PerturbationParametersRoundTripAndOldRecordsHaveNone) {
  EpisodeRecord r = Sample(1);
  r.perturbations = {"MO_Color", "Camera_Pose"};
  r.perturbations_applied = true;
  r.perturbation_parameters = {{"MO_Color", {{"stick", {1.0, 0.5, 0.0}}}},
                               {"Camera_Pose", {{"front.offset", {0.01, -0.1, 1.0 / 3.0}}}}};
  const std::string line = SerializeRecord(r);
  const EpisodeRecord back = RecordFromJson(nlohmann::json::parse(line));
  EXPECT_EQ(back.perturbation_parameters, r.perturbation_parameters);
  EXPECT_TRUE(back.perturbations_applied);
  nlohmann::json old = nlohmann::json::parse(SerializeRecord(Sample(1)));
  old.erase("perturbation_parameters");
  old.erase("perturbations_applied");
  const EpisodeRecord before = RecordFromJson(old);
  EXPECT_TRUE(before.perturbation_parameters.empty());
  EXPECT_FALSE(before.perturbations_applied);
  old["perturbation_parameters"] = {{"MO_Color", "red"}};
  EXPECT_THROW(RecordFromJson(old), std::exception);
}

TEST(RecordTest, MissingFieldIsNamed) {
  nlohmann::json j = ToJson(Sample(0));
  j.erase("task");
  try {
    RecordFromJson(j);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'task'"), std::string::npos) << e.what();
  }
}

TEST(RecordTest, EveryFailureRoundTripsThroughItsName) {
  std::set<std::string> names;
  for (Failure f : AllFailures()) {
    const std::string name = FailureName(f);
    EXPECT_TRUE(names.insert(name).second) << "duplicate name " << name;
    EXPECT_EQ(ParseFailure(name), f) << name;
    EpisodeRecord r = Sample(1);
    r.failure = f;
    const nlohmann::json j = ToJson(r);
    EXPECT_EQ(j.at("failure"), name);
    EXPECT_EQ(RecordFromJson(j).failure, f) << name;
  }
  EXPECT_EQ(std::string(FailureName(Failure::kNone)), "");
  // The names records have always carried.
  for (const char* old :
       {"max_steps", "invalid_action", "ik_failed", "planning_failed", "planning_timeout", "simulation_error",
        "policy_error", "policy_nan", "policy_timeout", "reset_failed", "worker_crashed"}) {
    EXPECT_TRUE(names.count(old)) << old;
  }
  EXPECT_EQ(names.size(), 12u);
}

TEST(RecordTest, UnknownFailureIsRejectedNamingIt) {
  try {
    ParseFailure("gripper_melted");
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'gripper_melted'"), std::string::npos) << m;
    EXPECT_NE(m.find("max_steps"), std::string::npos) << m;  // lists the valid ones
    EXPECT_NE(m.find("worker_crashed"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  nlohmann::json j = ToJson(Sample(1));
  j["failure"] = "gripper_melted";
  try {
    RecordFromJson(j);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("field 'failure': unknown failure 'gripper_melted'"), std::string::npos)
        << e.what();
  }
}

TEST(RecordTest, KeysOfExistingRecordsAreUnchanged) {
  // Sweeps resume by key: these strings are what records written before must map to.
  EpisodeRecord r = Sample(3);
  EXPECT_EQ(RecordKey(r), R"(["oracle","{\"nfe\":\"2\"}","test","","all",-1,0,"reach_target",0,3])");
  r.variation_mode = "fixed";
  r.setting = "mo_color";
  r.base_seed = 7;
  r.seed_index = 2;
  EXPECT_EQ(RecordKey(r), R"(["oracle","{\"nfe\":\"2\"}","test","mo_color","fixed",3,7,"reach_target",2,3])");
}

// Integer fields are never narrowed: a value out of the field's range or with a fraction is an
// error naming the field and the value, and so is a negative episode.
TEST(RecordTest, IntegerFieldsOutOfRangeOrFractionalAreNamedNotNarrowed) {
  for (const auto& [field, value] : std::vector<std::pair<std::string, nlohmann::json>>{{"episode", 4294967296ull},
                                                                                        {"episode", 0.9},
                                                                                        {"episode", -5},
                                                                                        {"steps", -1},
                                                                                        {"seed", -3},
                                                                                        {"seed_index", "1"},
                                                                                        {"variation", 2147483648ll}}) {
    nlohmann::json j = ToJson(Sample(0));
    j[field] = value;
    try {
      RecordFromJson(j);
      ADD_FAILURE() << field << " = " << value.dump() << " was accepted";
    } catch (const std::invalid_argument& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("'" + field + "'"), std::string::npos) << m;
      EXPECT_NE(m.find(value.is_string() ? "\"1\"" : value.dump()), std::string::npos) << m;
    }
  }
  nlohmann::json j = ToJson(Sample(0));
  j["seed"] = 18446744073709551615ull;  // the largest seed is a seed
  EXPECT_EQ(RecordFromJson(j).seed, 18446744073709551615ull);
}

// A number beyond any range (1e400) in a records line is a corrupt line like any other, reported
// with its file and line, not an abort of every reader of the folder.
TEST(RecordTest, NumberOverflowInALineIsACorruptLine) {
  const fs::path dir = FreshDir("overflow");
  {
    RecordWriter w((dir / RecordsFileName(0, 1)).string());
    w.Append(Sample(0));
  }
  {
    std::ofstream out(dir / RecordsFileName(0, 1), std::ios::app);
    out << "{\"episode\": 1e400}\n";
  }
  const RecordSet set = ReadRecords({dir.string()});
  ASSERT_EQ(set.records.size(), 1u);
  ASSERT_EQ(set.warnings.size(), 1u);
  EXPECT_NE(set.warnings[0].find(RecordsFileName(0, 1) + ":2: corrupt record skipped"), std::string::npos)
      << set.warnings[0];
  fs::remove_all(dir);
}

// One line as ReadRecords reads it (the fuzz target's entry point, fuzz/record_fuzz.cc): a record
// round trips, and every kind of corrupt line is std::invalid_argument, never a JSON exception.
TEST(RecordTest, ParseRecordLineReadsALineOrSaysWhatIsWrong) {
  const EpisodeRecord r = Sample(2);
  const std::string line = SerializeRecord(r);
  EXPECT_EQ(SerializeRecord(ParseRecordLine(line.substr(0, line.size() - 1))), line);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"{\"episode\": 1e400}", "number overflow"},
      {"{\"method\": ", "parse error"},
      {"[1, 2]", "must be a JSON object"},
      {"{\"method\": 5}", "method"},
  };
  for (const auto& [text, fragment] : bad) {
    try {
      ParseRecordLine(text);
      ADD_FAILURE() << text << " was read";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << text << ": " << e.what();
      EXPECT_EQ(std::string(e.what()).find("[json.exception"), std::string::npos) << e.what();
    }
  }
}

TEST(RecordTest, CorruptLineIsReportedWithItsNumberAndSkipped) {
  const fs::path dir = FreshDir("corrupt");
  {
    RecordWriter w((dir / RecordsFileName(0, 1)).string());
    w.Append(Sample(0));
  }
  {
    std::ofstream out(dir / RecordsFileName(0, 1), std::ios::app);
    out << "{\"method\": \"oracle\", this is not json\n";
    out << "{\"method\": \"oracle\"}\n";  // valid JSON, not a record
  }
  {
    RecordWriter w((dir / RecordsFileName(0, 1)).string());
    w.Append(Sample(1));
  }
  const RecordSet set = ReadRecords({dir.string()});
  ASSERT_EQ(set.records.size(), 2u);
  EXPECT_EQ(set.records[0].episode, 0);
  EXPECT_EQ(set.records[1].episode, 1);
  ASSERT_EQ(set.warnings.size(), 2u);
  EXPECT_NE(set.warnings[0].find(RecordsFileName(0, 1) + ":2: corrupt record skipped"), std::string::npos)
      << set.warnings[0];
  EXPECT_NE(set.warnings[1].find(":3: corrupt record skipped"), std::string::npos) << set.warnings[1];
  fs::remove_all(dir);
}

TEST(RecordTest, TruncatedLastLineIsIgnoredThenCutOffByTheNextWriter) {
  const fs::path dir = FreshDir("truncated");
  const fs::path file = dir / RecordsFileName(1, 2);
  {
    RecordWriter w(file.string());
    w.Append(Sample(0));
    w.Append(Sample(1));
  }
  // A writer killed mid-line: half of a third record, no newline.
  const std::string partial = SerializeRecord(Sample(2)).substr(0, 40);
  {
    std::ofstream out(file, std::ios::app | std::ios::binary);
    out << partial;
  }
  RecordSet set = ReadRecords({dir.string()});
  EXPECT_EQ(set.records.size(), 2u);
  ASSERT_EQ(set.warnings.size(), 1u);
  EXPECT_NE(set.warnings[0].find(":3: truncated last line"), std::string::npos) << set.warnings[0];
  {
    RecordWriter w(file.string());
    w.Append(Sample(2));
  }
  set = ReadRecords({file.string()});
  EXPECT_EQ(set.records.size(), 3u);
  EXPECT_TRUE(set.warnings.empty());
  EXPECT_EQ(Slurp(file), SerializeRecord(Sample(0)) + SerializeRecord(Sample(1)) + SerializeRecord(Sample(2)));
  fs::remove_all(dir);
}

TEST(RecordTest, ShardFilesMergeAndDuplicatesAreReported) {
  const fs::path dir = FreshDir("merge");
  {
    RecordWriter a((dir / RecordsFileName(0, 2)).string());
    RecordWriter b((dir / RecordsFileName(1, 2)).string());
    a.Append(Sample(0));
    b.Append(Sample(1));
    b.Append(Sample(0));  // the same episode again
  }
  std::ofstream(dir / "notes.txt") << "not a records file\n";
  const RecordSet set = ReadRecords({dir.string()});
  EXPECT_EQ(set.records.size(), 2u);
  ASSERT_EQ(set.warnings.size(), 1u);
  EXPECT_NE(set.warnings[0].find("duplicate"), std::string::npos);
  EXPECT_THROW(ReadRecords({(dir / "missing").string()}), std::runtime_error);
  fs::remove_all(dir);
}

TEST(RecordTest, FileHashIsFnv1a64) {
  const fs::path dir = FreshDir("hash");
  std::ofstream(dir / "a.bin", std::ios::binary) << "a";
  std::ofstream(dir / "empty.bin", std::ios::binary);
  EXPECT_EQ(FileHash((dir / "a.bin").string()), "af63dc4c8601ec8c");
  EXPECT_EQ(FileHash((dir / "empty.bin").string()), "cbf29ce484222325");
  EXPECT_THROW(FileHash((dir / "none.bin").string()), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mjbench::benchmark
