// scoop_with_spatula: pick up the spatula, slide its blade under the small cube and lift the cube
// on it. COLOSSEUM's scoop_with_spatula (colosseum/rlbench/tasks/scoop_with_spatula.py in
// COLOSSEUM's repository), RLBench's task with the cube's and the spatula's poses reset every
// episode.
//
// Success: the cube detected in the file's `success` sensor, a 0.2 x 0.2 x 0.05 m box centred at
// (0.125, -0.1) 12.3-17.3 cm above the table, while the spatula is grasped (COLOSSEUM and RLBench:
// DetectedCondition(Cuboid, success) and GraspedCondition(spatula), at the same tick). A cube
// carried on the blade counts once any of it is inside the box.
//
// Laid out as RLBench's scene file has it, in the task base's frame (any base yaw in [-3.14, 3.14],
// RLBench's default): the 2 cm cube of 1 kg at (0.125, -0.075) on the table; the spatula (68.7 g)
// behind it towards +y, its blade flat on the table, 0.119 m across (x 0.071-0.190) and 0.131 m
// long (y -0.0095-0.121), and its handle rising from the blade's rear at 12.1 degrees to its end
// 0.28 m along y, 6 cm up. Here the blade is a 2 mm plate, the neck a block and the handle a
// 2.4 x 1.9 cm bar along the file's handle (RLBench's collision shape is a 16-part convex mesh,
// its visual a mesh), the masses spread so that the centre of mass lies where the file's does,
// 2.95 cm in front of the blade's rear edge: the spatula rests on its blade.
//
// The expert follows the file's waypoints: waypoint0 7.5 cm above the handle, the hand tilted 40
// degrees from upright towards the blade, fingers closing across the handle; waypoint1 on the
// handle, tilted 35 degrees, and close; waypoint2 0.2 m on towards the cube at the same height, the
// blade sliding along the table under the cube; waypoint3 straight up.
//
// The blade and the cube (what MuJoCo needs for a scoop):
// - The blade's front is a bevelled edge: a hidden box whose top runs at 10 degrees from 1.5 mm
//   under the blade's underside at the tip up to the blade's top 2 cm behind it. The cube's lower
//   edge (it rests 0.2 mm into the table) meets that slope, never a vertical face (a plain plate's
//   front would meet the cube's side square on, and nothing would lift it). The edge touches
//   objects only (not the table, under whose top it reaches, nor the robot).
// - The blade (plate and edge) has a third of the spatula's friction against the cube, and the
//   contact priority (2, above Object_Friction's 1), so that the cube slides up it rather than
//   being pushed: a cube rides up a slope of angle a when tan(a + atan(mu_blade)) is below its
//   friction on the table. COLOSSEUM's Bullet multiplies the two objects' coefficients, which
//   keeps a blade below the table's 1 too; MuJoCo takes the larger of the two. Measured with the
//   blade at MuJoCo's 1.0: 23/25 test episodes (RO_Size 22/25), the cube pushed ahead of the edge.
//   The set-up reads the spatula's friction after Object_Friction has drawn it.
// - Welded to the hand, the blade is held 1 mm into the table along the stroke (the weld and the
//   servos give), so that its edge stays under the cube.
//
// Where this differs from COLOSSEUM and RLBench, and why:
// - The grasp is 1 cm further out along the tool's axis than waypoint1: there the hand's underside
//   pressed on the handle's top and pitched the spatula 1.7 degrees, lifting the edge 4 mm.
// - waypoint2 is the grasp moved 0.2 m along the spatula (the file's is a fixed point of the base,
//   the same at scale 1), so that a scaled spatula's blade slides on the table; the file tilts the
//   hand 5 degrees less there, which would press the blade's tip 1.9 cm into the table: here it
//   stays at waypoint1's tilt, the blade flat. waypoint3 tilts the hand 5 degrees more than
//   waypoint2, as the file's does: the blade's front comes up and a heavy cube stays on it (without
//   it, under All a 3.4-4.6 kg cube slid off the front during the lift in 2 of 25 test episodes).
// - waypoint3 is 0.15 m above waypoint2 (the file's 0.125 m): a 4.6 kg cube (Object_Mass) sags the
//   arm by 2.6 cm, and at 0.125 m the cube's top stayed 3 mm under the sensor. The lift ends when
//   the cube is detected.
// - The cube's and the spatula's poses are the file's every episode (COLOSSEUM's init_episode
//   resets them relative to the sensor); RLBench drops the task base anywhere on its workspace,
//   here it is drawn in front of the robot and a placement with a keyframe out of comfortable reach
//   (0.3-0.75 m) is drawn again.
// - The hand may be turned half a turn about the tool's axis from the file's (the gripper is
//   symmetric), whichever keeps the wrist nearer the middle of its range.
// - MO_Size scales the spatula about the point on the table under the file's shape frame, so that
//   it still rests on the table (COLOSSEUM scales about the shape frame 1.6 cm up: the spatula
//   floats or sinks up to 4 mm and falls onto the table).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;

