// put_groceries_in_cupboard: take the named grocery from the nine on the table and put it on the
// bottom shelf of the wall cupboard beside them. RLBench's put_groceries_in_cupboard task
// (rlbench/tasks/put_groceries_in_cupboard.py in RLBench's repository; the PerAct fork's is the
// same).
//
// Nine variations, one per grocery in RLBench's order: crackers, chocolate jello, strawberry jello,
// soup, tuna, spam, coffee, mustard, sugar. Success: the grocery detected in the `success` volume
// inside the cupboard and nothing grasped (RLBench: DetectedCondition(item, success) +
// NothingGrasped). All nine groceries are dropped into the groceries' boundary at every reset, any
// yaw, at least 0.1 m apart (RLBench's SpawnBoundary.sample(min_distance=0.1)); the task base turns
// by up to 1 rad either way (the task's base_rotation_bounds).
//
// RLBench's scene file could not be read (over 4 MiB, it is left out of the repository snapshots
// that were available), so what the Python file does not say is ours, marked "invented":
// - The groceries are the YCB object set's (RLBench's models are YCB's, and named after them),
//   made of boxes and cylinders at YCB's published sizes and masses (Calli et al. 2015): 003
//   cracker box 60 x 158 x 210 mm, 0.411 kg; 008 pudding box (chocolate jello) 35 x 110 x 89 mm,
//   0.187 kg; 009 gelatin box (strawberry jello) 28 x 85 x 73 mm, 0.097 kg; 005 tomato soup can
//   66 x 101 mm, 0.349 kg; 007 tuna fish can 85 x 33 mm, 0.171 kg; 010 potted meat can (spam)
//   50 x 97 x 82 mm, 0.370 kg; 006 mustard bottle 58 x 95 x 190 mm (a body 150 mm tall, a
//   shoulder and a cap), 0.603 kg; 004 sugar box 38 x 89 x 175 mm, 0.514 kg. The boxes stand on
//   their smallest face (as YCB photographs them), the cans upright; plain colours after their
//   labels. Whether RLBench scales its models is unknown.
// - Except the coffee: YCB's 002 master chef can is 102 mm across and 139 mm tall, wider than the
//   Panda's 8 cm opening every way, and a grasp across a chord slips (the fingers would meet its
//   side 45 degrees off their closing direction, at the edge of the friction cone). RLBench's
//   expert takes it with the same hand, so its model must be narrower where it is held; ours is
//   YCB's can scaled by 0.7 (71 x 97 mm, 0.142 kg at the same density). The 0.7 is ours.
// - The cupboard (invented): a wall cupboard floating above the table to the left of the
//   groceries (seen from the robot), level with their far half, open towards the robot, of 18 mm
//   boards, static: 0.40 m wide and 0.28 m deep inside; its bottom compartment 0.38 m tall, its
//   floor (the bottom shelf) 0.25 m above the table; a top compartment 0.12 m tall. Code written
//   against RLBench's task counts an item above world z 1.0 (0.25 m over RLBench's table) as in
//   the cupboard. Behind the groceries instead, it hid them and the robot from the front camera.
//   The success volume is the bottom compartment inside its boards ("move the %s to the bottom
//   shelf").
// - The groceries' boundary (invented): 0.44 x 0.64 m; the cupboard hangs over its far left corner.
//
// The expert follows RLBench's waypoints as far as the Python file and code written against it
// show them (waypoint1 moved to the grocery's grasp point; waypoint3 "just outside" the cupboard
// and waypoint4 on its lower shelf, with the tool's z into the cupboard and its x down): above the
// grasp (waypoint0), down to it and close (waypoint1), back up (waypoint2), before the cupboard's
// middle, the grocery's far side 3 cm before the front (waypoint3), onto the bottom shelf, its near
// side 3 cm inside the front, where it lets go 5 mm above the shelf (waypoint4), and back out
// (waypoint5). Six keyframes. The three tall boxes (crackers, mustard, sugar) are taken from the
// side near their top (the tool 2 cm below it, 2.5 cm past the near end), the fingers across their
// thickness, and go in upright with the hand level; the others from above, 2 cm below their top:
// the boxes across their thickness, the soup and coffee cans across their diameter, the tuna can
// (33 mm tall) across a chord 31 mm off its axis, where the open fingers clear it; they go in from
// above (the bottom compartment is tall enough for the hand and wrist over them). Of the grasps
// (the box's two ends, or the hand turned every 15 degrees about a can; for a side grasp the hand
// either way up), the expert takes the one that turns the grocery least on its way into the
// cupboard among those whose hand and wrist keep 1 cm off the other groceries, whose wrist stays
// in range, and whose keyframes the arm reaches one from the other as the planner will move it: by
// IK from where it is, and along straight lines clear of the table, the cupboard and the other
// groceries where the keyframe ignores collisions. It chooses at reset (as RLBench's
// init_episode places waypoint1); a placement with no such grasp is drawn again. The grocery goes
// in turned as it was held, at most 45 degrees from square to the front.
//
// Where this differs from RLBench, and why (besides the invented sizes above):
// - The cans stand on, and meet the other groceries with, an octagonal prism of four hidden boxes;
//   only the fingers touch their round shell: MuJoCo 2.2 gives a cylinder standing on a box a
//   single contact point, so it would rock.
// - The tuna can's shell has friction 1.5 (MuJoCo's default 1 elsewhere): held across a chord, its
//   side meets the fingers 30 degrees off their closing direction, and with the default its soft
//   contacts let it creep out from between the closing fingers (3 of 22 train episodes).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "planner/action.h"
#include "planner/collision.h"
#include "planner/ik.h"
#include "planner/motion.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/hand.h"
#include "tasks/parts/reach.h"
#include "tasks/parts/spawn_boundary.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;
using parts::CollisionOnly;
using parts::Cylinder;
using parts::VisualOnly;

