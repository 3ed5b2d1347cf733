// Planner acceptance tests: IK, FCL collision checking, RRTConnect planning and execution on the
// MuJoCo Panda, the gripper's attachment grasp, failure outcomes and determinism. Behaviour is
// asserted on the executed MuJoCo state, not only on the planner's own models.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "planner/action.h"
#include "sim/gripper.h"
#include "sim/random.h"

namespace mjbench::planner {
namespace {

using sim::Quat;
using sim::Vec3;

// Tool pointing straight down, fingers sliding along world y.
const Quat kDown(0.0, 0.0, 1.0, 0.0);  // w, x, y, z: half a turn about y

sim::Body StaticBox(const std::string& name, const Vec3& pos, const Vec3& half) {
  sim::Body b;
  b.name = name;
  b.pos = pos;
  sim::Geom g;
  g.name = name + "_geom";
  g.type = sim::GeomType::kBox;
  g.size = half;
  g.contype = 1;
  g.conaffinity = 3;
  g.rgba = {0.3, 0.3, 0.8, 1};
  b.geoms.push_back(g);
  return b;
}

sim::Body FreeBox(const std::string& name, const Vec3& pos, const Vec3& half, double mass) {
  sim::Body b = StaticBox(name, pos, half);
  sim::Joint free;
  free.name = name + "_free";
  free.type = sim::JointType::kFree;
  b.joints.push_back(free);
  b.geoms[0].mass = mass;
  return b;
}

std::unique_ptr<sim::Scene> BuildScene(const std::vector<sim::Body>& bodies,
                                       const std::vector<std::string>& graspable = {}) {
  sim::SceneOptions options;
  options.add_cameras = false;
  sim::SceneBuilder builder(options);
  for (const sim::Body& b : bodies) builder.AddBody(b);
  for (const std::string& g : graspable) builder.AddGraspable(g);
  return builder.Build();
}

KeyframeAction Action(const Vec3& p, const Quat& q, bool open, bool ignore_collisions) {
  KeyframeAction a;
  a.position = p;
  a.orientation = q;
  a.gripper_open = open;
  a.ignore_collisions = ignore_collisions;
  return a;
}

double OrientationErrorDeg(const Quat& a, const Quat& b) {
  return 2.0 * std::acos(std::min(1.0, std::abs(a.dot(b)))) * 180.0 / M_PI;
}

// Robot geoms in contact with any geom of `body` in the simulation's current contacts.
bool RobotTouches(const sim::Simulation& sim, int body) {
  const mjModel* m = sim.model();
  const mjData* d = sim.data();
  const std::vector<int>& links = sim.scene().robot().link_bodies;
  auto is_robot = [&](int g) { return std::find(links.begin(), links.end(), m->geom_bodyid[g]) != links.end(); };
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    if (c.dist > 0) continue;
    const int b1 = m->geom_bodyid[c.geom1], b2 = m->geom_bodyid[c.geom2];
    if ((is_robot(c.geom1) && b2 == body) || (is_robot(c.geom2) && b1 == body)) return true;
  }
  return false;
}

// (a) Random reachable poses are reached in MuJoCo within 5 mm / 3 deg.
TEST(PlannerTest, ReachesRandomPosesInMujoco) {
  auto scene = BuildScene({});
  sim::Simulation sim(*scene);
  ActionExecutor executor(*scene);
  IkSolver& ik = executor.ik();
  FclCollisionChecker& checker = executor.checker();
  checker.SetWorld(sim.data());
  const sim::Bounds bounds = sim::ActionBounds();
  sim::Rng rng(7);
  int reached = 0;
  for (int trial = 0; reached < 50; ++trial) {
    ASSERT_LT(trial, 5000) << "could not sample enough reachable poses";
    Eigen::VectorXd q(ik.dof());
    for (int j = 0; j < ik.dof(); ++j) q[j] = rng.Uniform(ik.lower()[j], ik.upper()[j]);
    const sim::Pose target = ik.ToolPose(q);
    if (!bounds.Contains(target.position) || target.position.z() < sim::TableGeometry::kTopZ + 0.1) continue;
    if (!checker.IsCollisionFree(q)) continue;
    sim.ResetHome();
    executor.options().seed = static_cast<uint64_t>(trial);
    const ActionResult r = executor.Execute(sim, Action(target.position, target.orientation, true, false));
    ASSERT_TRUE(r.ok()) << "pose " << reached << ": " << ActionStatusName(r.status) << ": " << r.message;
    const sim::Pose reached_pose = sim.ToolPose();
    EXPECT_LT((reached_pose.position - target.position).norm(), 5e-3) << "pose " << reached;
    EXPECT_LT(OrientationErrorDeg(reached_pose.orientation, target.orientation), 3.0) << "pose " << reached;
    EXPECT_NEAR(r.position_error, (reached_pose.position - target.position).norm(), 1e-9);
    ++reached;
  }
}

// (a') A straight tool path follows its line and ends on its target even when its steps are
// shorter than the IK tolerance (RLBench's 50 steps over 3 cm: 0.6 mm each, the tolerance 1 mm):
// each step is solved, not left where the previous one ended.
TEST(PlannerTest, StraightPathOfShortStepsStaysOnItsLine) {
  auto scene = BuildScene({});
  IkSolver ik(*scene);
  const IkOptions options;
  const sim::Pose start{Vec3(0.4, 0.05, sim::TableGeometry::kTopZ + 0.2), kDown};
  IkResult at_start = ik.Solve(start, Eigen::VectorXd::Zero(ik.dof()), options, 3);
  ASSERT_TRUE(at_start.converged);
  const sim::Pose target{start.position + Vec3(0.03, 0.0, 0.0), kDown};
  const std::vector<Eigen::VectorXd> path = LinearToolPath(ik, at_start.q, target, 50, options);
  ASSERT_EQ(path.size(), 51u);
  const Vec3 from = ik.ToolPose(path.front()).position;
  for (size_t i = 1; i < path.size(); ++i) {
    const sim::Pose p = ik.ToolPose(path[i]);
    const Vec3 on_line = from + (static_cast<double>(i) / 50.0) * (target.position - from);
    EXPECT_LT((p.position - on_line).norm(), 5e-5) << "step " << i;
  }
  double position = 0.0, orientation_deg = 0.0;
  IkSolver::PoseError(target, ik.ToolPose(path.back()), &position, &orientation_deg);
  EXPECT_LT(position, 2e-5);
  EXPECT_LT(orientation_deg, 0.02);
  // A solve from a configuration already within the tolerance still goes to the target.
  Eigen::VectorXd q = path[path.size() - 2];
  ASSERT_TRUE(ik.SolveFrom(target, q, options));
  IkSolver::PoseError(target, ik.ToolPose(q), &position, &orientation_deg);
  EXPECT_LT(position, 2e-5);
}

// (a'') Executed, a straight move stays on its line while the arm speeds up and slows down: the
// servos get the inertia's share of the torque through their targets (planner/trajectory.cc).
// Without it this move strayed 0.28 mm across its line (up to 1.5 mm in other moves) and ended
// 1.6 mm short, where the arm counted as settled; with it 0.01 mm and 0.05 mm.
TEST(PlannerTest, ExecutedStraightMoveStaysOnItsLine) {
  auto scene = BuildScene({});
  sim::Simulation sim(*scene);
  ActionExecutor executor(*scene);
  IkSolver& ik = executor.ik();
  const Vec3 from(0.35, -0.1, sim::TableGeometry::kTopZ + 0.2), to = from + Vec3(0.0, 0.2, 0.0);
  const IkResult start = ik.Solve({from, kDown}, sim.ArmPositions(), IkOptions(), 5);
  ASSERT_TRUE(start.converged);
  sim.SetArmPositions(start.q);
  double farthest = 0.0;
  const ActionResult r = executor.Execute(sim, Action(to, kDown, true, true), [&](const sim::Simulation& s) {
    const Vec3 p = s.ToolPose().position - from;
    const Vec3 along = (to - from).normalized();
    farthest = std::max(farthest, (p - p.dot(along) * along).norm());
    return false;
  });
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.straight_path);
  EXPECT_LT(farthest, 1e-4);
  EXPECT_LT(r.position_error, 2e-4);
}

