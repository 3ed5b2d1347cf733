// Scene composition, URDF import and the robot's kinematics and control.
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>

#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include "sim/mujoco_guard.h"
#include "sim/random.h"
#include "sim/scene.h"
#include "sim/simulation.h"
#include "sim/urdf_import.h"

namespace mjbench::sim {
namespace {

Eigen::Isometry3d ToIso(const urdf::Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Vec3(p.position.x, p.position.y, p.position.z));
  T.rotate(Quat(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z));
  return T;
}

// Forward kinematics straight from the URDF joint chain, independent of MuJoCo.
void UrdfForwardKinematics(const urdf::Link& link, const Eigen::Isometry3d& T_link,
                           const std::map<std::string, double>& q, std::map<std::string, Eigen::Isometry3d>& out) {
  out[link.name] = T_link;
  for (const auto& j : link.child_joints) {
    Eigen::Isometry3d T = T_link * ToIso(j->parent_to_joint_origin_transform);
    const Vec3 axis(j->axis.x, j->axis.y, j->axis.z);
    auto it = q.find(j->name);
    const double v = it == q.end() ? 0.0 : it->second;
    if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) {
      T.rotate(Eigen::AngleAxisd(v, axis.normalized()));
    } else if (j->type == urdf::Joint::PRISMATIC) {
      T.translate(v * axis.normalized());
    }
    for (const auto& c : link.child_links) {
      if (c->name == j->child_link_name) UrdfForwardKinematics(*c, T, q, out);
    }
  }
}

TEST(SceneTest, MujocoBodiesFollowTheUrdfChain) {
  SceneBuilder builder;
  auto scene = builder.Build();
  Simulation sim(*scene);
  const ImportedRobot& robot = scene->robot_description();
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(scene->options().robot_urdf);
  ASSERT_TRUE(model);
  Rng rng(42);
  for (int trial = 0; trial < 20; ++trial) {
    std::map<std::string, double> q;
    for (const RobotJoint& j : robot.joints) {
      const double v = rng.Uniform(j.lower, j.upper);
      q[j.name] = v;
    }
    // Followers obey their mimic relation in MuJoCo only through the equality; write them consistently.
    for (const RobotJoint& j : robot.joints) {
      if (!j.mimic_of.empty()) q[j.name] = j.mimic_offset + j.mimic_multiplier * q[j.mimic_of];
    }
    for (const RobotJoint& j : robot.joints) {
      sim.data()->qpos[scene->model()->jnt_qposadr[mj_name2id(scene->model(), mjOBJ_JOINT, j.name.c_str())]] =
          q[j.name];
    }
    sim.Forward();
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translate(scene->options().robot_base);
    std::map<std::string, Eigen::Isometry3d> fk;
    UrdfForwardKinematics(*model->getRoot(), base, q, fk);
    for (const std::string& link : robot.links) {
      const Pose p = sim.BodyPose(scene->BodyId(link));
      EXPECT_LT((p.position - fk[link].translation()).norm(), 1e-6) << link << " at trial " << trial;
      EXPECT_LT(Quat(fk[link].rotation()).angularDistance(p.orientation), 1e-6) << link;
    }
  }
}

TEST(SceneTest, HomeToolPoseMatchesRlbench) {
  SceneBuilder builder;
  auto scene = builder.Build();
  Simulation sim(*scene);
  const Pose tool = sim.ToolPose();
  // RLBench's measured home gripper pose (its Panda_tip at the home configuration, in RLBench).
  const Vec3 rlbench_tip(0.2785, -0.0082, 1.4719);
  const Quat rlbench_quat(0.12087, 0.0, 0.99267, 0.0);  // w, x, y, z
  EXPECT_LT((tool.position - rlbench_tip).norm(), 0.003);
  EXPECT_LT(tool.orientation.angularDistance(rlbench_quat) * 180.0 / M_PI, 5.0);
}

