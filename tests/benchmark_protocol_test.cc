// Protocols as data, COLOSSEUM perturbation names, policy names and options, episode plans and
// shards: each bad input gives an error that says what is wrong and where.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>

#include "benchmark/protocol.h"
#include "benchmark/sweep.h"
#include "perturbations/factors.h"
#include "policy/registry.h"
#include "tasks/registry.h"

namespace mjbench::benchmark {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

bool Contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

const char kMinimal[] = R"({"name": "mini", "tasks": ["reach_target"], "eval_episodes": 3, "episode_length": 5})";

TEST(ProtocolTest, BuiltinProtocolsLoad) {
  const auto names = BuiltinProtocolNames();
  for (const char* n : {"multi_task_18", "high_precision_7", "few_shot_10", "colosseum_20"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
    const Protocol p = LoadProtocol(n);
    EXPECT_EQ(p.name, n);
    EXPECT_EQ(p.eval_episodes, 25);
    EXPECT_EQ(p.episode_length, 25);
    EXPECT_EQ(p.image_size, 128);
  }
  EXPECT_EQ(LoadProtocol("multi_task_18").tasks.size(), 18u);
  EXPECT_EQ(LoadProtocol("high_precision_7").tasks.size(), 7u);
}

TEST(ProtocolTest, FewShotIsGnfactorsSetting) {
  const Protocol p = LoadProtocol("few_shot_10");
  EXPECT_EQ(p.tasks.size(), 10u);
  EXPECT_EQ(p.cameras, std::vector<std::string>{"front"});
  EXPECT_EQ(p.train_demos, 20);
  EXPECT_EQ(p.seeds, 3);
  ASSERT_EQ(p.settings.size(), 1u);
  EXPECT_EQ(p.settings[0].variation, -1);
  EXPECT_EQ(p.scene_bounds.size(), 6u);
}

TEST(ProtocolTest, ColosseumLoadsWithAllTwentyTasksRegistered) {
  const Protocol p = LoadProtocol("colosseum_20");
  EXPECT_EQ(p.tasks.size(), 20u);
  EXPECT_EQ(p.settings.size(), 15u);
  EXPECT_EQ(p.settings[0].name, "no_perturbation");
  EXPECT_TRUE(p.settings[0].perturbations.empty());
  EXPECT_EQ(p.settings[1].perturbations, std::vector<std::string>{"All"});
  EXPECT_EQ(UnregisteredTasks(p), std::vector<std::string>{});
  EXPECT_NO_THROW(RequireRegisteredTasks(p));
}

TEST(ProtocolTest, UnknownTaskIsNamed) {
  Protocol p = ParseProtocol(kMinimal, "mini.json");
  p.tasks.push_back("make_coffee");
  EXPECT_EQ(UnregisteredTasks(p), std::vector<std::string>{"make_coffee"});
  const std::string e = ErrorOf([&] { RequireRegisteredTasks(p); });
  EXPECT_TRUE(Contains(e, "make_coffee")) << e;
}

TEST(ProtocolTest, MalformedFilesGiveOneLineNamingFileAndProblem) {
  struct Case {
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {"{\"name\": \"x\", \"tasks\": [\"reach_target\"],,}", "invalid JSON"},
      {"[1, 2]", "expected a JSON object"},
      {R"({"tasks": ["reach_target"], "eval_episodes": 3, "episode_length": 5})", "field 'name' is missing"},
      {R"({"name": "x", "tasks": "reach_target", "eval_episodes": 3, "episode_length": 5})",
       "'tasks' must be an array"},
      {R"({"name": "x", "tasks": ["reach_target"], "eval_episodes": -3, "episode_length": 5})",
       "'eval_episodes' must be a positive integer"},
      {R"({"name": "x", "tasks": ["reach_target"], "eval_episodes": 3})", "field 'episode_length' is missing"},
      {R"({"name": "x", "tasks": ["reach_target"], "eval_episodes": 3, "episode_length": 5, "epsiodes": 1})",
       "unknown field 'epsiodes'"},
      {R"({"name": "x", "tasks": ["reach_target"], "eval_episodes": 3, "episode_length": 5, "cameras": ["top"]})",
       "unknown camera 'top'"},
      {R"({"name": "x", "tasks": ["reach_target"], "eval_episodes": 3, "episode_length": 5,
           "settings": [{"name": "a", "perturbations": ["MO_Colour"]}]})",
       "unknown perturbation 'MO_Colour'"},
      {R"({"name": "x", "tasks": ["reach_target"], "eval_episodes": 1e400, "episode_length": 5})", "number overflow"},
  };
  const std::string dir = ::testing::TempDir() + "/mjbench_protocol_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  for (const Case& c : cases) {
    const std::string file = dir + "/bad.json";
    std::ofstream(file) << c.text;
    const std::string e = ErrorOf([&] { LoadProtocol(file); });
    SCOPED_TRACE(c.text);
    EXPECT_TRUE(Contains(e, file)) << e;
    EXPECT_TRUE(Contains(e, c.expected)) << e;
    EXPECT_FALSE(Contains(e, "\n")) << e;
  }
  // A number too long to parse is not echoed whole.
  {
    const std::string file = dir + "/long.json";
    std::ofstream(file) << R"({"name": "x", "tasks": ["reach_target"], "episode_length": 5, "eval_episodes": )"
                        << std::string(400, '9') << "}";
    const std::string e = ErrorOf([&] { LoadProtocol(file); });
    EXPECT_TRUE(Contains(e, "number overflow")) << e;
    EXPECT_LT(e.size(), 300u) << e;
  }
  EXPECT_TRUE(Contains(ErrorOf([&] { LoadProtocol("few_shot_11"); }), "few_shot_10"));
  EXPECT_TRUE(Contains(ErrorOf([&] { LoadProtocol(dir + "/none.json"); }), "does not exist"));
  std::filesystem::remove_all(dir);
}