// A wall between two tool poses on either side of it.
struct WallWorld {
  const Vec3 start = Vec3(0.35, -0.25, sim::TableGeometry::kTopZ + 0.15);
  const Vec3 goal = Vec3(0.35, 0.25, sim::TableGeometry::kTopZ + 0.15);
  std::unique_ptr<sim::Scene> scene =
      BuildScene({StaticBox("wall", Vec3(0.35, 0.0, sim::TableGeometry::kTopZ + 0.2), Vec3(0.2, 0.02, 0.2))});
  int wall = scene->BodyId("wall");

  // Puts the arm at the start pose directly (no dynamics).
  void PlaceAtStart(sim::Simulation& sim, IkSolver& ik) const {
    sim.ResetHome();
    sim::Pose pose{start, kDown};
    const IkResult r = ik.Solve(pose, sim.ArmPositions(), IkOptions(), 1);
    ASSERT_TRUE(r.converged);
    sim.SetArmPositions(r.q);
  }
};

// (b) The straight path hits the wall in MuJoCo; the planned path does not touch it.
TEST(PlannerTest, PlannedPathAvoidsWallThatStraightPathHits) {
  WallWorld w;
  sim::Simulation sim(*w.scene);
  ActionExecutor executor(*w.scene);
  executor.options().tracking.control_interval_steps = 1;  // look at every physics step
  bool touched = false;
  const sim::StepCallback watch = [&](const sim::Simulation& s) {
    touched |= RobotTouches(s, w.wall);
    return false;
  };

  w.PlaceAtStart(sim, executor.ik());
  ASSERT_FALSE(RobotTouches(sim, w.wall));
  const ActionResult straight = executor.Execute(sim, Action(w.goal, kDown, true, true), watch);
  EXPECT_TRUE(straight.straight_path);
  EXPECT_TRUE(touched) << "the straight path should run into the wall";

  w.PlaceAtStart(sim, executor.ik());
  touched = false;
  const ActionResult planned = executor.Execute(sim, Action(w.goal, kDown, true, false), watch);
  ASSERT_TRUE(planned.ok()) << ActionStatusName(planned.status) << ": " << planned.message;
  EXPECT_FALSE(planned.straight_path);
  EXPECT_GT(planned.path.size(), 2u) << "the direct joint edge should collide, so a search was needed";
  EXPECT_FALSE(touched) << "the planned path touched the wall in MuJoCo";
  EXPECT_LT((sim.ToolPose().position - w.goal).norm(), 5e-3);
}

