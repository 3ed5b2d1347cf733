// insert_onto_square_peg: put the square ring onto the pillar (spoke) of the named colour; the
// other two pillars have other colours. RLBench's insert_onto_square_peg
// (rlbench/tasks/insert_onto_square_peg.py in RLBench's repository; the PerAct fork's is the same).
//
// Success: the ring is detected in all four of the boxes around the chosen pillar's foot
// (RLBench: ConditionSet([DetectedCondition(square_ring, success_detector%d) for 0..3]); no
// NothingGrasped). RLBench moves its `success_centre` dummy, which carries the four detectors, under
// the chosen pillar; here the detectors are fixed to that pillar with the file's offsets from the
// dummy. Each is 0.04 x 0.01 m across and 0.05 m tall from the top of the table (the base plate is
// 0.02 m thick, so they reach 3 cm above it); two lie across +-y, 2 cm (and, as in the file, 2.3
// cm on -y) from the pillar's axis, two across +-x at 2 cm, those 5 mm towards -y. Each covers one
// wall of a ring standing around the pillar, wherever the 2.5 mm clearance lets it sit; a ring lying
// anywhere else, or held 3 cm or more above the plate, is not detected by all four.
//
// Laid out as RLBench's scene file has it, in the task base's frame (any base yaw: the file's task
// does not override RLBench's default bounds): the base plate `square_base` 0.4 x 0.1 x 0.02 m at
// y = -0.075; three pillars 0.025 m square and 0.12 m tall standing on it at x = -0.125, 0, 0.125,
// one chosen per episode and coloured colors[variation], the two others two different other
// colours; the ring (`square_ring`, dynamic, 0.02 kg: four 1 cm square walls making a 5 cm square
// with a 3 cm square hole, so 2.5 mm of clearance on each side of a pillar) dropped with any yaw
// into `boundary0`, 0.4 x 0.2 m centred at y = +0.1.
//
// The expert follows the file's waypoints: above the ring (waypoint0), down to grasp it across two
// opposite walls (waypoint1, the tool over the ring's centre, so the fingers straddle the whole
// ring), up (waypoint2's height), over the chosen pillar with the ring squared to it (waypoint3),
// down onto the pillar's top (waypoint4), where it lets go; the ring slides down the pillar onto
// the plate.
//
// Where this differs from RLBench, and why:
// - The ring's walls are four boxes that do not overlap (two 5 cm, two 3 cm long); the file's four
//   5 cm boxes overlap at the corners, which in MuJoCo would double the contacts there.
// - The expert grasps with the fingertips 3 mm above the table (our tool point is 1.3 cm above the
//   fingertips) and lowers the ring until the hand's underside is just above the pillar's top: 3.4
//   cm lower than RLBench's waypoint4, so the ring starts its slide already 3.5 cm down the pillar.
//   It picks, of the grasp's equivalent turns (the ring is four-fold symmetric), the one whose
//   hand stays clear of the pillars and keeps the wrist in range at the grasp and over the pillar.
// - Contact: the ring's geoms carry a stiff solref/solimp at a higher priority (with MuJoCo's
//   defaults the gripper's squeeze pushed the pads through its 1 cm walls: 2-7 mm deep contacts and
//   rings grasped tilted; now under 0.1 mm). With the priority the ring's own friction (MuJoCo's
//   default, 1) rules its contacts with the pillars, so the pillars keep the default too: a
//   friction of 0.3 on them, once meant to keep a tilted ring from wedging, gave the same figures
//   (test 25/25, train 48/50, the same two failures, which were the launch below) because it never
//   reached a contact.
// - The ring rests on four hidden capsules under its walls, 0.3 mm below them, not on the walls'
//   boxes: resting flush on the table's or the plate's box with the stiff contacts, a wall got
//   MuJoCo 2.2's metre-deep box-box contacts at the table's far corners and launched the ring
//   while it lay waiting for the grasp (4 of the first 100 train seeds within 4 s at rest; none
//   with the capsules; the two train failures of the first version). Expert: test 25/25, train
//   50/50.
#include <algorithm>
#include <cmath>
#include <limits>

#include "tasks/colors.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/grasp.h"
#include "tasks/parts/hand.h"
#include "tasks/parts/reach.h"
#include "tasks/parts/spawn_boundary.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;
using parts::Capsule;
using parts::CollisionOnly;