// ---------------------------------------------------------------- groceries
enum class Shape { kBox, kCan, kBottle };

constexpr sim::Rgba kTinLid = {0.72, 0.72, 0.74, 1};

// A grocery's body has its origin at the middle of its bottom face. Boxes are `size` along their
// x (the thickness the fingers close across), y and z (height); cans are size.x() across.
struct Grocery {
  const char* name;   // RLBench's shape name
  const char* words;  // how the instructions name it (RLBench's GROCERY_NAMES)
  Shape shape;
  sim::Vec3 size;
  double mass;
  sim::Rgba body;              // the box's or the can's colour
  sim::Rgba label;             // a label panel on the boxes' broad faces; the cans' upper band; the bottle's cap
  sim::Rgba lid = kTinLid;     // the cans' lids
  double grip_friction = 1.0;  // the cans' shells, where the fingers hold them (MuJoCo's default elsewhere)
};

// The tall boxes are taken from the side near their top; the others from above.
bool FromSide(const Grocery& g) { return g.size.z() > 0.15; }

constexpr sim::Rgba kCrackerRed = {0.80, 0.12, 0.10, 1}, kCrackerYellow = {0.98, 0.80, 0.15, 1};
constexpr sim::Rgba kChocolate = {0.40, 0.23, 0.12, 1}, kChocolateLabel = {0.90, 0.82, 0.66, 1};
constexpr sim::Rgba kStrawberry = {0.86, 0.16, 0.26, 1}, kStrawberryLabel = {0.98, 0.90, 0.92, 1};
constexpr sim::Rgba kSoupWhite = {0.95, 0.94, 0.90, 1}, kSoupRed = {0.78, 0.08, 0.10, 1};
constexpr sim::Rgba kTunaLabel = {0.30, 0.52, 0.78, 1}, kTunaGold = {0.86, 0.72, 0.36, 1};
constexpr sim::Rgba kSpamBlue = {0.10, 0.22, 0.55, 1}, kSpamYellow = {0.98, 0.82, 0.16, 1};
constexpr sim::Rgba kCoffeeBlue = {0.10, 0.20, 0.48, 1}, kCoffeeLid = {0.14, 0.14, 0.16, 1};
constexpr sim::Rgba kMustardYellow = {0.98, 0.80, 0.08, 1}, kMustardCap = {0.85, 0.15, 0.10, 1};
constexpr sim::Rgba kSugarYellow = {0.96, 0.86, 0.36, 1}, kSugarWhite = {0.97, 0.97, 0.95, 1};

// The tuna can's shell, held across a chord (see the top comment).
constexpr double kTunaFriction = 1.5;
// The coffee can: YCB's 002 master chef can scaled down to fit the hand (see the top comment).
constexpr double kCoffeeScale = 0.7;