// (e) The same seed gives the same path and the same final state, bit for bit.
TEST(PlannerTest, SameSeedSamePathAndStateBitForBit) {
  WallWorld w;
  std::vector<std::vector<Eigen::VectorXd>> paths;
  std::vector<std::vector<double>> states;
  for (int run = 0; run < 2; ++run) {
    sim::Simulation sim(*w.scene);
    ActionOptions options;
    options.seed = 1234;
    ActionExecutor executor(*w.scene, options);
    w.PlaceAtStart(sim, executor.ik());
    const ActionResult r = executor.Execute(sim, Action(w.goal, kDown, true, false));
    ASSERT_TRUE(r.ok()) << r.message;
    ASSERT_GT(r.path.size(), 2u);
    paths.push_back(r.path);
    const mjModel* m = sim.model();
    std::vector<double> state(sim.data()->qpos, sim.data()->qpos + m->nq);
    state.insert(state.end(), sim.data()->qvel, sim.data()->qvel + m->nv);
    state.push_back(sim.time());
    states.push_back(state);
  }
  ASSERT_EQ(paths[0].size(), paths[1].size());
  for (size_t i = 0; i < paths[0].size(); ++i) {
    ASSERT_EQ(std::memcmp(paths[0][i].data(), paths[1][i].data(), sizeof(double) * paths[0][i].size()), 0) << i;
  }
  ASSERT_EQ(states[0].size(), states[1].size());
  EXPECT_EQ(std::memcmp(states[0].data(), states[1].data(), sizeof(double) * states[0].size()), 0);
}

// (c) Grasp by attachment: the box follows the lifted hand and drops when released.
TEST(PlannerTest, GraspLiftAndDropBox) {
  const double half = 0.025;
  const Vec3 box_at(0.35, 0.1, sim::TableGeometry::kTopZ + half);
  auto scene = BuildScene({FreeBox("box", box_at, Vec3::Constant(half), 0.1)}, {"box"});
  const int box = scene->BodyId("box");
  sim::Simulation sim(*scene);
  sim::Gripper gripper(sim);
  gripper.ReleaseAll();
  ActionExecutor executor(*scene);
  auto run = [&](const Vec3& p, bool open, bool ignore) {
    const ActionResult r = executor.Execute(sim, Action(p, kDown, open, ignore));
    EXPECT_TRUE(r.ok()) << ActionStatusName(r.status) << ": " << r.message;
    return r;
  };
  run(box_at + Vec3(0, 0, 0.15), true, false);
  run(box_at, true, true);
  EXPECT_TRUE(gripper.NothingGrasped());
  run(box_at, false, true);
  ASSERT_TRUE(gripper.Grasped(box));
  EXPECT_EQ(gripper.GraspedBodies(), std::vector<int>{box});
  EXPECT_FALSE(gripper.IsOpen());

  const Vec3 hand_before = sim.ToolPose().position;
  const Vec3 box_before = sim.BodyPose(box).position;
  run(box_at + Vec3(0, 0, 0.2), false, false);
  const Vec3 hand_moved = sim.ToolPose().position - hand_before;
  const Vec3 box_moved = sim.BodyPose(box).position - box_before;
  EXPECT_GT(hand_moved.z(), 0.19);
  EXPECT_LT((box_moved - hand_moved).norm(), 0.02) << "the box did not follow the hand";
  EXPECT_TRUE(gripper.Grasped(box));

  run(box_at + Vec3(0, 0, 0.2), true, false);
  EXPECT_TRUE(gripper.NothingGrasped());
  EXPECT_TRUE(gripper.IsOpen());
  const Vec3 landed = sim.BodyPose(box).position;
  EXPECT_NEAR(landed.z(), box_at.z(), 0.01) << "the released box should rest on the table";
  EXPECT_LT((landed - box_at).head<2>().norm(), 0.03);
}