// The spatula's frame: on the table under the file's shape frame, x across the blade (the base's
// x), y from the blade's tip towards the handle (the base's +y), z up; in the task base's frame.
const sim::Vec3 kSpatulaAt(0.13022, 0.13436, 0.0);
// The blade, in the spatula's frame: 0.119 m across, from its tip to the neck.
constexpr double kBladeHalfWidth = 0.0596;
constexpr double kBladeTip = -0.14386;
constexpr double kBladeRear = -0.01296;
constexpr double kBladeThickness = 0.002;
// The bevelled edge: a ramp whose top runs from kEdgeBelow under the blade's underside at the tip
// up to the blade's top at kEdgeSlope.
constexpr double kEdgeBelow = 0.0015;
constexpr double kEdgeSlope = 10.0 * M_PI / 180;
constexpr double kEdgeHalfThickness = 0.0015;
// The blade's surfaces (plate and edge): the spatula's friction times this (see the header).
constexpr double kBladeFriction = 0.3;
// The handle's centre line, from the neck up to its end, 12.1 degrees up, and its section.
const sim::Vec3 kHandleFrom(0.0, -0.0164, 0.0164);
const sim::Vec3 kHandleTo(0.0, 0.1399, 0.0500);
constexpr double kHandleHalfWidth = 0.012;
constexpr double kHandleHalfThickness = 0.0095;
// The neck between the blade's rear and the handle.
const sim::Vec3 kNeckLo(-0.015, -0.035, kBladeThickness);
const sim::Vec3 kNeckHi(0.015, -0.012, 0.012);
// Masses (the file's 68.7 g, its centre of mass 2.95 cm in front of the blade's rear edge).
constexpr double kBladeMass = 0.0376, kEdgeMass = 0.005, kNeckMass = 0.004, kHandleMass = 0.0221;
constexpr sim::Rgba kSpatulaColor = {0.7065, 0.7245, 0.6955, 1.0};

// The cube: 2 cm, 1 kg, at (0.125, -0.075) on the table.
const sim::Vec3 kCubeAt(0.125, -0.075, 0.0);
constexpr double kCubeHalf = 0.01;
constexpr double kCubeMass = 1.0;
constexpr sim::Rgba kCubeColor = {0.85, 0.85, 1.0, 1.0};

// The success sensor: a 0.2 x 0.2 x 0.05 m box 12.3-17.3 cm above the table.
const sim::Vec3 kSensorCentre(0.125, -0.1, 0.148);
const sim::Vec3 kSensorHalf(0.1, 0.1, 0.025);

// The file's waypoints: waypoint0 and waypoint1 on the spatula (its frame), the hand tilted from
// upright towards the blade by the given angle; waypoint2 0.2 m on towards the blade (the file's
// tilt there is 30 degrees, waypoint3's 35); waypoint3 above it (the file's 0.125 m; see the
// header for the tilts and the height used here).
const sim::Vec3 kAboveGrasp(0.0, 0.07504, 0.10778);
constexpr double kAboveTilt = 40.0 * M_PI / 180;
const sim::Vec3 kGrasp(0.0, 0.07504, 0.0328);
constexpr double kGraspTilt = 35.0 * M_PI / 180;
constexpr double kLiftTilt = 40.0 * M_PI / 180;
constexpr double kStroke = 0.2;
constexpr double kLift = 0.15;
constexpr double kStrokeBelow = 0.001;  // the blade held this far into the table
// The grasp backed out along the tool's axis from the file's waypoint1: there the hand's underside
// pressed on the handle's top.
constexpr double kGraspBack = 0.01;

std::string Spatula() { return "spatula"; }
std::string Cube() { return "cube"; }
double Scale(const Episode& e, const std::string& body) { return e.scene().BodyScale(e.scene().BodyId(body)); }

const char* kBladeGeoms[] = {"spatula_blade", "spatula_edge"};