const Grocery kGroceries[] = {
    {"crackers", "crackers", Shape::kBox, {0.060, 0.158, 0.210}, 0.411, kCrackerRed, kCrackerYellow},
    {"chocolate_jello", "chocolate jello", Shape::kBox, {0.035, 0.110, 0.089}, 0.187, kChocolate, kChocolateLabel},
    {"strawberry_jello", "strawberry jello", Shape::kBox, {0.028, 0.085, 0.073}, 0.097, kStrawberry, kStrawberryLabel},
    {"soup", "soup", Shape::kCan, {0.066, 0.066, 0.101}, 0.349, kSoupWhite, kSoupRed},
    {"tuna", "tuna", Shape::kCan, {0.085, 0.085, 0.033}, 0.171, kTunaLabel, kTunaGold, kTinLid, kTunaFriction},
    {"spam", "spam", Shape::kBox, {0.050, 0.097, 0.082}, 0.370, kSpamBlue, kSpamYellow},
    {"coffee",
     "coffee",
     Shape::kCan,
     {kCoffeeScale * 0.102, kCoffeeScale * 0.102, kCoffeeScale * 0.139},
     0.414 * kCoffeeScale* kCoffeeScale* kCoffeeScale,
     kCoffeeBlue,
     kCoffeeBlue,
     kCoffeeLid},
    {"mustard", "mustard", Shape::kBottle, {0.058, 0.095, 0.190}, 0.603, kMustardYellow, kMustardCap},
    {"sugar", "sugar", Shape::kBox, {0.038, 0.089, 0.175}, 0.514, kSugarYellow, kSugarWhite},
};
constexpr int kGroceryCount = 9;
constexpr int kTuna = 4;

// The mustard bottle: a body box, a narrower shoulder and the cap on top.
constexpr double kMustardBodyHeight = 0.150;
const sim::Vec3 kMustardShoulderHalf(0.021, 0.030, 0.010);
const sim::Vec3 kMustardCapHalf(0.012, 0.012, 0.010);

// The groceries' boundary (invented), in the task base's frame.
const Eigen::Vector2d kBoundaryCentre(-0.02, -0.10), kBoundaryHalf(0.22, 0.32);
constexpr double kMinDistance = 0.1;

// ---------------------------------------------------------------- the cupboard (invented)
// The cupboard's frame: the middle of its open front at the table's height, in the task base's
// frame; it opens towards -x (the robot).
const sim::Vec3 kCupboardAt(0.10, 0.32, 0.0);
constexpr double kBoard = 0.018;                           // every board's thickness
constexpr double kInsideDepth = 0.28;                      // front to the back board
constexpr double kInsideHalfWidth = 0.20;                  // between the side boards
constexpr double kFloor = 0.25;                            // the bottom shelf's top, above the table
constexpr double kBottomInside = 0.38;                     // the bottom compartment's height
constexpr double kTopInside = 0.12;                        // the top compartment's height
constexpr double kShelf = kFloor + kBottomInside;          // the middle shelf's underside
constexpr double kCeiling = kShelf + kBoard + kTopInside;  // the top board's underside
constexpr sim::Rgba kCupboardWhite = {0.90, 0.89, 0.86, 1};
constexpr sim::Rgba kCupboardEdge = {0.78, 0.76, 0.72, 1};

// RLBench's `success` sensor: the bottom compartment inside its boards.
Volume SuccessVolume() {
  return Volume{"cupboard", sim::Vec3(kInsideDepth / 2, 0.0, kFloor + kBottomInside / 2),
                sim::Vec3(kInsideDepth / 2, kInsideHalfWidth, kBottomInside / 2)};
}

// ---------------------------------------------------------------- the expert's numbers
// From the side (the tall boxes): the tool point this far below the top of the part held (the
// mustard's body, under its shoulder and cap), and this far past the near face (the fingertips
// 3.8 cm into the box; the hand, 3.45 cm behind the tool point, 1 cm before the face).
constexpr double kSideBelowTop = 0.02;
constexpr double kIntoBox = 0.025;
// From above: the tool point this far below the top (the fingertips 3.3 cm down the sides).
constexpr double kTopBelowTop = 0.02;
// The tuna from above: the tool point above its bottom (the fingertips 9 mm above the table) and
// the chord's distance from its axis, along the tool's x.
constexpr double kTunaGraspHeight = 0.022;
constexpr double kTunaChord = 0.031;
constexpr double kOverFloor = 0.03;      // the grocery's bottom over the shelf while carried in
constexpr double kOutside = 0.03;        // its far side this far before the front at waypoint3
constexpr double kInside = 0.03;         // its near side this far inside the front at waypoint4
constexpr double kReleaseGap = 0.005;    // let go this far above the shelf
constexpr double kMaxTurnIn = M_PI / 4;  // the grocery's turn from square to the front, going in
constexpr double kClearance = 0.01;      // the hand's and wrist's way kept this far from other groceries
// Joint 7's range is about +-2.9 rad; grasps from above keep its estimate inside this.
constexpr double kWristLimit = 2.6;

