#include "tasks/parts/charger_socket.h"

#include <cmath>

#include "tasks/parts/geometry.h"

namespace mjbench::tasks::parts {
namespace {

const sim::Rgba kWhite = {1.0, 1.0, 1.0, 1.0};
const sim::Rgba kHoleGrey = {0.5, 0.5, 0.5, 1.0};
// The charger's body is black (RLBench: "grip the black charger"), its prongs bright metal.
const sim::Rgba kChargerBlack = {0.08, 0.08, 0.08, 1.0};
const sim::Rgba kProngMetal = {0.75, 0.75, 0.75, 1.0};

// The wall and the socket's plate stop the robot and nothing else (see the header).
sim::Geom RobotOnly(sim::Geom g) {
  g.contype = sim::contact::kFixture;
  g.conaffinity = 0;
  return g;
}

// The tubes' walls reach this far out from the channel (the file's: 0.5 mm; see the header).
constexpr double kTubeWall = 0.003;

// The charger's 7 g (the file's mass), shared by volume.
constexpr double kChargerMass = 0.006976;
// Its contacts rule every pair it is in (priority), stiff (see the header for the measurements).
constexpr const char* kChargerSolref = "0.004 1";
constexpr const char* kChargerSolimp = "0.99 0.99 0.001";

// The hidden capsules the lying charger rests on (see the header).
constexpr double kFootRadius = 0.002;
constexpr double kFootMass = 0.0002;

// Detector spheres on the prongs (plug_charger_in_power_supply's detector1/2), in the charger's
// frame: on each prong's axis, 13.7 mm back from its tip.
constexpr double kDetectorZ = -0.0333;
constexpr double kDetectorRadius = 0.005;
// A contact class nothing else has: the spheres are collision geometry for the success test
// (tasks/conditions.h counts a body's collision geoms) but touch nothing, as in the file.
constexpr int kDetectorOnly = 8;

// sensor1/2's centres in the base's frame: the file's 1 cm pyramids, whose near and far faces are
// the same size (boxes), from 2 mm before the mouths to 8 mm inside.
constexpr double kSensorX = 0.12603;
constexpr double kSensorY[2] = {-0.03398, -0.00897};
constexpr double kSensorHalf = 0.005;

}  // namespace

sim::Quat PluggedChargerOrientation() { return FromAxes({0, 0, 1}, {0, 1, 0}, {-1, 0, 0}); }

void AddWallSocket(sim::Body& base, double plate_x) {
  sim::Body wall;
  wall.name = "task_wall";
  wall.pos = sim::Vec3(0.142, 0.0, 0.2);
  wall.geoms.push_back(
      RobotOnly(Box({.name = "task_wall", .half = {0.005, 0.2, 0.2}, .pos = {0.005, 0, 0}, .rgba = kWhite})));
  base.children.push_back(wall);

  // RLBench's name for the socket's plate is "plug".
  sim::Body plate;
  plate.name = "plug";
  plate.pos = sim::Vec3(plate_x, -0.02176, 0.21732);
  plate.geoms.push_back(RobotOnly(Box({.name = "plug", .half = {0.009, 0.07407, 0.07407}, .rgba = kWhite})));
  base.children.push_back(plate);

  for (int h = 0; h < 2; ++h) {
    sim::Body tube;
    tube.name = "hole" + std::to_string(h);
    tube.pos = sim::Vec3(kHoleMouthX + kHoleDepth / 2, kHoleY[h], kHoleZ);
    const double out = kHoleHalfInside + kTubeWall / 2;  // a wall's centre from the axis
    const double span = kHoleHalfInside + kTubeWall;     // half a wall's width across
    struct Wall {
      const char* side;
      sim::Vec3 at, half;
    };
    // Top and bottom span the channel and the side walls' thickness; the sides fit between them.
    const Wall walls[4] = {
        {"top", {0, 0, out}, {kHoleDepth / 2, span, kTubeWall / 2}},
        {"bottom", {0, 0, -out}, {kHoleDepth / 2, span, kTubeWall / 2}},
        {"left", {0, out, 0}, {kHoleDepth / 2, kTubeWall / 2, kHoleHalfInside}},
        {"right", {0, -out, 0}, {kHoleDepth / 2, kTubeWall / 2, kHoleHalfInside}},
    };
    for (const Wall& w : walls) {
      tube.geoms.push_back(
          CollisionOnly(Box({.name = tube.name + "_" + w.side, .half = w.half, .pos = w.at, .rgba = kHoleGrey})));
    }
    // hole_visual: a grey 1 cm disc on the plate's face over the channel.
    const double face = plate_x - 0.009 - 0.0002;
    tube.geoms.push_back(VisualOnly(Cylinder({.name = "hole_visual" + std::to_string(h),
                                              .radius = 0.005,
                                              .half_length = 0.0001,
                                              .pos = {face - tube.pos.x(), 0, 0},
                                              .quat = AxisAngle(sim::Vec3::UnitY(), M_PI / 2),
                                              .rgba = kHoleGrey})));
    base.children.push_back(tube);
  }
}

sim::Body Charger(bool prong_detectors) {
  sim::Body charger;
  charger.name = "charger";
  charger.joints.push_back(sim::FreeJoint("charger_free"));
  // The file's boxes, trimmed where they overlap: the body, the neck standing 18 mm out of it,
  // the prongs 26 mm out of the neck.
  const double body_front = -0.003;
  struct Part {
    std::string name;
    sim::Vec3 half, at;
    sim::Rgba rgba;
  };
  const double prong_half_length = (kNeckFrontZ - kProngTipZ) / 2;
  const Part parts[4] = {
      {"charger_body",
       {kBodyHalfX, kBodyHalfY, (kBodyBackZ - body_front) / 2},
       {0, 0, (kBodyBackZ + body_front) / 2},
       kChargerBlack},
      {"charger_neck",
       {0.01, 0.02, (body_front - kNeckFrontZ) / 2},
       {0, 0, (body_front + kNeckFrontZ) / 2},
       kChargerBlack},
      {"charger_prong1",
       {kProngHalf, kProngHalf, prong_half_length},
       {0, kProngY[0], kNeckFrontZ - prong_half_length},
       kProngMetal},
      {"charger_prong2",
       {kProngHalf, kProngHalf, prong_half_length},
       {0, kProngY[1], kNeckFrontZ - prong_half_length},
       kProngMetal},
  };
  double volume = 0.0;
  for (const Part& p : parts) volume += 8 * p.half.prod();
  for (const Part& p : parts) {
    const double mass = (kChargerMass - 2 * kFootMass) * 8 * p.half.prod() / volume;
    sim::Geom g = Box({.name = p.name, .half = p.half, .pos = p.at, .rgba = p.rgba, .mass = mass});
    g.solref = kChargerSolref;
    g.solimp = kChargerSolimp;
    g.priority = 1;
    charger.geoms.push_back(g);
  }
  // What it lies on: two hidden capsules along the edges of its +y side, inside that side's
  // outline and reaching kFootBelow past it (see the header).
  const double foot_half_length = (kBodyBackZ - body_front) / 2 - kFootRadius;
  for (int k = 0; k < 2; ++k) {
    sim::Geom foot =
        CollisionOnly(Capsule({.name = "charger_foot" + std::to_string(k + 1),
                               .radius = kFootRadius,
                               .half_length = foot_half_length,
                               .pos = {(k == 0 ? -1 : 1) * (kBodyHalfX - kFootRadius),
                                       kBodyHalfY + kFootBelow - kFootRadius, (kBodyBackZ + body_front) / 2},
                               .rgba = kChargerBlack,
                               .mass = kFootMass}));
    foot.solref = kChargerSolref;
    foot.solimp = kChargerSolimp;
    foot.priority = 1;
    charger.geoms.push_back(foot);
  }
  if (prong_detectors) {
    for (int k = 0; k < 2; ++k) {
      sim::Body detector;
      detector.name = "detector" + std::to_string(k + 1);
      detector.pos = sim::Vec3(0, kProngY[k], kDetectorZ);
      sim::Geom sphere = CollisionOnly(Sphere({.name = detector.name, .radius = kDetectorRadius, .mass = 0.0}));
      sphere.contype = kDetectorOnly;
      sphere.conaffinity = 0;
      detector.geoms.push_back(sphere);
      charger.children.push_back(detector);
    }
  }
  return charger;
}

Volume HoleSensor(int hole) {
  return Volume{.body = "task_base",
                .centre = sim::Vec3(kSensorX, kSensorY[hole], kHoleZ),
                .half_extents = sim::Vec3::Constant(kSensorHalf)};
}

}  // namespace mjbench::tasks::parts