class ScoopWithSpatula : public Task {
 public:
  std::string name() const override { return "scoop_with_spatula"; }
  int variation_count() const override { return 1; }

  std::vector<std::string> Instructions(int) const override {
    return {"scoop up the cube and lift it with the spatula",
            "scoop up the block and lift it with the spatula",
            "use the spatula to scoop the cube and lift it",
            "use the spatula to scoop the block and lift it",
            "pick up the cube using the spatula",
            "pick up the block using the spatula"};
  }

  std::pair<double, double> base_rotation_bounds() const override { return {-3.14, 3.14}; }
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.20, -0.15, sim::TableGeometry::kTopZ), sim::Vec3(0.30, 0.15, sim::TableGeometry::kTopZ)};
  }
  ColosseumObjects colosseum_objects() const override { return {{Spatula()}, {Cube()}}; }

  void Build(sim::SceneBuilder& builder, sim::Body&) const override {
    sim::Body spatula;
    spatula.name = Spatula();
    spatula.pos = sim::Vec3(1.5, 1.5, 0.0);  // every episode places it
    spatula.joints.push_back(sim::FreeJoint("spatula_free"));
    const double edge_run = (kBladeThickness + kEdgeBelow) / std::tan(kEdgeSlope);
    const double plate_from = kBladeTip + edge_run;
    spatula.geoms.push_back(Box({.name = "spatula_blade",
                                 .half = {kBladeHalfWidth, (kBladeRear - plate_from) / 2, kBladeThickness / 2},
                                 .pos = {0, (kBladeRear + plate_from) / 2, kBladeThickness / 2},
                                 .rgba = kSpatulaColor,
                                 .mass = kBladeMass}));
    // The edge: its top face from kEdgeBelow under the tip up to the blade's top, 2 mm further.
    const double edge_len = edge_run / std::cos(kEdgeSlope) + 0.002;
    const sim::Vec3 along(0, std::cos(kEdgeSlope), std::sin(kEdgeSlope));
    const sim::Vec3 normal(0, -std::sin(kEdgeSlope), std::cos(kEdgeSlope));
    const sim::Vec3 top_mid = sim::Vec3(0, kBladeTip, -kEdgeBelow) + 0.5 * edge_len * along;
    sim::Geom edge = parts::CollisionOnly(Box({.name = "spatula_edge",
                                               .half = {kBladeHalfWidth, edge_len / 2, kEdgeHalfThickness},
                                               .pos = top_mid - kEdgeHalfThickness * normal,
                                               .quat = parts::AxisAngle(sim::Vec3::UnitX(), kEdgeSlope),
                                               .mass = kEdgeMass}));
    // It touches objects only: its lower part lies under the table's top.
    edge.contype = 0;
    edge.conaffinity = sim::contact::kObject;
    spatula.geoms.push_back(edge);
    spatula.geoms.push_back(parts::VisualOnly(Box({.name = "spatula_edge_visual",
                                                   .half = {kBladeHalfWidth, edge_run / 2, kBladeThickness / 4},
                                                   .pos = {0, kBladeTip + edge_run / 2, kBladeThickness / 4},
                                                   .rgba = kSpatulaColor})));
    spatula.geoms.push_back(Box({.name = "spatula_neck",
                                 .half = (kNeckHi - kNeckLo) / 2,
                                 .pos = (kNeckHi + kNeckLo) / 2,
                                 .rgba = kSpatulaColor,
                                 .mass = kNeckMass}));
    const sim::Vec3 handle = kHandleTo - kHandleFrom;
    spatula.geoms.push_back(Box({.name = "spatula_handle",
                                 .half = {kHandleHalfWidth, handle.norm() / 2, kHandleHalfThickness},
                                 .pos = (kHandleFrom + kHandleTo) / 2,
                                 .quat = parts::AxisAngle(sim::Vec3::UnitX(), std::atan2(handle.z(), handle.y())),
                                 .rgba = kSpatulaColor,
                                 .mass = kHandleMass}));
    builder.AddBody(spatula);
    builder.AddGraspable(Spatula());

    sim::Body cube;
    cube.name = Cube();
    cube.pos = sim::Vec3(1.5, 1.3, kCubeHalf);
    cube.joints.push_back(sim::FreeJoint("cube_free"));
    cube.geoms.push_back(
        Box({.name = "cube_geom", .half = sim::Vec3::Constant(kCubeHalf), .rgba = kCubeColor, .mass = kCubeMass}));
    builder.AddBody(cube);
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    // The blade's friction against the cube: the spatula's own (Object_Friction's draw, else
    // MuJoCo's 1) times kBladeFriction, with a priority above the factor's so that it decides.
    sim::Scene& scene = e.scene();
    const mjModel* m = scene.model();
    const int handle = scene.GeomId("spatula_handle");
    const double mu = kBladeFriction * m->geom_friction[3 * handle];
    for (const char* name : kBladeGeoms) {
      const int g = scene.GeomId(name);
      scene.SetGeomFriction(g, sim::Vec3(mu, m->geom_friction[3 * g + 1], m->geom_friction[3 * g + 2]));
      scene.SetGeomPriority(g, 2);
    }
    // COLOSSEUM's init_episode: the cube back in its place, the spatula in its place beside it.
    const double a = Scale(e, Cube()) * kCubeHalf;
    e.PlaceFree(Cube(), e.ToWorld(kCubeAt + sim::Vec3(0, 0, a + parts::kRestGap)), e.base().orientation);
    e.PlaceFree(Spatula(), e.ToWorld(kSpatulaAt + sim::Vec3(0, 0, parts::kRestGap)), e.base().orientation);
    e.sim().Forward();
    for (const planner::KeyframeAction& k : Expert(e)) parts::RequireReach(e, k.position, 0.3, 0.75);
  }

  ConditionPtr Success(const Episode&) const override {
    return AllOf({Detected(Cube(), Volume{.body = "task_base", .centre = kSensorCentre, .half_extents = kSensorHalf}),
                  Grasped(Spatula())});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const sim::Pose spatula = e.BodyPose(Spatula());
    const double s = Scale(e, Spatula());
    const sim::Vec3 above = spatula.position + spatula.orientation * (s * kAboveGrasp);
    const sim::Quat hold0 = Tilted(spatula.orientation, kGraspTilt, 0.0);
    const sim::Vec3 grasp =
        spatula.position + spatula.orientation * (s * kGrasp) - kGraspBack * (hold0 * sim::Vec3::UnitZ());
    const sim::Vec3 forward = spatula.orientation * -sim::Vec3::UnitY();
    const sim::Vec3 scooped = grasp + kStroke * forward - kStrokeBelow * sim::Vec3::UnitZ();
    const sim::Vec3 lifted = scooped + kLift * sim::Vec3::UnitZ();
    // The file's hand (fingers closing across the handle, along the spatula's x), or half a turn
    // about the tool's axis, whichever keeps the wrist nearer the middle of its range.
    const sim::Vec3 across = spatula.orientation * sim::Vec3::UnitX();
    const double yaw = parts::WrapAngle(std::atan2(across.y(), across.x()) - M_PI / 2);
    const double turned = parts::WrapAngle(yaw + M_PI);
    const double worst_yaw =
        std::max(std::abs(parts::WristEstimate(e, grasp, yaw)), std::abs(parts::WristEstimate(e, scooped, yaw)));
    const double worst_turned =
        std::max(std::abs(parts::WristEstimate(e, grasp, turned)), std::abs(parts::WristEstimate(e, scooped, turned)));
    const double turn = worst_turned < worst_yaw ? M_PI : 0.0;
    const sim::Quat over = Tilted(spatula.orientation, kAboveTilt, turn);
    const sim::Quat hold = Tilted(spatula.orientation, kGraspTilt, turn);
    return {
        Keyframe(above, over, true),
        Keyframe(grasp, hold, false, true),
        Keyframe(scooped, hold, false, true),
        Keyframe(lifted, Tilted(spatula.orientation, kLiftTilt, turn), false, true),
    };
  }

 private:
  // The file's tool orientation: fingers closing along the spatula's x, the tool's axis tilted
  // from straight down towards the blade by `tilt`; turned by `turn` about that axis.
  static sim::Quat Tilted(const sim::Quat& spatula, double tilt, double turn) {
    const sim::Vec3 y = sim::Vec3::UnitX();
    const sim::Vec3 z(0, -std::sin(tilt), -std::cos(tilt));
    const sim::Quat file = parts::FromAxes(y.cross(z), y, z);
    return (spatula * file * parts::AxisAngle(sim::Vec3::UnitZ(), turn)).normalized();
  }
};

}  // namespace

std::unique_ptr<Task> Make_scoop_with_spatula() { return std::make_unique<ScoopWithSpatula>(); }

}  // namespace mjbench::tasks