// A box almost as wide as the opening holds the fingers apart beyond the "open" reading; opening
// lets it go all the same.
TEST(PlannerTest, OpeningReleasesAnObjectThatHoldsTheFingersNearlyOpen) {
  const double half = 0.0385;  // 7.7 cm across: the fingers stop above 90% of their 8 cm
  const Vec3 box_at(0.35, 0.1, sim::TableGeometry::kTopZ + half);
  auto scene = BuildScene({FreeBox("box", box_at, Vec3::Constant(half), 0.1)}, {"box"});
  const int box = scene->BodyId("box");
  sim::Simulation sim(*scene);
  sim::Gripper gripper(sim);
  gripper.ReleaseAll();
  ActionExecutor executor(*scene);
  auto run = [&](const Vec3& p, bool open, bool ignore) {
    const ActionResult r = executor.Execute(sim, Action(p, kDown, open, ignore));
    EXPECT_TRUE(r.ok()) << ActionStatusName(r.status) << ": " << r.message;
  };
  run(box_at + Vec3(0, 0, 0.15), true, false);
  run(box_at, true, true);
  run(box_at, false, true);
  ASSERT_TRUE(gripper.Grasped(box));
  EXPECT_TRUE(gripper.IsOpen()) << "the box should hold the fingers above the open reading: " << sim.FingerOpening();
  run(box_at + Vec3(0, 0, 0.15), false, false);
  EXPECT_TRUE(gripper.Grasped(box));
  run(box_at + Vec3(0, 0, 0.15), true, false);
  EXPECT_TRUE(gripper.NothingGrasped());
  EXPECT_NEAR(sim.BodyPose(box).position.z(), box_at.z(), 0.01) << "the released box should rest on the table";
}

// Only graspable bodies between the finger pads are attached.
TEST(PlannerTest, GripperAttachesOnlyWhatIsBetweenThePads) {
  const double half = 0.025;
  const Vec3 box_at(0.35, 0.1, sim::TableGeometry::kTopZ + half);
  auto scene = BuildScene({FreeBox("box", box_at, Vec3::Constant(half), 0.1)}, {"box"});
  const int box = scene->BodyId("box");
  sim::Simulation sim(*scene);
  sim::Gripper gripper(sim);
  IkSolver ik(*scene);
  auto place_tool = [&](const Vec3& p) {
    sim.ResetHome();
    gripper.ReleaseAll();
    const IkResult r = ik.Solve({p, kDown}, sim.ArmPositions(), IkOptions(), 2);
    ASSERT_TRUE(r.converged);
    sim.SetArmPositions(r.q);
  };
  // Beside the box (the pads are 2 cm wide along x): closing finds nothing to hold.
  place_tool(box_at + Vec3(0.05, 0, 0));
  EXPECT_TRUE(gripper.IsOpen());
  EXPECT_FALSE(gripper.Close());
  EXPECT_TRUE(gripper.NothingGrasped());
  EXPECT_LT(sim.FingerOpening(), 1e-3) << "nothing stopped the fingers";
  EXPECT_FALSE(gripper.IsOpen());
  // Around it: attached, and the fingers stop on the box's faces.
  place_tool(box_at);
  EXPECT_EQ(gripper.BodiesBetweenFingers(), std::vector<int>{box});
  EXPECT_FALSE(gripper.Close());
  EXPECT_TRUE(gripper.Grasped(box));
  const std::array<double, 2> fingers = sim.FingerPositions();
  EXPECT_NEAR(fingers[0] + fingers[1], 2 * half, 4e-3) << "the pads should rest on the box's faces";
  EXPECT_FALSE(gripper.Open());
  EXPECT_TRUE(gripper.NothingGrasped());
  EXPECT_TRUE(gripper.IsOpen());
}