TEST(SceneTest, GravityCompensatedArmHoldsHome) {
  SceneBuilder builder;
  auto scene = builder.Build();
  Simulation sim(*scene);
  const Eigen::VectorXd q0 = sim.ArmPositions();
  sim.Step(1000);  // 2 s
  EXPECT_LT((sim.ArmPositions() - q0).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_NEAR(sim.FingerOpening(), 0.04, 1e-3);
}

TEST(SceneTest, ArmServoReachesTargetAndGripperCloses) {
  SceneBuilder builder;
  auto scene = builder.Build();
  Simulation sim(*scene);
  Eigen::VectorXd target = sim.ArmPositions();
  target[0] += 0.3;
  target[3] += 0.2;
  target[6] -= 0.4;
  sim.SetArmTarget(target);
  sim.SetGripperTarget(0.0);
  sim.Step(1500);
  EXPECT_LT((sim.ArmPositions() - target).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_LT(sim.FingerOpening(), 1e-3);
  const auto fingers = sim.FingerPositions();
  EXPECT_NEAR(fingers[0], fingers[1], 1e-4);  // coupled like the URDF's <mimic>
}

TEST(SceneTest, SecondUrdfArmLoadsAndMoves) {
  SceneOptions options;
  options.robot_urdf = std::string(MJBENCH_TEST_DATA) + "/three_link_arm.urdf";
  options.robot_base = Vec3(0.0, 0.0, TableGeometry::kTopZ);
  SceneBuilder builder(options);
  auto scene = builder.Build();
  EXPECT_EQ(scene->robot().arm_joints.size(), 3u);
  EXPECT_TRUE(scene->robot().gripper_joints.empty());
  EXPECT_EQ(scene->robot_description().tool_link, "tip");
  Simulation sim(*scene);
  Eigen::VectorXd target(3);
  target << 0.8, -0.6, 1.2;
  sim.SetArmTarget(target);
  sim.Step(1500);
  EXPECT_LT((sim.ArmPositions() - target).cwiseAbs().maxCoeff(), 5e-3);
}

TEST(SceneTest, BadInputsGiveClearErrors) {
  SceneOptions options;
  options.robot_urdf = "/nonexistent/robot.urdf";
  try {
    SceneBuilder builder(options);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.urdf"), std::string::npos);
  }
  SceneOptions bad_size;
  bad_size.image_width = 0;
  EXPECT_THROW(SceneBuilder{bad_size}, std::invalid_argument);
  SceneBuilder builder;
  auto scene = builder.Build();
  EXPECT_THROW(scene->CameraId("nose"), std::invalid_argument);
}

// The import from a string (the fuzz target's entry point, fuzz/urdf_import_fuzz.cc) is the file's
// import on its text; a mesh that is a device or a folder is refused instead of read forever.
TEST(SceneTest, UrdfFromAStringImportsLikeTheFile) {
  const std::string path = std::string(MJBENCH_TEST_DATA) + "/three_link_arm.urdf";
  std::ifstream in(path, std::ios::binary);
  const std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const ImportedRobot file = ImportUrdf(path);
  const ImportedRobot text = ImportUrdfString(xml, MJBENCH_TEST_DATA, "memory.urdf");
  EXPECT_EQ(text.links, file.links);
  EXPECT_EQ(text.tool_link, file.tool_link);
  ASSERT_EQ(text.joints.size(), file.joints.size());
  for (size_t i = 0; i < file.joints.size(); ++i) EXPECT_EQ(text.joints[i].upper, file.joints[i].upper);
  EXPECT_EQ(text.actuators.size(), file.actuators.size());
  EXPECT_EQ(text.collision_shapes.size(), file.collision_shapes.size());
  for (const std::string mesh : {"/dev/zero", "/tmp"}) {
    const std::string urdf = "<robot name=\"m\"><link name=\"a\"><visual><geometry><mesh filename=\"" + mesh +
                             "\"/></geometry></visual></link></robot>";
    try {
      ImportUrdfString(urdf, "/", "mesh.urdf");
      ADD_FAILURE() << "imported a mesh from " << mesh;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("mesh '" + mesh + "' is not a readable file"), std::string::npos)
          << e.what();
    }
  }
  // A link without a name (urdfdom takes it; found by fuzz/urdf_import_fuzz.cc: the import made an
  // unnamed body and tool).
  try {
    ImportUrdfString("<robot name=\"one\"><link nameo=\"only\"/></robot>", "/", "unnamed.urdf");
    ADD_FAILURE() << "imported an unnamed link";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'unnamed.urdf': a link has no name"), std::string::npos) << e.what();
  }
  try {
    ImportUrdfString("<robot", "/", "broken.urdf");
    ADD_FAILURE() << "imported a broken URDF";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'broken.urdf' could not be parsed"), std::string::npos) << e.what();
  }
}

// TinyXML 2.6 (urdfdom's parser) steps over a UTF-8 lead byte's whole sequence, so a lead byte at the
// end of the text took it past the terminator (fuzz/urdf_import_fuzz.cc, a heap overflow in CI):
// text that is not UTF-8 is refused before it is parsed, naming where; UTF-8 text still imports.
TEST(SceneTest, UrdfTextThatIsNotUtf8IsRefusedNamingTheOffset) {
  const std::string head = "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<robot name=\"r";
  const std::string tail = "\"><link name=\"only\"/></robot>";
  struct Case {
    std::string text;
    size_t offset;
    std::string what;
  };
  const std::vector<Case> cases = {
      {head + "\xF0", head.size(), "byte 0xF0, a UTF-8 lead byte without its 3 continuation byte(s)"},
      {head + "\xC3" + tail, head.size(), "byte 0xC3, a UTF-8 lead byte without its 1 continuation byte(s)"},
      {head + "\xE2\x82" + tail, head.size(), "byte 0xE2, a UTF-8 lead byte without its 2"},
      {head + "\x80" + tail, head.size(), "byte 0x80, which cannot start a UTF-8 character"},
      {head + "\xC0\xAF" + tail, head.size(), "byte 0xC0, which cannot start"},     // overlong '/'
      {head + "\xED\xA0\x80" + tail, head.size(), "byte 0xED, a UTF-8 lead byte"},  // a surrogate
      {head + std::string(1, '\0') + tail, head.size(), "a NUL byte"},
  };
  for (const Case& c : cases) {
    try {
      ImportUrdfString(c.text, "/", "bytes.urdf");
      ADD_FAILURE() << "imported text with " << c.what;
    } catch (const std::runtime_error& e) {
      const std::string expected = "'bytes.urdf': offset " + std::to_string(c.offset) + " holds " + c.what;
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("expected UTF-8 text"), std::string::npos) << e.what();
    }
  }
  // Two-, three- and four-byte characters are text like any other.
  const ImportedRobot robot = ImportUrdfString(head + "\xC3\xA9\xE2\x82\xAC\xF0\x9F\xA4\x96" + tail, "/", "utf8.urdf");
  EXPECT_EQ(robot.name, "r\xC3\xA9\xE2\x82\xAC\xF0\x9F\xA4\x96");
  EXPECT_EQ(robot.links, std::vector<std::string>{"only"});
}

TEST(SceneTest, MujocoErrorsBecomeExceptions) {
  InstallMujocoHandlers();
  EXPECT_THROW(RunGuarded([] { mju_error("deliberate"); }), MujocoError);
  // The process is still usable afterwards.
  SceneBuilder builder;
  EXPECT_NO_THROW(builder.Build());
}

TEST(SceneTest, SameSceneSameStateBitForBit) {
  auto run = [] {
    SceneBuilder builder;
    auto scene = builder.Build();
    Simulation sim(*scene);
    Eigen::VectorXd target = sim.ArmPositions();
    target[1] += 0.2;
    sim.SetArmTarget(target);
    sim.Step(300);
    return std::vector<double>(sim.data()->qpos, sim.data()->qpos + scene->model()->nq);
  };
  const auto a = run(), b = run();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
}

}  // namespace
}  // namespace mjbench::sim
