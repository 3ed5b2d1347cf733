// hockey: the ball lies still where it is put and, launched along the table, slides into rolling
// and rolls on with the rolling resistance the task gives it; the stick stays on its rest; the
// expert's swing hits the ball into the goal while the stick is held; a swing beside the ball, or
// one that lets go of the stick after the hit, does not solve it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

constexpr double kBallRadius = 0.014;
constexpr double kTick = 0.05;  // s, one control tick

uint64_t Seed(int k) { return EpisodeSeed("hockey", Split::kTest, k); }

int BallDof(const TaskWorld& world) {
  const mjModel* m = const_cast<TaskWorld&>(world).scene().model();
  return m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "hockey_ball_free")];
}

// Scales and weighs the ball before the task's set-up, as RO_Size and Object_Mass do.
class BallAs : public SceneModifier {
 public:
  BallAs(double scale, double mass) : scale_(scale), mass_(mass) {}
  std::string name() const override { return "ball_as"; }
  void BeforeTaskInit(Episode& e, sim::Rng&) const override {
    const int ball = e.scene().BodyId("hockey_ball");
    e.scene().ScaleBody(ball, scale_);
    e.scene().SetBodyMass(ball, mass_);
  }

 private:
  double scale_, mass_;
};

TEST(HockeyTest, TheBallLiesStillAndTheStickStaysOnItsRest) {
  TaskWorld world(MakeTask("hockey"));
  Episode& e = world.Reset(0, Seed(0));
  EXPECT_FALSE(world.Success());
  const sim::Vec3 ball = e.BodyPose("hockey_ball").position;
  const sim::Pose stick = e.BodyPose("hockey_stick");
  const int tick = world.options().action.tracking.control_interval_steps;
  world.sim().Step(200 * tick);  // 10 s
  const double ball_moved = (e.BodyPose("hockey_ball").position - ball).norm();
  const sim::Pose now = e.BodyPose("hockey_stick");
  const double stick_moved = (now.position - stick.position).norm();
  const double stick_turned = now.orientation.angularDistance(stick.orientation);
  std::printf("over 10 s: the ball moved %.3f mm, the stick %.2f mm and %.2f degrees\n", 1e3 * ball_moved,
              1e3 * stick_moved, stick_turned * 180 / M_PI);
  EXPECT_LT(ball_moved, 0.0002);
  EXPECT_NEAR(e.BodyPose("hockey_ball").position.z() - sim::TableGeometry::kTopZ, kBallRadius, 0.0003);
  EXPECT_LT(stick_moved, 0.005);
  EXPECT_LT(stick_turned, 2.0 * M_PI / 180);
}

TEST(HockeyTest, LaunchedAlongTheTableTheBallSlidesIntoRollingAndRollsOn) {
  TaskWorld world(MakeTask("hockey"));
  Episode& e = world.Reset(0, Seed(0));
  // Clear of the task's objects (within 0.3 m of the base, which stands at x <= 0.3): along +y at
  // x 0.7, sliding at 0.2 m/s without spin, as a blade's hit leaves it.
  const double top = sim::TableGeometry::kTopZ, launch = 0.2;
  const sim::Vec3 start(0.7, -0.6, top + kBallRadius);
  e.PlaceFree("hockey_ball", start, sim::Quat::Identity());
  world.sim().Forward();
  const int dof = BallDof(world);
  world.sim().data()->qvel[dof + 1] = launch;
  double rolling_after = -1, rolling_speed = 0, rolling_y = 0, stopped_after = -1;
  sim::Vec3 at = start;
  for (int step = 1; step <= 30000 && stopped_after < 0; ++step) {  // up to 60 s
    world.sim().Step(1);
    const double* v = world.sim().data()->qvel + dof;
    const sim::Pose pose = e.BodyPose("hockey_ball");
    const sim::Vec3 spin = pose.orientation * sim::Vec3(v[3], v[4], v[5]);  // the free joint's is local
    at = pose.position;
    // Rolling: the point touching the table at rest (its velocity v + w x (0, 0, -r)).
    if (rolling_after < 0 && std::abs(v[1] + kBallRadius * spin.x()) < 0.002) {
      rolling_after = step * 0.002;
      rolling_speed = v[1];
      rolling_y = at.y();
    }
    if (rolling_after > 0 && std::hypot(v[0], v[1]) < 0.001) stopped_after = step * 0.002;
  }
  const double rolled = at.y() - rolling_y;
  const double deceleration = rolling_speed * rolling_speed / (2 * rolled);
  std::printf(
      "launched at %.1f m/s: rolling after %.1f ms and %.1f mm at %.3f m/s, then rolled %.3f m in %.1f s "
      "(%.4f m/s^2), %.2f mm off its line\n",
      launch, 1e3 * rolling_after, 1e3 * (rolling_y - start.y()), rolling_speed, rolled, stopped_after - rolling_after,
      deceleration, 1e3 * std::abs(at.x() - start.x()));
  // Slides into rolling at once, at 5/7 of the speed (a solid sphere); the rolling resistance
  // (5e-5 m over a 14 mm radius, at most 5/7 g 5e-5 / 0.014 = 0.025 m/s^2) stops it within a
  // metre (measured 0.011 m/s^2): without it MuJoCo's ball would roll off the table.
  ASSERT_GT(rolling_after, 0);
  EXPECT_LT(rolling_after, 0.05);
  EXPECT_NEAR(rolling_speed, launch * 5 / 7, 0.01);
  ASSERT_GT(stopped_after, 0);
  EXPECT_GT(deceleration, 0.007);
  EXPECT_LT(deceleration, 0.025);
  EXPECT_LT(std::abs(at.x() - start.x()), 0.002);
  EXPECT_NEAR(at.z() - top, kBallRadius, 0.0003);
}