// (f) With collisions ignored, the arm pushes an object.
TEST(PlannerTest, IgnoringCollisionsPushesObject) {
  const double half = 0.03;
  const Vec3 box_at(0.35, 0.0, sim::TableGeometry::kTopZ + half);
  auto scene = BuildScene({FreeBox("box", box_at, Vec3::Constant(half), 0.2)});
  const int box = scene->BodyId("box");
  sim::Simulation sim(*scene);
  ActionExecutor executor(*scene);
  const sim::Pose start{Vec3(0.35, -0.15, box_at.z()), kDown};
  const IkResult ik = executor.ik().Solve(start, sim.ArmPositions(), IkOptions(), 3);
  ASSERT_TRUE(ik.converged);
  sim.SetArmPositions(ik.q);
  bool touched = false;
  executor.options().tracking.control_interval_steps = 1;
  const ActionResult r =
      executor.Execute(sim, Action(Vec3(0.35, 0.1, box_at.z()), kDown, true, true), [&](const sim::Simulation& s) {
        touched |= RobotTouches(s, box);
        return false;
      });
  EXPECT_NE(r.status, ActionStatus::kInvalidAction);
  EXPECT_NE(r.status, ActionStatus::kIkFailed);
  EXPECT_TRUE(touched);
  EXPECT_GT(sim.BodyPose(box).position.y() - box_at.y(), 0.03) << "the box should have been pushed along +y";
}

// Bitwise snapshot of the dynamic state.
std::vector<unsigned char> Snapshot(const sim::Simulation& sim) {
  const mjModel* m = sim.model();
  const mjData* d = sim.data();
  std::vector<unsigned char> bytes(sizeof(double) * (m->nq + m->nv + m->nu + 1));
  unsigned char* out = bytes.data();
  std::memcpy(out, d->qpos, sizeof(double) * m->nq);
  std::memcpy(out += sizeof(double) * m->nq, d->qvel, sizeof(double) * m->nv);
  std::memcpy(out += sizeof(double) * m->nv, d->ctrl, sizeof(double) * m->nu);
  std::memcpy(out + sizeof(double) * m->nu, &d->time, sizeof(double));
  return bytes;
}

// (d) Unreachable and malformed actions fail with their reason and take no step.
TEST(PlannerTest, FailedActionsLeaveTheWorldUntouched) {
  WallWorld w;
  sim::Simulation sim(*w.scene);
  sim.Step(10);
  ActionExecutor executor(*w.scene);
  const std::vector<unsigned char> before = Snapshot(sim);

  // Inside the bounds but 1.3 m from the shoulder.
  const ActionResult far = executor.Execute(sim, Action(Vec3(0.7, 0.5, 1.7), kDown, true, false));
  EXPECT_EQ(far.status, ActionStatus::kIkFailed) << far.message;
  EXPECT_EQ(Snapshot(sim), before);

  KeyframeAction nan = Action(Vec3(0.3, 0.0, 1.0), kDown, true, false);
  nan.position.x() = std::nan("");
  const ActionResult r_nan = executor.Execute(sim, nan);
  EXPECT_EQ(r_nan.status, ActionStatus::kInvalidAction);
  EXPECT_NE(r_nan.message.find("not finite"), std::string::npos) << r_nan.message;
  const double nan_vector[9] = {0.3, 0.0, 1.0, 0, 1, 0, std::nan(""), 1, 0};
  const ActionResult r_nan_vector = executor.Execute(sim, std::span<const double>(nan_vector, 9));
  EXPECT_EQ(r_nan_vector.status, ActionStatus::kInvalidAction);
  EXPECT_NE(r_nan_vector.message.find("qw"), std::string::npos) << r_nan_vector.message;

  const ActionResult outside = executor.Execute(sim, Action(Vec3(0.3, 0.0, 0.5), kDown, true, false));
  EXPECT_EQ(outside.status, ActionStatus::kInvalidAction);
  EXPECT_NE(outside.message.find("outside the workspace"), std::string::npos) << outside.message;

  // A goal inside the wall: IK converges but every solution collides.
  const ActionResult in_wall =
      executor.Execute(sim, Action(Vec3(0.35, 0.0, sim::TableGeometry::kTopZ + 0.2), kDown, true, false));
  EXPECT_EQ(in_wall.status, ActionStatus::kPlanningFailed) << in_wall.message;
  EXPECT_NE(in_wall.message.find("wall"), std::string::npos) << in_wall.message;
  EXPECT_EQ(Snapshot(sim), before);
}