const Grocery& Item(int i) { return kGroceries[i]; }
double Height(const Grocery& g) { return g.size.z(); }
double Radius(const Grocery& g) { return g.size.x() / 2; }
// The top of the part a side grasp holds: the mustard's body, else the whole box.
double GripTop(const Grocery& g) { return g.shape == Shape::kBottle ? kMustardBodyHeight : Height(g); }
bool Round(const Grocery& g) { return g.shape == Shape::kCan; }

// A geom only the robot touches: the cans' round shell, which the fingers hold.
sim::Geom RobotOnly(sim::Geom geom) {
  geom.contype = 0;
  geom.conaffinity = sim::contact::kRobot;
  return geom;
}

sim::Body MakeGrocery(const Grocery& g) {
  sim::Body b;
  b.name = g.name;
  b.joints.push_back(sim::FreeJoint(std::string(g.name) + "_free"));
  const std::string n = g.name;
  const double h = Height(g);
  if (g.shape == Shape::kBox) {
    const sim::Vec3 half = g.size / 2;
    b.geoms.push_back(Box({.name = n + "_box", .half = half, .pos = {0, 0, half.z()}, .rgba = g.body, .mass = g.mass}));
    // A label on each broad face, only seen.
    for (int side = -1; side <= 1; side += 2) {
      b.geoms.push_back(VisualOnly(Box({.name = n + "_label" + (side < 0 ? "0" : "1"),
                                        .half = {0.0005, 0.8 * half.y(), 0.35 * half.z()},
                                        .pos = {side * (half.x() + 0.0005), 0, 1.1 * half.z()},
                                        .rgba = g.label})));
    }
  } else if (g.shape == Shape::kBottle) {
    const sim::Vec3 half(g.size.x() / 2, g.size.y() / 2, kMustardBodyHeight / 2);
    const double cap_mass = 0.02, shoulder_mass = 0.04;
    b.geoms.push_back(Box({.name = n + "_body",
                           .half = half,
                           .pos = {0, 0, half.z()},
                           .rgba = g.body,
                           .mass = g.mass - cap_mass - shoulder_mass}));
    b.geoms.push_back(Box({.name = n + "_shoulder",
                           .half = kMustardShoulderHalf,
                           .pos = {0, 0, kMustardBodyHeight + kMustardShoulderHalf.z()},
                           .rgba = g.body,
                           .mass = shoulder_mass}));
    b.geoms.push_back(Box({.name = n + "_cap",
                           .half = kMustardCapHalf,
                           .pos = {0, 0, h - kMustardCapHalf.z()},
                           .rgba = g.label,
                           .mass = cap_mass}));
  } else {
    // A can: the round shell the fingers hold, the label's upper band and the lids, seen; the
    // octagonal prism it stands on and meets the other groceries with, hidden.
    const double r = Radius(g);
    const double band = g.label == g.body ? 0.0 : 0.5 * h;
    const double prism_mass = 0.001;
    b.geoms.push_back(RobotOnly(Cylinder({.name = n + "_shell",
                                          .radius = r,
                                          .half_length = h / 2,
                                          .pos = {0, 0, h / 2},
                                          .rgba = g.body,
                                          .mass = g.mass - 4 * prism_mass})));
    b.geoms.back().friction.x() = g.grip_friction;
    if (band > 0) {
      b.geoms.push_back(VisualOnly(Cylinder({.name = n + "_band",
                                             .radius = r + 0.0005,
                                             .half_length = band / 2,
                                             .pos = {0, 0, h - band / 2},
                                             .rgba = g.label})));
    }
    for (int end = 0; end < 2; ++end) {
      b.geoms.push_back(VisualOnly(Cylinder({.name = n + "_lid" + std::to_string(end),
                                             .radius = r - 0.002,
                                             .half_length = 0.0005,
                                             .pos = {0, 0, end == 0 ? -0.0005 : h + 0.0005},
                                             .rgba = g.lid})));
    }
    const double apothem = r * std::cos(M_PI / 8), half_side = r * std::sin(M_PI / 8);
    for (int k = 0; k < 4; ++k) {
      b.geoms.push_back(CollisionOnly(Box({.name = n + "_prism" + std::to_string(k),
                                           .half = {apothem, half_side, h / 2},
                                           .pos = {0, 0, h / 2},
                                           .quat = parts::Yaw(k * M_PI / 4),
                                           .rgba = g.body,
                                           .mass = prism_mass})));
    }
  }
  return b;
}

// Half sizes of a grocery's footprint along its x and y, for the boundary.
Eigen::Vector2d Footprint(const Grocery& g) { return Eigen::Vector2d(g.size.x() / 2, g.size.y() / 2); }

