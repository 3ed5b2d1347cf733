// Detected as RLBench's proximity sensors have it: some part of the object's collision geometry in
// the volume (box or cylinder), at the boundary: just touching, just outside, half inside.
#include <gtest/gtest.h>

#include "tasks/conditions.h"
#include "tasks/task_world.h"

namespace mjbench::tasks {
namespace {

constexpr double kHalf = 0.02;  // the probes' half size
// The volumes: centred at kCentre, 0.1 m across (a box of half side 0.05, a cylinder of radius
// 0.05 and half height 0.05), in the air beside the robot.
const sim::Vec3 kCentre(0.5, 0.6, 1.2);
const Volume kBox{.body = "world", .centre = kCentre, .half_extents = sim::Vec3::Constant(0.05)};
const Volume kCylinder = Cylinder("world", kCentre, 0.05, 0.05);

sim::Body FreeBody(const std::string& name, sim::Vec3 where) {
  sim::Body body;
  body.name = name;
  body.pos = where;
  body.joints.push_back(sim::FreeJoint(name + "_free"));
  return body;
}

sim::Geom Shape(const std::string& name, sim::GeomType type, const sim::Vec3& size, const sim::Vec3& pos = {0, 0, 0}) {
  sim::Geom g;
  g.name = name;
  g.type = type;
  g.size = size;
  g.pos = pos;
  g.mass = 0.05;
  return g;
}

// Probes parked far apart; each test moves one into place. A cube, a sphere, a mesh cube, a cube
// with a part fixed 0.1 m along its x and a flap on a hinge 0.1 m along its -x, a frame with no
// geometry (like the tool point), and a cube whose geoms are visual only.
class ProbeTask : public Task {
 public:
  std::string name() const override { return "probe"; }
  int variation_count() const override { return 1; }
  std::vector<std::string> Instructions(int) const override { return {"probe"}; }
  void Build(sim::SceneBuilder& builder, sim::Body&) const override {
    sim::Body cube = FreeBody("cube", {1.5, -1.0, 0.2});
    cube.geoms.push_back(Shape("cube_geom", sim::GeomType::kBox, sim::Vec3::Constant(kHalf)));
    builder.AddBody(cube);
    sim::Body ball = FreeBody("ball", {1.5, -0.8, 0.2});
    ball.geoms.push_back(Shape("ball_geom", sim::GeomType::kSphere, sim::Vec3::Constant(kHalf)));
    builder.AddBody(ball);
    sim::Mesh mesh{.name = "probe_mesh", .vertices = {}, .faces = {}};
    for (int i = 0; i < 8; ++i) {
      mesh.vertices.insert(mesh.vertices.end(),
                           {static_cast<float>(i & 1 ? kHalf : -kHalf), static_cast<float>(i & 2 ? kHalf : -kHalf),
                            static_cast<float>(i & 4 ? kHalf : -kHalf)});
    }
    mesh.faces = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                  2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
    builder.AddMesh(mesh);
    sim::Body meshed = FreeBody("meshed", {1.5, -0.6, 0.2});
    sim::Geom g = Shape("meshed_geom", sim::GeomType::kMesh, sim::Vec3::Zero());
    g.mesh = "probe_mesh";
    meshed.geoms.push_back(g);
    builder.AddBody(meshed);
    sim::Body tool = FreeBody("tool", {1.5, -0.4, 0.2});
    tool.geoms.push_back(Shape("tool_geom", sim::GeomType::kBox, sim::Vec3::Constant(kHalf)));
    sim::Body fixed;
    fixed.name = "tool_fixed_part";
    fixed.pos = sim::Vec3(0.1, 0, 0);
    fixed.geoms.push_back(Shape("tool_fixed_geom", sim::GeomType::kBox, sim::Vec3::Constant(kHalf)));
    tool.children.push_back(fixed);
    sim::Body flap;
    flap.name = "tool_flap";
    flap.pos = sim::Vec3(-0.1, 0, 0);
    sim::Joint hinge;
    hinge.name = "tool_flap_hinge";
    hinge.type = sim::JointType::kHinge;
    flap.joints.push_back(hinge);
    flap.geoms.push_back(Shape("tool_flap_geom", sim::GeomType::kBox, sim::Vec3::Constant(kHalf)));
    tool.children.push_back(flap);
    builder.AddBody(tool);
    sim::Body frame;
    frame.name = "frame";
    frame.pos = sim::Vec3(1.5, -0.2, 0.2);
    builder.AddBody(frame);
    sim::Body ghost = FreeBody("ghost", {1.5, 0.0, 0.2});
    sim::Geom visual = Shape("ghost_geom", sim::GeomType::kBox, sim::Vec3::Constant(kHalf));
    visual.contype = visual.conaffinity = 0;
    ghost.geoms.push_back(visual);
    builder.AddBody(ghost);
  }
  void InitEpisode(Episode&, sim::Rng&) const override {}
  ConditionPtr Success(const Episode&) const override { return AllOf({}); }
  std::vector<planner::KeyframeAction> Expert(const Episode&) const override { return {}; }
};

class DetectedTest : public ::testing::Test {
 protected:
  DetectedTest() : world_(std::make_unique<ProbeTask>()) { world_.Reset(0, 1); }