// The control-tick callback can end an action early; the gripper is then left alone.
TEST(PlannerTest, CallbackStopsTheActionEarly) {
  auto scene = BuildScene({});
  sim::Simulation sim(*scene);
  ActionExecutor executor(*scene);
  int calls = 0;
  const ActionResult r = executor.Execute(sim, Action(Vec3(0.3, 0.2, 1.0), kDown, false, false),
                                          [&](const sim::Simulation&) { return ++calls == 3; });
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.stopped_early);
  EXPECT_EQ(calls, 3);
  EXPECT_NEAR(r.sim_seconds, 3 * 25 * sim.timestep(), 1e-9);
  EXPECT_TRUE(sim::Gripper(sim).IsOpen()) << "the gripper should not have closed";
}

// An action asking for what the robot already has (the oracle holding its last keyframe) still
// passes one control tick, as RLBench's step runs the simulation at least once; its callback runs.
TEST(PlannerTest, AnActionThatMovesNothingStillPassesOneControlTick) {
  auto scene = BuildScene({});
  sim::Simulation sim(*scene);
  ActionExecutor executor(*scene);
  const KeyframeAction there = Action(Vec3(0.3, 0.2, 1.0), kDown, true, false);
  ASSERT_TRUE(executor.Execute(sim, there).ok());
  int calls = 0;
  const double before = sim.time();
  const ActionResult again = executor.Execute(sim, there, [&](const sim::Simulation&) { return ++calls < 0; });
  EXPECT_TRUE(again.ok()) << again.message;
  EXPECT_EQ(calls, 1);
  EXPECT_NEAR(again.sim_seconds, executor.options().tracking.control_interval_steps * sim.timestep(), 1e-9);
  EXPECT_NEAR(sim.time() - before, again.sim_seconds, 1e-12);
}

// RLBench's fallback (off by default): a failed collision-aware plan is retried ignoring collisions.
TEST(PlannerTest, RetryIgnoringCollisionsIsOptional) {
  WallWorld w;
  sim::Simulation sim(*w.scene);
  ActionExecutor executor(*w.scene);
  const KeyframeAction into_wall = Action(Vec3(0.35, 0.0, sim::TableGeometry::kTopZ + 0.25), kDown, true, false);
  EXPECT_EQ(executor.Execute(sim, into_wall).status, ActionStatus::kPlanningFailed);
  executor.options().retry_ignoring_collisions = true;
  const ActionResult r = executor.Execute(sim, into_wall);
  EXPECT_TRUE(r.collisions_ignored);
  EXPECT_TRUE(r.straight_path);
  EXPECT_GT(r.sim_seconds, 0.0);
}

TEST(PlannerTest, KeyframeActionVectorForm) {
  const double v[9] = {0.1, -0.2, 1.1, 0.0, 1.0, 0.0, 0.0005, 0.7, 0.2};
  const KeyframeAction a = KeyframeAction::FromVector(std::span<const double>(v, 9));
  EXPECT_TRUE(a.gripper_open);
  EXPECT_FALSE(a.ignore_collisions);
  EXPECT_NEAR(a.orientation.norm(), 1.0, 1e-12);
  const std::array<double, 9> back = a.ToVector();
  EXPECT_DOUBLE_EQ(back[0], 0.1);
  EXPECT_DOUBLE_EQ(back[7], 1.0);
  EXPECT_DOUBLE_EQ(back[8], 0.0);
  EXPECT_NEAR(back[4], 1.0, 1e-6);

  const double not_unit[9] = {0.1, -0.2, 1.1, 0.0, 0.9, 0.0, 0.0, 1, 0};
  try {
    KeyframeAction::FromVector(std::span<const double>(not_unit, 9));
    FAIL() << "a quaternion of norm 0.9 was accepted";
  } catch (const InvalidActionError& e) {
    EXPECT_NE(std::string(e.what()).find("norm 0.9"), std::string::npos) << e.what();
  }
  EXPECT_THROW(KeyframeAction::FromVector(std::span<const double>(v, 8)), InvalidActionError);
}