// ---------------------------------------------------------------- keeping the hand off the others
// A rectangle on the table: centre, unit direction of its first axis, half sizes along its axes,
// and the height its obstacle rises to (or, for the hand's parts, from).
struct Patch {
  Eigen::Vector2d centre, axis, half;
  double z = 0.0;
};

Eigen::Vector2d Flat(const sim::Vec3& v) { return Eigen::Vector2d(v.x(), v.y()); }

// How far apart two rectangles are (negative: they overlap by about that much), by the separating
// axis test on their four axes.
double Gap(const Patch& a, const Patch& b) {
  double gap = -std::numeric_limits<double>::infinity();
  const Eigen::Vector2d d = b.centre - a.centre;
  for (const Patch* p : {&a, &b}) {
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d axis = k == 0 ? p->axis : Eigen::Vector2d(-p->axis.y(), p->axis.x());
      auto extent = [&axis](const Patch& q) {
        const Eigen::Vector2d u = q.axis, v(-q.axis.y(), q.axis.x());
        return q.half.x() * std::abs(u.dot(axis)) + q.half.y() * std::abs(v.dot(axis));
      };
      gap = std::max(gap, std::abs(d.dot(axis)) - extent(a) - extent(b));
    }
  }
  return gap;
}

// The other groceries' footprints as they stand now, with their heights.
std::vector<Patch> Others(const Episode& e, int target) {
  std::vector<Patch> others;
  for (int i = 0; i < kGroceryCount; ++i) {
    if (i == target) continue;
    const sim::Pose p = e.BodyPose(Item(i).name);
    const sim::Vec3 x = p.orientation * sim::Vec3::UnitX();
    Patch o{Flat(p.position), Eigen::Vector2d(x.x(), x.y()).normalized(), Footprint(Item(i))};
    o.z = p.position.z() - sim::TableGeometry::kTopZ + Height(Item(i));
    others.push_back(o);
  }
  return others;
}

// How far the parts of the hand and arm stay from the other groceries (negative: they would hit
// one); a part passes over a grocery lower than its underside.
double Clearance(const std::vector<Patch>& parts, const std::vector<Patch>& others) {
  double clearance = std::numeric_limits<double>::infinity();
  for (const Patch& part : parts) {
    for (const Patch& o : others) {
      if (o.z <= part.z) continue;
      clearance = std::min(clearance, Gap(part, o));
    }
  }
  return clearance;
}

// What a side grasp's hand and wrist cover as they come straight down to the grasp's tool point `t`,
// held `hold` above the table, in the approach direction `a` (horizontal, unit): the fingers and
// the wrist behind them (5.5 cm around the tool's axis, to 0.24 m behind it) and the hand's 0.2 m
// wide body.
std::vector<Patch> SideSweep(const Eigen::Vector2d& t, const Eigen::Vector2d& a, double hold) {
  auto along = [&](double from, double to, double half_across, double z) {
    return Patch{t + a * (from + to) / 2, a, Eigen::Vector2d((to - from) / 2, half_across), z};
  };
  return {
      along(-0.24, 0.013, 0.055, hold - 0.055),
      along(-0.08, -0.0345, parts::kHandHalfWidth, hold - 0.0225),
  };
}

// What a top-down grasp's hand covers going straight down to the tool point `t` (held `hold` above
// the table) with its opening along `across`: the fingers, the hand's body above them and the
// wrist above that.
std::vector<Patch> TopSweep(const Eigen::Vector2d& t, const Eigen::Vector2d& across, double hold) {
  const Eigen::Vector2d x(-across.y(), across.x());
  return {
      Patch{t, x, Eigen::Vector2d(0.01, 0.052), hold - parts::kToolAboveFingertips},
      Patch{t, x, Eigen::Vector2d(parts::kHandHalfDepth, parts::kHandHalfWidth), hold + 0.0345},
      Patch{t, x, Eigen::Vector2d(0.055, 0.055), hold + 0.082},
  };
}

// ---------------------------------------------------------------- the grasp
Eigen::Vector2d Heading(double yaw) { return Eigen::Vector2d(std::cos(yaw), std::sin(yaw)); }
double YawOf(const Eigen::Vector2d& v) { return std::atan2(v.y(), v.x()); }
double Angle(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return std::acos(std::clamp(a.dot(b), -1.0, 1.0)); }