// Heights are above the table (the task base's z), as in the scene file.
constexpr double kPlateTop = 0.02;
const sim::Vec3 kPlateAt(0.0, -0.075, kPlateTop / 2), kPlateHalf(0.2, 0.05, kPlateTop / 2);
// The pillars: each body's origin is on the plate, under the pillar's axis.
constexpr double kPillarX[3] = {-0.125, 0.0, 0.125};
constexpr double kPillarY = -0.075;
constexpr double kPillarHalf = 0.0125;
constexpr double kPillarHeight = 0.12;
const char* kPillars[] = {"pillar0", "pillar1", "pillar2"};

// The ring: walls 1 cm thick and 1 cm tall, 5 cm across outside.
constexpr double kRingHalf = 0.025;
constexpr double kWallHalf = 0.005;
constexpr double kRingMass = 0.02;
// What the ring rests on: under each wall, along its length, a hidden capsule that reaches this
// far below the walls (see the top comment); inside the wall's footprint, so the hole and its
// clearance are the walls' own.
constexpr double kFootRadius = 0.002;
constexpr double kFootBelow = 0.0003;
constexpr double kFootMass = 0.0005;
// The ring's contacts (they rule every pair it is in): stiff enough that the gripper's squeeze
// (20 N on a 20 g ring) presses a pad well under a millimetre into a wall; with MuJoCo's defaults
// (and the default solmix averaging with the pad's), the pads go through the 1 cm walls.
constexpr const char* kRingSolref = "0.004 1";
constexpr const char* kRingSolimp = "0.99 0.99 0.001";
const sim::Rgba kRingColor = {0.23, 0.75, 1.0, 1.0};

// success_detector0-3: centres and half sizes in the pillar body's frame (the dummy they hang
// from sits on the table under the pillar's axis, the pillar body's origin kPlateTop above it).
struct Detector {
  sim::Vec3 centre, half;
};
const Detector kDetectors[4] = {
    {{0.0, 0.020, 0.025 - kPlateTop}, {0.020, 0.005, 0.025}},
    {{0.0, -0.023, 0.025 - kPlateTop}, {0.020, 0.005, 0.025}},
    {{-0.020, -0.005, 0.025 - kPlateTop}, {0.005, 0.020, 0.025}},
    {{0.020, -0.005, 0.025 - kPlateTop}, {0.005, 0.020, 0.025}},
};

// boundary0, in the task base's frame.
const Eigen::Vector2d kBoundaryCentre(0.0, 0.1), kBoundaryHalf(0.2, 0.1);

// The expert: the tool over the ring's centre with the fingertips this far above the table when
// grasping; the approach above it; the ring's bottom this far above the pillar's top while carried;
// the hand's underside this far above the pillar's top when it lets go.
constexpr double kFingertipsAboveTable = 0.003;
constexpr double kApproach = 0.10;
constexpr double kCarryClearance = 0.03;
constexpr double kEntryClearance = 0.003;
constexpr double kReleaseClearance = 0.004;
// The hand's collision box ends this far above the tool point (assets/robots/panda/panda.urdf): a
// pillar between the open fingers reaches up to it.
constexpr double kHandBoxAboveTool = 0.0345;
// Where the arm places the ring precisely: farther out, the servos' static error reaches the 2.5 mm
// clearance.
constexpr double kMaxReach = 0.7;
// Joint 7's range is about +-2.9 rad; the expert keeps its estimate inside this.
constexpr double kWristLimit = 2.6;

double Scale(const Episode& e, const std::string& body) { return e.scene().BodyScale(e.scene().BodyId(body)); }
// The yaw of a body's x axis in the world.
double YawOf(const sim::Quat& q) {
  const sim::Vec3 x = q * sim::Vec3::UnitX();
  return std::atan2(x.y(), x.x());
}