TEST(PlannerTest, TrajectoryRespectsLimitsAndEndsAtWaypoints) {
  const Eigen::VectorXd vmax = Eigen::VectorXd::Constant(2, 1.0);
  std::vector<Eigen::VectorXd> path = {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0), Eigen::Vector2d(1, 2)};
  const double corner_jump = 0.3;
  const JointTrajectory t = JointTrajectory::FromPath(path, vmax, 4.0, corner_jump);
  EXPECT_EQ(t.segments(), 2);
  Eigen::VectorXd q, qd, prev_qd = Eigen::VectorXd::Zero(2);
  const double dt = 1e-3, corner = t.WaypointTime(1);
  double slowest_at_corner = 1e9;
  for (double s = 0; s <= t.duration() + dt; s += dt) {
    t.Sample(s, &q, &qd);
    EXPECT_LE(qd.cwiseAbs().maxCoeff(), 1.0 + 1e-9);
    // Within segments the acceleration limit holds; across the corner the velocity turns with a
    // bounded jump instead of stopping.
    const double limit = std::abs(s - corner) < dt ? corner_jump + 4.0 * dt : 4.0 * dt + 1e-9;
    EXPECT_LE((qd - prev_qd).norm(), limit) << "at t=" << s;
    if (std::abs(s - corner) < 2 * dt) slowest_at_corner = std::min(slowest_at_corner, qd.norm());
    prev_qd = qd;
  }
  EXPECT_GT(slowest_at_corner, 0.15);  // the arm does not come to rest at the corner
  t.Sample(corner, &q, &qd);
  EXPECT_LT((q - path[1]).norm(), 1e-9);
  t.Sample(t.duration(), &q, &qd);
  EXPECT_EQ(q, path.back());
  EXPECT_EQ(qd.norm(), 0.0);
  // A straight two-segment path is one trapezoid: 2 rad at 1 rad/s, 4 rad/s^2 = 0.25 + 1.75 + 0.25 s.
  const JointTrajectory line =
      JointTrajectory::FromPath({Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0), Eigen::Vector2d(2, 0)}, vmax, 4.0);
  EXPECT_NEAR(line.duration(), 2.25, 1e-9);
}

// Start contacts are ignored for the query only where they touch at the start.
TEST(PlannerTest, StartContactsAreIgnoredPairwise) {
  WallWorld w;
  sim::Simulation sim(*w.scene);
  FclCollisionChecker checker(*w.scene);
  IkSolver ik(*w.scene);
  // Tool just inside the wall's face.
  const IkResult touching =
      ik.Solve({Vec3(0.35, -0.03, sim::TableGeometry::kTopZ + 0.3), kDown}, sim.ArmPositions(), IkOptions(), 5);
  ASSERT_TRUE(touching.converged);
  sim.SetArmPositions(touching.q);
  CollisionQuery strict;
  strict.ignore_start_contacts = false;
  checker.SetWorld(sim.data(), strict);
  EXPECT_FALSE(checker.IsCollisionFree(touching.q));
  EXPECT_NE(checker.DescribeCollision(touching.q).find("wall"), std::string::npos);
  checker.SetWorld(sim.data());
  EXPECT_TRUE(checker.IsCollisionFree(touching.q));
  ASSERT_FALSE(checker.IgnoredStartContacts().empty());
  for (const std::string& pair : checker.IgnoredStartContacts())
    EXPECT_NE(pair.find("wall"), std::string::npos) << pair;
}