// A side grasp: the tool's z along the horizontal `a`, its x down (or, flipped, up), the fingers
// opening across.
sim::Quat SideGrasp(const Eigen::Vector2d& a, bool flipped) {
  const double s = flipped ? -1.0 : 1.0;
  return parts::FromAxes({0, 0, -s}, {-s * a.y(), s * a.x(), 0}, {a.x(), a.y(), 0});
}

// The direction into the cupboard, square to its front.
Eigen::Vector2d Into(const Episode& e) { return Flat(e.ToWorld(sim::Quat::Identity()) * sim::Vec3::UnitX()); }

// One way to take the grocery, turned by `turn` from the grocery's x axis: a side grasp's approach
// (the tool's z), or a grasp from above's tool x.
struct Grasp {
  bool from_above = false;
  double turn = 0.0;
  bool flipped = false;   // a side grasp with the tool's x up, the hand turned over
  sim::Vec3 at;           // the tool point
  Eigen::Vector2d along;  // the direction `turn` gives
  double hold = 0.0;      // the tool point above the grocery's bottom
  double ahead = 0.0;     // how far the grocery reaches past the tool point along `along`
  double behind = 0.0;    // and before it
  double across = 0.0;    // and to either side
};

// The grasp of the grocery, as it stands now, turned by `turn`. The tall boxes are held from the
// side across their thickness, near their top, and approached along their width (turn +-pi/2),
// the hand either way up; the others from above: the boxes across their thickness (turn +-pi/2),
// the cans across their diameter and the tuna across a chord (any turn).
Grasp MakeGrasp(const Episode& e, int target, double turn, bool flipped) {
  const Grocery& g = Item(target);
  const sim::Pose pose = e.BodyPose(g.name);
  const sim::Vec3 x = pose.orientation * sim::Vec3::UnitX();
  Grasp p;
  p.turn = turn;
  p.flipped = flipped;
  p.along = Heading(std::atan2(x.y(), x.x()) + turn);
  p.across = Round(g) ? Radius(g) : g.size.x() / 2;
  Eigen::Vector2d t = Flat(pose.position);
  if (FromSide(g)) {
    p.hold = GripTop(g) - kSideBelowTop;
    p.behind = kIntoBox;
    p.ahead = g.size.y() - kIntoBox;
    t += p.along * (kIntoBox - g.size.y() / 2);
  } else {
    p.from_above = true;
    const double chord = target == kTuna ? kTunaChord : 0.0;  // the grocery's centre past the tool point
    const double half = Round(g) ? Radius(g) : g.size.y() / 2;
    p.hold = target == kTuna ? kTunaGraspHeight : Height(g) - kTopBelowTop;
    p.ahead = half + chord;
    p.behind = half - chord;
    t -= p.along * chord;
  }
  p.at = sim::Vec3(t.x(), t.y(), pose.position.z() + p.hold);
  return p;
}

// TopDownGrasp's yaw for a grasp from above (its x is -(cos yaw, sin yaw)).
double TopYaw(const Grasp& p) { return YawOf(-p.along); }

// The keyframes for a grasp: above it (waypoint0), down to it (waypoint1), back up (waypoint2),
// before the cupboard's middle (waypoint3), on the bottom shelf where the hand lets go
// (waypoint4), back out (waypoint5).
std::vector<planner::KeyframeAction> Keyframes(const Episode& e, const Grasp& p) {
  // The grocery goes in turned from square to the front as it was grasped, by at most
  // kMaxTurnIn: the arm then turns it less on the way.
  const Eigen::Vector2d in = Into(e);
  const double turn =
      std::clamp(std::atan2(in.x() * p.along.y() - in.y() * p.along.x(), in.dot(p.along)), -kMaxTurnIn, kMaxTurnIn);
  const Eigen::Vector2d heading = Heading(YawOf(in) + turn);
  // How far the grocery then reaches into the cupboard past the tool point, and out before it.
  const double c = std::cos(turn), s = std::abs(std::sin(turn));
  const double ahead = p.ahead * c + p.across * s, behind = p.behind * c + p.across * s;
  const Eigen::Vector2d front = Flat(e.ToWorld(kCupboardAt));
  const double table = sim::TableGeometry::kTopZ;
  const double carry_z = table + kFloor + kOverFloor + p.hold;
  const double release_z = table + kFloor + kReleaseGap + p.hold;
  const Eigen::Vector2d outside = front - in * (kOutside + ahead);
  const Eigen::Vector2d inside = front + in * (kInside + behind);
  const sim::Quat pick = p.from_above ? TopDownGrasp(TopYaw(p)) : SideGrasp(p.along, p.flipped);
  const sim::Quat place = p.from_above ? TopDownGrasp(YawOf(-heading)) : SideGrasp(heading, p.flipped);
  const sim::Vec3 above(p.at.x(), p.at.y(), carry_z);
  return {
      Keyframe(above, pick, true),                                                // waypoint0
      Keyframe(p.at, pick, false, true),                                          // waypoint1
      Keyframe(above, pick, false, true),                                         // waypoint2
      Keyframe({outside.x(), outside.y(), carry_z}, place, false),                // waypoint3
      Keyframe({inside.x(), inside.y(), release_z}, place, true, true),           // waypoint4
      Keyframe({outside.x(), outside.y(), release_z + 0.01}, place, true, true),  // waypoint5
  };
}

