// Every registered task: builds, every variation initialises deterministically, the success
// condition is false at the start, and the expert solves seeded test episodes.
#include <cstring>
#include <set>

#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::tasks {
namespace {

TEST(RegistryTest, UnknownTaskNamesTheRegisteredOnes) {
  try {
    MakeTask("make_coffee");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("make_coffee"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("reach_target"), std::string::npos);
  }
}

TEST(SeedTest, SplitsNeverShareSeeds) {
  std::set<uint64_t> train, test;
  for (uint64_t k = 0; k < 1000; ++k) {
    train.insert(EpisodeSeed("close_jar", Split::kTrain, k));
    test.insert(EpisodeSeed("close_jar", Split::kTest, k));
  }
  EXPECT_EQ(train.size(), 1000u);
  for (uint64_t s : test) EXPECT_EQ(train.count(s), 0u);
  EXPECT_EQ(EpisodeSeed("close_jar", Split::kTest, 3), EpisodeSeed("close_jar", Split::kTest, 3));
}

class TaskSweep : public ::testing::TestWithParam<std::string> {};

std::vector<double> State(TaskWorld& w) {
  const mjData* d = w.sim().data();
  std::vector<double> s(d->qpos, d->qpos + w.scene().model()->nq);
  s.insert(s.end(), d->qvel, d->qvel + w.scene().model()->nv);
  return s;
}

TEST_P(TaskSweep, EveryVariationInitialisesDeterministicallyAndStartsUnsolved) {
  TaskWorld world(MakeTask(GetParam()));
  const int n = world.task().variation_count();
  for (int v = 0; v < n; ++v) {
    SCOPED_TRACE("variation " + std::to_string(v));
    const uint64_t seed = EpisodeSeed(GetParam(), Split::kTest, static_cast<uint64_t>(v));
    world.Reset(v, seed);
    EXPECT_FALSE(world.Success());
    EXPECT_FALSE(world.Instructions().empty());
    const auto first = State(world);
    world.Reset((v + 1) % n, seed + 2);  // something else in between
    world.Reset(v, seed);
    const auto again = State(world);
    ASSERT_EQ(first.size(), again.size());
    EXPECT_EQ(std::memcmp(first.data(), again.data(), first.size() * sizeof(double)), 0);
  }
}

TEST_P(TaskSweep, ExpertSolvesSeededTestEpisodes) {
  TaskWorld world(MakeTask(GetParam()));
  const int episodes = 5;
  int solved = 0;
  for (int k = 0; k < episodes; ++k) {
    const uint64_t seed = EpisodeSeed(GetParam(), Split::kTest, static_cast<uint64_t>(k));
    world.Reset(VariationForSeed(seed, world.task().variation_count()), seed);
    const TaskWorld::ExpertRun run = world.RunExpert();
    solved += run.success ? 1 : 0;
    EXPECT_TRUE(run.success) << "episode " << k << ": " << run.failure;
  }
  EXPECT_EQ(solved, episodes);
}

INSTANTIATE_TEST_SUITE_P(AllTasks, TaskSweep, ::testing::ValuesIn(TaskNames()),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace mjbench::tasks