// Every supported obstacle type is seen by the checker where MuJoCo has it, the ignore list
// removes obstacles, and self-collision is detected.
TEST(PlannerTest, CheckerSeesEveryGeomTypeAndSelfCollision) {
  sim::SceneOptions options;
  options.add_cameras = false;
  sim::SceneBuilder builder(options);
  sim::Mesh cube;
  cube.name = "cube_mesh";
  for (int i = 0; i < 8; ++i) {
    cube.vertices.insert(cube.vertices.end(),
                         {(i & 1) ? 0.05f : -0.05f, (i & 2) ? 0.05f : -0.05f, (i & 4) ? 0.05f : -0.05f});
  }
  cube.faces = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
  builder.AddMesh(cube);
  const std::vector<std::pair<sim::GeomType, Vec3>> kinds = {{sim::GeomType::kSphere, Vec3(0.05, 0, 0)},
                                                             {sim::GeomType::kCapsule, Vec3(0.04, 0.04, 0)},
                                                             {sim::GeomType::kCylinder, Vec3(0.05, 0.04, 0)},
                                                             {sim::GeomType::kEllipsoid, Vec3(0.05, 0.04, 0.03)},
                                                             {sim::GeomType::kMesh, Vec3::Zero()},
                                                             {sim::GeomType::kBox, Vec3(0.03, 0.05, 0.02)}};
  std::vector<Vec3> centers;
  for (size_t i = 0; i < kinds.size(); ++i) {
    centers.emplace_back(0.05 + 0.17 * static_cast<double>(i % 3), i < 3 ? -0.2 : 0.2, 1.0);
    sim::Body b = StaticBox("obstacle" + std::to_string(i), centers.back(), Vec3::Constant(0.05));
    b.geoms[0].type = kinds[i].first;
    b.geoms[0].size = kinds[i].second;
    if (kinds[i].first == sim::GeomType::kMesh) b.geoms[0].mesh = "cube_mesh";
    builder.AddBody(b);
  }
  auto scene = builder.Build();
  sim::Simulation sim(*scene);
  IkSolver ik(*scene);
  FclCollisionChecker checker(*scene);
  checker.SetWorld(sim.data());
  EXPECT_TRUE(checker.IsCollisionFree(sim.ArmPositions())) << checker.DescribeCollision(sim.ArmPositions());
  for (size_t i = 0; i < kinds.size(); ++i) {
    const std::string name = "obstacle" + std::to_string(i);
    // The tool at the obstacle's centre, every other obstacle ignored.
    const IkResult r = ik.Solve({centers[i], kDown}, sim.ArmPositions(), IkOptions(), i);
    ASSERT_TRUE(r.converged) << name;
    CollisionQuery query;
    for (size_t k = 0; k < kinds.size(); ++k) {
      if (k != i) query.ignored_bodies.push_back(scene->BodyId("obstacle" + std::to_string(k)));
    }
    query.ignore_start_contacts = false;
    checker.SetWorld(sim.data(), query);
    EXPECT_FALSE(checker.IsCollisionFree(r.q)) << name;
    EXPECT_NE(checker.DescribeCollision(r.q).find(name), std::string::npos) << checker.DescribeCollision(r.q);
    // 0.15 m above it the hand is clear.
    const IkResult above = ik.Solve({centers[i] + Vec3(0, 0, 0.15), kDown}, r.q, IkOptions(), i);
    ASSERT_TRUE(above.converged) << name;
    EXPECT_TRUE(checker.IsCollisionFree(above.q)) << name << ": " << checker.DescribeCollision(above.q);
    query.ignored_bodies.push_back(scene->BodyId(name));
    checker.SetWorld(sim.data(), query);
    EXPECT_TRUE(checker.IsCollisionFree(r.q)) << checker.DescribeCollision(r.q);
  }
  // Static bodies moved through the scene's edit API (as tasks do per episode) are seen where they are.
  {
    const IkResult r = ik.Solve({centers[0], kDown}, sim.ArmPositions(), IkOptions(), 0);
    ASSERT_TRUE(r.converged);
    CollisionQuery query;
    query.ignore_start_contacts = false;
    checker.SetWorld(sim.data(), query);
    EXPECT_FALSE(checker.IsCollisionFree(r.q));
    const int body = scene->BodyId("obstacle0");
    const sim::Vec3 compiled(scene->model()->body_pos[3 * body], scene->model()->body_pos[3 * body + 1],
                             scene->model()->body_pos[3 * body + 2]);
    scene->SetStaticBodyPose(body, compiled + sim::Vec3(0, 0, 0.5), sim::Quat::Identity());
    sim.Forward();
    checker.SetWorld(sim.data(), query);
    EXPECT_TRUE(checker.IsCollisionFree(r.q)) << checker.DescribeCollision(r.q);
    // A geom resized through the edit API is rebuilt in the checker: grown, the lifted box reaches the arm again.
    const int geom = scene->model()->body_geomadr[body];
    scene->SetGeomSize(geom, sim::Vec3::Constant(0.6));
    checker.SetWorld(sim.data(), query);
    EXPECT_FALSE(checker.IsCollisionFree(r.q));
    scene->RestoreCompiled();
    sim.Forward();
    checker.SetWorld(sim.data(), query);
    EXPECT_FALSE(checker.IsCollisionFree(r.q));  // back where and as large as it was compiled
  }
  // Some random configurations fold the arm onto itself.
  checker.SetWorld(sim.data());
  sim::Rng rng(11);
  int self = 0;
  for (int i = 0; i < 3000 && self == 0; ++i) {
    Eigen::VectorXd q(ik.dof());
    for (int j = 0; j < ik.dof(); ++j) q[j] = rng.Uniform(ik.lower()[j], ik.upper()[j]);
    if (!checker.IsCollisionFree(q) && checker.DescribeCollision(q).find("(self)") != std::string::npos) ++self;
  }
  EXPECT_GT(self, 0);
}

}  // namespace
}  // namespace mjbench::planner