TEST(PerturbationTest, NamesAreCanonicalisedAndUnknownOnesListTheValid) {
  EXPECT_EQ(perturbations::ParseFactors({"camera_pose,mo_color", "MO_Color"}),
            (std::vector<std::string>{"MO_Color", "Camera_Pose"}));
  EXPECT_EQ(perturbations::ParseFactors({"Distractor", "all"}), std::vector<std::string>{"All"});
  EXPECT_TRUE(perturbations::ParseFactors({}).empty());
  const std::string e = ErrorOf([] { perturbations::ParseFactors({"MO_Color,Gravity"}); });
  EXPECT_TRUE(Contains(e, "'Gravity'")) << e;
  EXPECT_TRUE(Contains(e, "Background_Texture")) << e;
  EXPECT_EQ(perturbations::SettingName({"All"}), "all_perturbations");
  EXPECT_EQ(perturbations::SettingName({"MO_Color", "Camera_Pose"}), "mo_color+camera_pose");
  EXPECT_EQ(perturbations::SettingName({}), "");
}

TEST(PolicyRegistryTest, UnknownPoliciesAndOptionsAreNamed) {
  std::string e = ErrorOf([] { policy::MakePolicy("perfect"); });
  EXPECT_TRUE(Contains(e, "'perfect'")) << e;
  EXPECT_TRUE(Contains(e, "oracle")) << e;
  EXPECT_TRUE(Contains(e, "random")) << e;
  using Options = std::map<std::string, std::string>;
  e = ErrorOf([] { policy::MakePolicy("oracle", {policy::PolicyOptions(Options{{"nfe", "2"}}), ""}); });
  EXPECT_TRUE(Contains(e, "no option 'nfe'")) << e;
  e = ErrorOf([] { policy::MakePolicy("random", {policy::PolicyOptions(Options{{"seed", "x"}}), ""}); });
  EXPECT_TRUE(Contains(e, "seed='x'")) << e;
  EXPECT_TRUE(Contains(ErrorOf([] { policy::ParsePolicyOption("nfe"); }), "KEY=VALUE"));
  EXPECT_TRUE(Contains(ErrorOf([] { policy::ParsePolicyOptions({"a=1", "a=2"}); }), "twice"));
  EXPECT_EQ(policy::ParsePolicyOption("k=v=w"), (std::pair<std::string, std::string>{"k", "v=w"}));
  EXPECT_NE(policy::MakePolicy("random", {policy::PolicyOptions(Options{{"seed", "4"}}), ""}), nullptr);
}

TEST(PlanTest, ShardsPartitionThePlan) {
  Protocol p = ParseProtocol(kMinimal, "");
  p.tasks = {"reach_target", "open_drawer"};
  const auto all = PlanEpisodes(p, 2, 5, 0);
  EXPECT_EQ(all.size(), 20u);
  RunnerOptions ro;
  std::multiset<std::string> keys;
  for (int i = 0; i < 3; ++i) {
    for (const EpisodeSpec& s : PlanEpisodes(p, 2, 5, 0, i, 3)) keys.insert(SpecKey(ro, s));
  }
  std::set<std::string> full;
  for (const EpisodeSpec& s : all) full.insert(SpecKey(ro, s));
  EXPECT_EQ(full.size(), 20u);
  EXPECT_EQ(keys.size(), 20u);
  EXPECT_EQ(std::set<std::string>(keys.begin(), keys.end()), full);
  EXPECT_EQ(ParseShard("1/3"), (std::pair<int, int>{1, 3}));
  for (const char* bad : {"3/3", "-1/2", "1", "a/b", "1/0", "1/2x"}) {
    EXPECT_TRUE(Contains(ErrorOf([&] { ParseShard(bad); }), "--shard")) << bad;
  }
}

}  // namespace
}  // namespace mjbench::benchmark

namespace mjbench::benchmark {
namespace {

// Suite membership is written once, in the protocol files: every registered task but the example
// belongs to a built-in protocol, and what `mjbench tasks` shows is what the files say.
TEST(SuiteTest, EveryRegisteredTaskIsInAProtocolFile) {
  for (const std::string& task : tasks::TaskNames()) {
    if (task == "reach_target") continue;  // the walk-through example of tasks/README.md
    EXPECT_FALSE(SuitesOf(task).empty()) << task << " is registered but in no protocol file";
  }
  const std::vector<std::string> suites = SuitesOf("open_drawer");
  EXPECT_NE(std::find(suites.begin(), suites.end(), "colosseum_20"), suites.end());
  EXPECT_NE(std::find(suites.begin(), suites.end(), "few_shot_10"), suites.end());
  EXPECT_TRUE(SuitesOf("no_such_task").empty());
}

}  // namespace
}  // namespace mjbench::benchmark