// The ball's speed along the table at every tick, and whether the task counted as solved.
struct Shot {
  bool solved = false;
  double fastest = 0;  // m/s
};
Shot Play(TaskWorld& world, const std::vector<planner::KeyframeAction>& keys) {
  Shot shot;
  sim::Vec3 last = world.episode().BodyPose("hockey_ball").position;
  world.set_tick_observer([&](const sim::Simulation&) {
    const sim::Vec3 now = world.episode().BodyPose("hockey_ball").position;
    shot.fastest = std::max(shot.fastest, Horizontal(now, last) / kTick);
    last = now;
  });
  shot.solved = RunKeys(world, keys);
  world.set_tick_observer({});
  return shot;
}

TEST(HockeyTest, TheExpertsSwingScoresASwingBesideTheBallOrLettingGoDoesNot) {
  TaskWorld world(MakeTask("hockey"));
  Episode& e = world.Reset(0, Seed(1));
  const std::vector<planner::KeyframeAction> keys = world.task().Expert(e);
  ASSERT_EQ(keys.size(), 8u);
  // The stroke 8 cm to the blade's side (base x, along the blade's length): it passes the ball.
  std::vector<planner::KeyframeAction> beside = keys;
  for (size_t k = 3; k < beside.size(); ++k) beside[k].position += e.base().orientation * sim::Vec3(-0.08, 0, 0);
  const sim::Vec3 ball = e.BodyPose("hockey_ball").position;
  EXPECT_FALSE(Play(world, beside).solved);
  EXPECT_LT(Horizontal(e.BodyPose("hockey_ball").position, ball), 0.002);

  // The expert's stroke, but the hand opens at its end: the ball goes in, the stick is not held.
  world.Reset(0, Seed(1));
  std::vector<planner::KeyframeAction> drop = world.task().Expert(world.episode());
  drop[6].gripper_open = drop[7].gripper_open = true;
  EXPECT_FALSE(Play(world, drop).solved);
  const sim::Vec3 goal = world.episode().BodyPose("hockey_goal").position;
  EXPECT_LT(Horizontal(world.episode().BodyPose("hockey_ball").position, goal), 0.1);

  // The expert's: the ball leaves the blade and rolls in while the stick is held.
  world.Reset(0, Seed(1));
  const Shot shot = Play(world, world.task().Expert(world.episode()));
  std::printf("the expert's hit: the ball at up to %.3f m/s\n", shot.fastest);
  EXPECT_TRUE(shot.solved);
  EXPECT_GT(shot.fastest, 0.15);
}

TEST(HockeyTest, SmallLightAndLargeHeavyBallsGoIn) {
  // RO_Size's and Object_Mass's extremes: a 2.1 cm ball of 0.1 kg, a 3.5 cm ball of 0.5 kg.
  for (const auto& [scale, mass] : {std::pair{0.75, 0.1}, std::pair{1.25, 0.5}}) {
    TaskWorldOptions options;
    options.modifiers = {std::make_shared<BallAs>(scale, mass)};
    TaskWorld world(MakeTask("hockey"), options);
    for (int k = 0; k < 3; ++k) {
      world.Reset(0, Seed(k));
      const Shot shot = Play(world, world.task().Expert(world.episode()));
      std::printf("ball scaled %.2f, %.1f kg, test episode %d: the ball at up to %.3f m/s, %s\n", scale, mass, k,
                  shot.fastest, shot.solved ? "in" : "not in");
      EXPECT_TRUE(shot.solved) << "scale " << scale << " episode " << k;
    }
  }
}

TEST(HockeyTest, InstructionsAreCOLOSSEUMs) {
  const auto task = MakeTask("hockey");
  ASSERT_EQ(task->variation_count(), 1);
  const std::vector<std::string> i = task->Instructions(0);
  ASSERT_EQ(i.size(), 5u);
  EXPECT_EQ(i[0], "hit the ball into the net");
  EXPECT_EQ(i[2], "pick up the hockey stick, then swing at the ball in the direction of the net");
  EXPECT_EQ(i[4],
            "grasping one end of the hockey stick, swing it such that the other end collides with the ball such that "
            "the ball goes into the goal");
}

}  // namespace
}  // namespace mjbench::tasks