  // Puts a free probe at `position` (rotated by `orientation`) and asks the condition.
  bool DetectedAt(const std::string& body, const Volume& volume, const sim::Vec3& position,
                  const sim::Quat& orientation = sim::Quat::Identity()) {
    world_.episode().PlaceFree(body, position, orientation);
    world_.sim().Forward();
    ConditionPtr c = Detected(body, volume);
    c->Reset(world_.sim());
    return c->Met(world_.sim());
  }

  TaskWorld world_;
};

// Probe centre offsets along +x from the volume's centre: the face is at 0.05.
constexpr double kTouching = 0.05 + kHalf - 0.0002;  // 0.2 mm into the volume
constexpr double kOutside = 0.05 + kHalf + 0.001;    // 1 mm clear of it
constexpr double kHalfInside = 0.05;                 // half the probe in, its origin on the face

TEST_F(DetectedTest, ABoxCountsWhenAnyPartIsInsideTheBox) {
  const sim::Vec3 x = sim::Vec3::UnitX();
  EXPECT_TRUE(DetectedAt("cube", kBox, kCentre));
  EXPECT_TRUE(DetectedAt("cube", kBox, kCentre + kTouching * x));
  EXPECT_TRUE(DetectedAt("cube", kBox, kCentre + kHalfInside * x));
  EXPECT_TRUE(DetectedAt("cube", kBox, kCentre + (0.05 + 0.5 * kHalf) * x));  // origin outside, a quarter in
  EXPECT_FALSE(DetectedAt("cube", kBox, kCentre + kOutside * x));
  EXPECT_FALSE(DetectedAt("cube", kBox, kCentre - kOutside * sim::Vec3::UnitZ()));
  // Turned by 45 degrees about z, its edge reaches kHalf * sqrt(2) from its centre.
  const sim::Quat turned(Eigen::AngleAxisd(M_PI / 4, sim::Vec3::UnitZ()));
  EXPECT_TRUE(DetectedAt("cube", kBox, kCentre + (0.05 + 1.3 * kHalf) * x, turned));
  EXPECT_FALSE(DetectedAt("cube", kBox, kCentre + (0.05 + 1.5 * kHalf) * x, turned));
}

TEST_F(DetectedTest, ASphereAgainstACylinderIsTestedOnTheRoundSide) {
  const sim::Vec3 diagonal = sim::Vec3(1, 1, 0).normalized();
  EXPECT_TRUE(DetectedAt("ball", kCylinder, kCentre + kTouching * diagonal));
  EXPECT_TRUE(DetectedAt("ball", kCylinder, kCentre + kHalfInside * diagonal));
  EXPECT_FALSE(DetectedAt("ball", kCylinder, kCentre + kOutside * diagonal));
  // The same place is inside the box's corner: the box sees it.
  EXPECT_TRUE(DetectedAt("ball", kBox, kCentre + kOutside * diagonal));
  // Along the axis, the flat end at 0.05.
  EXPECT_TRUE(DetectedAt("ball", kCylinder, kCentre + kTouching * sim::Vec3::UnitZ()));
  EXPECT_FALSE(DetectedAt("ball", kCylinder, kCentre + kOutside * sim::Vec3::UnitZ()));
}

TEST_F(DetectedTest, ATurnedCylinderHasItsAxisAlongItsZ) {
  // A cylinder lying along world x: 0.1 m half height along x, 0.02 m radius.
  const Volume lying =
      Cylinder("world", kCentre, 0.02, 0.1, sim::Quat(Eigen::AngleAxisd(M_PI / 2, sim::Vec3::UnitY())));
  EXPECT_TRUE(DetectedAt("ball", lying, kCentre + (0.1 + kHalf - 0.0005) * sim::Vec3::UnitX()));
  EXPECT_FALSE(DetectedAt("ball", lying, kCentre + (0.02 + kHalf + 0.001) * sim::Vec3::UnitZ()));
  EXPECT_TRUE(DetectedAt("ball", lying, kCentre + (0.02 + kHalf - 0.0005) * sim::Vec3::UnitZ()));
}

TEST_F(DetectedTest, AMeshCountsByItsTriangles) {
  const sim::Vec3 x = sim::Vec3::UnitX();
  EXPECT_TRUE(DetectedAt("meshed", kBox, kCentre));  // wholly inside: its triangles are too
  EXPECT_TRUE(DetectedAt("meshed", kBox, kCentre + kTouching * x));
  EXPECT_TRUE(DetectedAt("meshed", kBox, kCentre + kHalfInside * x));
  EXPECT_FALSE(DetectedAt("meshed", kBox, kCentre + kOutside * x));
}

TEST_F(DetectedTest, PartsFixedToTheBodyCountAndPartsOnTheirOwnJointDoNot) {
  const sim::Vec3 x = sim::Vec3::UnitX();
  // Only the fixed part (0.1 m along +x) reaches into the box.
  EXPECT_TRUE(DetectedAt("tool", kBox, kCentre - (0.1 + kHalfInside) * x));
  // Only the hinged flap (0.1 m along -x) does: it is a body of its own.
  EXPECT_FALSE(DetectedAt("tool", kBox, kCentre + (0.1 + kHalfInside) * x));
  // Neither: the tool's own cube is between them, just outside.
  EXPECT_FALSE(DetectedAt("tool", kBox, kCentre + sim::Vec3(0, kOutside, 0)));
}

TEST_F(DetectedTest, ABodyWithoutCollisionGeometryCountsByItsOrigin) {
  // The frame is static: move it through the scene's edit API.
  auto at = [&](const sim::Vec3& p, const Volume& v) {
    world_.episode().PlaceStatic("frame", p, sim::Quat::Identity());
    world_.sim().Forward();
    ConditionPtr c = Detected("frame", v);
    c->Reset(world_.sim());
    return c->Met(world_.sim());
  };
  EXPECT_TRUE(at(kCentre + sim::Vec3(0.049, 0, 0), kBox));
  EXPECT_FALSE(at(kCentre + sim::Vec3(0.051, 0, 0), kBox));
  EXPECT_TRUE(at(kCentre + sim::Vec3(0.045, 0.045, 0), kBox));
  EXPECT_FALSE(at(kCentre + sim::Vec3(0.045, 0.045, 0), kCylinder));  // 6.4 cm from the axis
  // Visual geoms are not collision geometry: the ghost cube counts by its origin too.
  EXPECT_FALSE(DetectedAt("ghost", kBox, kCentre + kHalfInside * 1.1 * sim::Vec3::UnitX()));
  EXPECT_TRUE(DetectedAt("ghost", kBox, kCentre + 0.04 * sim::Vec3::UnitX()));
}

TEST_F(DetectedTest, NegatedAndSeveral) {
  world_.episode().PlaceFree("cube", kCentre + kHalfInside * sim::Vec3::UnitX(), sim::Quat::Identity());
  world_.episode().PlaceFree("ball", kCentre + kOutside * sim::Vec3::UnitY(), sim::Quat::Identity());
  world_.sim().Forward();
  const auto met = [&](ConditionPtr c) {
    c->Reset(world_.sim());
    return c->Met(world_.sim());
  };
  EXPECT_FALSE(met(Detected("cube", kBox, /*negated=*/true)));
  EXPECT_TRUE(met(Detected("ball", kBox, /*negated=*/true)));
  EXPECT_TRUE(met(DetectedSeveral({"cube", "ball"}, kBox, 1)));
  EXPECT_FALSE(met(DetectedSeveral({"cube", "ball"}, kBox, 2)));
}

}  // namespace
}  // namespace mjbench::tasks