class InsertOntoSquarePeg : public Task {
 public:
  std::string name() const override { return "insert_onto_square_peg"; }
  int variation_count() const override { return static_cast<int>(kColors.size()); }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string c = kColors[variation].name;
    return {"put the ring on the " + c + " spoke", "slide the ring onto the " + c + " colored spoke",
            "place the ring onto the " + c + " spoke"};
  }

  ColosseumObjects colosseum_objects() const override { return {{"square_ring"}, {"pillar0", "pillar1", "pillar2"}}; }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    sim::Body plate;
    plate.name = "square_base";
    plate.pos = kPlateAt;
    plate.geoms.push_back(Box({.name = "square_base", .half = kPlateHalf, .rgba = {0.49, 0.38, 0.29, 1}}));
    base.children.push_back(plate);

    for (int k = 0; k < 3; ++k) {
      sim::Body pillar;
      pillar.name = kPillars[k];
      pillar.pos = sim::Vec3(kPillarX[k], kPillarY, kPlateTop);
      pillar.geoms.push_back(Box({.name = kPillars[k],
                                  .half = {kPillarHalf, kPillarHalf, kPillarHeight / 2},
                                  .pos = {0, 0, kPillarHeight / 2},
                                  .rgba = {1, 1, 1, 1}}));  // recoloured per episode
      base.children.push_back(pillar);
    }

    sim::Body ring;
    ring.name = "square_ring";
    ring.joints.push_back(sim::FreeJoint("square_ring_free"));
    const double centre = kRingHalf - kWallHalf;  // a wall's centre from the ring's axis
    const double foot_z = -kWallHalf - kFootBelow + kFootRadius;
    const sim::Quat along_x = parts::AxisAngle(sim::Vec3::UnitY(), M_PI / 2);
    const sim::Quat along_y = parts::AxisAngle(sim::Vec3::UnitX(), M_PI / 2);
    // The two walls along y are the ring's full 5 cm, the two along x fit between them.
    struct Wall {
      const char* name;
      sim::Vec3 at, half;
      sim::Quat along;
      double half_length;
    };
    const Wall walls[4] = {
        {"px", {centre, 0, 0}, {kWallHalf, kRingHalf, kWallHalf}, along_y, kRingHalf},
        {"nx", {-centre, 0, 0}, {kWallHalf, kRingHalf, kWallHalf}, along_y, kRingHalf},
        {"py", {0, centre, 0}, {centre - kWallHalf, kWallHalf, kWallHalf}, along_x, centre - kWallHalf},
        {"ny", {0, -centre, 0}, {centre - kWallHalf, kWallHalf, kWallHalf}, along_x, centre - kWallHalf},
    };
    for (const Wall& w : walls) {
      const std::string n = std::string("square_ring_wall_") + w.name;
      // The walls share the mass by length (their half lengths add up to 8 cm).
      const double mass = (kRingMass - 4 * kFootMass) * w.half_length / 0.08;
      ring.geoms.push_back(Box({.name = n, .half = w.half, .pos = w.at, .rgba = kRingColor, .mass = mass}));
      ring.geoms.push_back(CollisionOnly(Capsule({.name = n + "_foot",
                                                  .radius = kFootRadius,
                                                  .half_length = w.half_length - kFootRadius,
                                                  .pos = {w.at.x(), w.at.y(), foot_z},
                                                  .quat = w.along,
                                                  .rgba = kRingColor,
                                                  .mass = kFootMass})));
    }
    for (sim::Geom& g : ring.geoms) {
      g.solref = kRingSolref;
      g.solimp = kRingSolimp;
      g.priority = 1;
    }
    builder.AddBody(ring);
    builder.AddGraspable("square_ring");
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    // The chosen pillar gets the variation's colour, the two others two different other colours.
    const int chosen = static_cast<int>(rng.Below(3));
    e.choice["pillar"] = chosen;
    int others[2];
    others[0] = static_cast<int>(rng.Below(kColors.size() - 1));
    others[1] = static_cast<int>(rng.Below(kColors.size() - 2));
    if (others[1] >= others[0]) ++others[1];
    for (int& c : others) {
      if (c >= e.variation()) ++c;
    }
    for (int k = 0, o = 0; k < 3; ++k) {
      e.SetBodyColor(kPillars[k], kColors[k == chosen ? e.variation() : others[o++]].rgba());
    }

    parts::SpawnBoundary boundary(kBoundaryCentre, kBoundaryHalf);
    const double s = Scale(e, "square_ring");
    const parts::SpawnBoundary::Placement at = boundary.Place(rng, Eigen::Vector2d(s * kRingHalf, s * kRingHalf));
    const sim::Vec3 p(at.position.x(), at.position.y(), s * (kWallHalf + kFootBelow) + parts::kRestGap);
    e.PlaceFree("square_ring", e.ToWorld(p), e.ToWorld(parts::Yaw(at.yaw)));
    parts::RequireReach(e, e.ToWorld(p), 0.3, kMaxReach);
    parts::RequireReach(e, e.ToWorld({kPillarX[chosen], kPillarY, kPlateTop}), 0.3, kMaxReach);
  }

  ConditionPtr Success(const Episode& e) const override {
    const std::string pillar = kPillars[e.choice.at("pillar")];
    std::vector<ConditionPtr> all;
    for (const Detector& d : kDetectors) all.push_back(Detected("square_ring", Volume{pillar, d.centre, d.half}));
    return AllOf(all);
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const double table = sim::TableGeometry::kTopZ;
    const int chosen = e.choice.at("pillar");
    const sim::Pose ring_pose = e.BodyPose("square_ring");
    const sim::Vec3 ring = ring_pose.position;
    const double ring_bottom = Scale(e, "square_ring") * (kWallHalf + kFootBelow);  // below its centre
    const sim::Pose pillar_pose = e.BodyPose(kPillars[chosen]);
    const sim::Vec3 pillar = pillar_pose.position;
    const double pillar_top = pillar.z() + Scale(e, kPillars[chosen]) * kPillarHeight;

    // The tool over the ring's centre: `hold` above it while carrying it.
    const double grasp_z = table + parts::kToolAboveFingertips + kFingertipsAboveTable;
    const double hold = grasp_z - ring.z();
    const double carry_z = pillar_top + kCarryClearance + ring_bottom + hold;
    const double entry_z = pillar_top + kEntryClearance + ring_bottom + hold;
    const double release_z = pillar_top - kHandBoxAboveTool + kReleaseClearance;

    // The grasp squares the fingers to two opposite walls: tool yaws ring + k pi/2. Over the
    // pillar the ring must be square to it: the tool turns by the ring's yaw to the pillar's,
    // modulo a quarter turn. Of these, the pair whose hands stay clear of the pillars and whose
    // wrist stays nearest the middle of its range.
    const double ring_yaw = YawOf(ring_pose.orientation);
    const double turn = std::remainder(YawOf(pillar_pose.orientation) - ring_yaw, M_PI / 2);
    std::vector<parts::Column> pillars;
    for (const char* p : kPillars) pillars.push_back({e.BodyPose(p).position, M_SQRT2 * kPillarHalf});
    std::vector<parts::Column> neighbours;
    for (int k = 0; k < 3; ++k) {
      if (k != chosen) neighbours.push_back(pillars[k]);
    }
    const sim::Vec3 over(pillar.x(), pillar.y(), release_z);
    double best = std::numeric_limits<double>::infinity(), grasp_yaw = 0.0, place_yaw = 0.0;
    for (int k = 0; k < 4; ++k) {
      const double g = parts::WrapAngle(ring_yaw + k * M_PI / 2);
      for (int j = -2; j <= 2; ++j) {
        const double p = g + turn + j * M_PI / 2;
        const double wrist = std::max(std::abs(parts::WristEstimate(e, {ring.x(), ring.y(), grasp_z}, g)),
                                      std::abs(parts::WristEstimate(e, over, p)));
        const bool clear = parts::GraspClearance({ring.x(), ring.y(), grasp_z}, g, pillars) > 0.005 &&
                           parts::GraspClearance(over, p, neighbours) > 0.005;
        const double cost = (clear ? 0.0 : 100.0) + wrist;
        if (cost < best) {
          best = cost;
          grasp_yaw = g;
          place_yaw = p;
        }
      }
    }
    if (best > kWristLimit) throw PlacementError("no grasp yaw keeps the hand clear and the wrist in range");
    const sim::Quat take = TopDownGrasp(grasp_yaw);
    const sim::Quat put = TopDownGrasp(place_yaw);
    return {
        Keyframe({ring.x(), ring.y(), grasp_z + kApproach}, take, true),
        Keyframe({ring.x(), ring.y(), grasp_z}, take, false, true),
        Keyframe({ring.x(), ring.y(), carry_z}, take, false, true),
        Keyframe({pillar.x(), pillar.y(), carry_z}, put, false),
        Keyframe({pillar.x(), pillar.y(), entry_z}, put, false, true),
        Keyframe(over, put, false, true),
        Keyframe(over, put, true, true),
        Keyframe({pillar.x(), pillar.y(), carry_z + kApproach}, put, true, true),
    };
  }
};

}  // namespace

std::unique_ptr<Task> Make_insert_onto_square_peg() { return std::make_unique<InsertOntoSquarePeg>(); }

}  // namespace mjbench::tasks