// Whether the arm, starting where it stands, reaches every keyframe from the one before it as the
// planner will move it: to a keyframe that minds collisions by IK from where it is, to a
// collision-free solution (the planner then plans a path there; its random restarts, whose draws
// the expert cannot know, are not counted on); to one that ignores them along the tool's straight
// line (RLBench's linear path), which must keep the arm off the table, the cupboard and the other
// groceries.
bool ArmFollows(const Episode& e, int target, const std::vector<planner::KeyframeAction>& keys) {
  planner::IkSolver ik(e.scene());
  planner::FclCollisionChecker everything(e.scene()), all_but_target(e.scene());
  everything.SetWorld(e.sim().data());
  planner::CollisionQuery query;
  query.ignored_bodies = {e.scene().BodyId(Item(target).name)};
  all_but_target.SetWorld(e.sim().data(), query);
  const planner::IkOptions options;
  Eigen::VectorXd q = e.sim().ArmPositions();
  for (const planner::KeyframeAction& k : keys) {
    const sim::Pose pose{k.position, k.orientation};
    if (k.ignore_collisions) {
      const std::vector<Eigen::VectorXd> line =
          planner::LinearToolPath(ik, q, pose, planner::ActionOptions().linear_steps, options);
      if (line.empty()) return false;
      for (size_t i = 0; i < line.size(); i += 5)
        if (!all_but_target.IsCollisionFree(line[i])) return false;
      q = line.back();
      if (!all_but_target.IsCollisionFree(q)) return false;
    } else {
      if (!ik.SolveFrom(pose, q, options) || !everything.IsCollisionFree(q)) return false;
    }
  }
  return true;
}

// The grasp the expert takes: of those whose hand keeps off the other groceries (and, from above,
// whose wrist stays in range), the one that turns the grocery least on its way into the cupboard
// and that the arm can follow; none: throws PlacementError.
Grasp ChooseGrasp(const Episode& e) {
  const int target = e.variation();
  const Grocery& g = Item(target);
  std::vector<std::pair<double, bool>> options;  // turn, flipped
  if (Round(g)) {
    for (int k = -12; k < 12; ++k) options.emplace_back(k * M_PI / 12, false);
  } else {
    for (double turn : {M_PI / 2, -M_PI / 2}) {
      options.emplace_back(turn, false);
      if (FromSide(g)) options.emplace_back(turn, true);
    }
  }
  const std::vector<Patch> others = Others(e, target);
  std::vector<Grasp> grasps;
  for (const auto& [turn, flipped] : options) {
    const Grasp p = MakeGrasp(e, target, turn, flipped);
    const Eigen::Vector2d t = Flat(p.at);
    if (p.from_above) {
      const Eigen::Vector2d opening(p.along.y(), -p.along.x());  // TopDownGrasp's y
      if (Clearance(TopSweep(t, opening, p.hold), others) < kClearance) continue;
      if (std::abs(parts::WristEstimate(e, p.at, TopYaw(p))) > kWristLimit) continue;
    } else if (Clearance(SideSweep(t, p.along, p.hold), others) < kClearance) {
      continue;
    }
    grasps.push_back(p);
  }
  const Eigen::Vector2d in = Into(e);
  std::stable_sort(grasps.begin(), grasps.end(),
                   [&in](const Grasp& a, const Grasp& b) { return Angle(a.along, in) < Angle(b.along, in); });
  for (const Grasp& p : grasps)
    if (ArmFollows(e, target, Keyframes(e, p))) return p;
  throw PlacementError(std::string("no grasp of the ") + g.words +
                       " keeps the hand off the other groceries and lets the arm follow its keyframes");
}

class PutGroceriesInCupboard : public Task {
 public:
  std::string name() const override { return "put_groceries_in_cupboard"; }
  int variation_count() const override { return kGroceryCount; }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string g = kGroceries[variation].words;
    return {"put the " + g + " in the cupboard", "pick up the " + g + " and place it in the cupboard",
            "move the " + g + " to the bottom shelf", "put away the " + g + " in the cupboard"};
  }

  std::pair<double, double> base_rotation_bounds() const override { return {-1.0, 1.0}; }
  // The task base, where the groceries and the cupboard stay within the arm's comfortable reach.
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.20, -0.15, sim::TableGeometry::kTopZ), sim::Vec3(0.30, 0.05, sim::TableGeometry::kTopZ)};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    sim::Body cupboard;
    cupboard.name = "cupboard";
    cupboard.pos = kCupboardAt;
    const double back = kInsideDepth;
    const double outer_half_width = kInsideHalfWidth + kBoard;
    const double bottom = kFloor - kBoard, top = kCeiling + kBoard;
    auto board = [&](const std::string& name, const sim::Vec3& lo, const sim::Vec3& hi) {
      cupboard.geoms.push_back(
          Box({.name = name, .half = (hi - lo) / 2, .pos = (hi + lo) / 2, .rgba = kCupboardWhite}));
    };
    board("cupboard_bottom", {0, -outer_half_width, bottom}, {back, outer_half_width, kFloor});
    board("cupboard_shelf", {0, -kInsideHalfWidth, kShelf}, {back, kInsideHalfWidth, kShelf + kBoard});
    board("cupboard_top", {0, -outer_half_width, kCeiling}, {back, outer_half_width, top});
    board("cupboard_back", {back, -outer_half_width, bottom}, {back + kBoard, outer_half_width, top});
    board("cupboard_side_right", {0, -outer_half_width, kFloor}, {back, -kInsideHalfWidth, kCeiling});
    board("cupboard_side_left", {0, kInsideHalfWidth, kFloor}, {back, outer_half_width, kCeiling});
    // The boards' front edges, a shade darker, only seen.
    const std::pair<const char*, double> edges[] = {{"cupboard_bottom_edge", kFloor - kBoard / 2},
                                                    {"cupboard_shelf_edge", kShelf + kBoard / 2}};
    for (const auto& [name, z] : edges) {
      cupboard.geoms.push_back(VisualOnly(Box({.name = name,
                                               .half = {0.0005, kInsideHalfWidth, kBoard / 2},
                                               .pos = {-0.0005, 0, z},
                                               .rgba = kCupboardEdge})));
    }
    base.children.push_back(cupboard);

    // Every episode places the groceries; compiled, they stand apart on a 3 x 3 grid (all at one
    // place they would overlap, more contacts than MuJoCo's buffer holds).
    for (int i = 0; i < kGroceryCount; ++i) {
      sim::Body grocery = MakeGrocery(Item(i));
      grocery.pos = sim::Vec3(0.3 + 0.2 * (i % 3), -0.5 + 0.2 * (i / 3), sim::TableGeometry::kTopZ + parts::kRestGap);
      builder.AddBody(grocery);
      builder.AddGraspable(Item(i).name);
    }
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    parts::SpawnBoundary boundary(kBoundaryCentre, kBoundaryHalf);
    sim::Vec3 target;
    for (int i = 0; i < kGroceryCount; ++i) {
      const parts::SpawnBoundary::Placement at = boundary.Place(rng, Footprint(Item(i)), kMinDistance);
      const sim::Vec3 p = e.ToWorld(sim::Vec3(at.position.x(), at.position.y(), parts::kRestGap));
      e.PlaceFree(Item(i).name, p, e.ToWorld(parts::Yaw(at.yaw)));
      if (i == e.variation()) target = p;
    }
    // The grocery and the cupboard's front where the arm works comfortably, then the grasp (as
    // RLBench's init_episode moves waypoint1 to the grocery's grasp point).
    parts::RequireReach(e, target);
    parts::RequireReach(e, e.ToWorld(kCupboardAt + sim::Vec3(kInside, 0, kFloor)));
    e.sim().Forward();
    const Grasp grasp = ChooseGrasp(e);
    e.value["grasp_turn"] = grasp.turn;
    e.choice["grasp_flipped"] = grasp.flipped;
  }

  ConditionPtr Success(const Episode& e) const override {
    return AllOf({Detected(kGroceries[e.variation()].name, SuccessVolume()), NothingGrasped()});
  }

  // The chosen grasp, from where the grocery stands now.
  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    return Keyframes(e, MakeGrasp(e, e.variation(), e.value.at("grasp_turn"), e.choice.at("grasp_flipped") != 0));
  }
};

}  // namespace

std::unique_ptr<Task> Make_put_groceries_in_cupboard() { return std::make_unique<PutGroceriesInCupboard>(); }

}  // namespace mjbench::tasks
