// close_jar: put the lid lying on the table onto the jar of the named colour; the other jar has
// another colour. RLBench's close_jar task (rlbench/tasks/close_jar.py in RLBench's repository).
//
// Success: the lid is detected in a volume just above the target jar's mouth and nothing is
// grasped. RLBench's condition is NothingGrasped + DetectedCondition(lid, success), with the
// sensor just above the target jar; it is known to be wrong (3DDA), and the fork's PR #1 replaces
// it with the detection alone. We keep both, RLBench's original: our expert lets go of the lid,
// and a lid still held over the mouth is not a closed jar. The volume has the sensor's size and its
// height relative to the jar's top; the lid counts when any part of it is inside (RLBench's
// detection).
//
// Laid out as RLBench's scene file has it: the lid lies at a fixed place, (0.043, 0.277) of the task
// base; the two jars (0.091 m across, 0.106 m tall, static) are dropped into a 0.333 x 0.373 m
// boundary centred at (0, -0.089) with any yaw, 1 cm apart (RLBench's SpawnBoundary); the target is
// jar variation % 2, coloured colors[variation], the other jar a random other colour.
//
// Simplified: the lid is a plain disc (0.074 m across, 0.021 m tall, as RLBench's) that sits on the
// jar's neck (no thread), and the expert does not turn it.
#include <algorithm>
#include <cmath>

#include "tasks/colors.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/grasp.h"
#include "tasks/parts/spawn_boundary.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;
using parts::CollisionOnly;
using parts::Cylinder;
using parts::VisualShell;

// Jar: a body cylinder with a narrower neck on top; the dark disc makes the mouth look open.
constexpr double kJarRadius = 0.0456;
constexpr double kJarBodyHeight = 0.094;
constexpr double kNeckRadius = 0.034;
constexpr double kNeckHeight = 0.0124;
constexpr double kMouthZ = kJarBodyHeight + kNeckHeight;  // top of the neck, above the table
// Lid: a disc wider than the neck, narrow enough for the open gripper (0.08 m).
constexpr double kLidRadius = 0.0372;
constexpr double kLidHalfHeight = 0.0105;
constexpr double kLidMass = 0.08;
constexpr double kLidBoxHalf = 0.025;         // the square the lid collides with
const sim::Vec3 kLidAt(0.0432, 0.2773, 0.0);  // jar_lid0, in the task base's frame
// spawn_boundary, in the task base's frame.
const Eigen::Vector2d kBoundaryCentre(0.0, -0.089), kBoundaryHalf(0.3328 / 2, 0.37274 / 2);
constexpr double kJarMinDistance = 0.01;
// Tool point above the table when grasping the lid (fingertips just clear the table).
constexpr double kGraspAboveTable = 0.022;
constexpr double kApproach = 0.10;
constexpr double kDropGap = 0.004;  // the lid is let go this far above the neck

const char* kJars[] = {"jar0", "jar1"};

double Scale(const Episode& e, const std::string& body) { return e.scene().BodyScale(e.scene().BodyId(body)); }
const sim::Rgba kMouthColor = {0.06, 0.06, 0.06, 1};

class CloseJar : public Task {
 public:
  std::string name() const override { return "close_jar"; }
  int variation_count() const override { return static_cast<int>(kColors.size()); }
  std::pair<double, double> base_rotation_bounds() const override { return {-0.6 * M_PI, 0.6 * M_PI}; }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string c = kColors[variation].name;
    return {"close the " + c + " jar", "screw on the " + c + " jar lid",
            "grasping the lid, lift it from the table and use it to seal the " + c + " jar",
            "pick up the lid from the table and put it on the " + c + " jar"};
  }

  ColosseumObjects colosseum_objects() const override { return {{"lid"}, {"jar0", "jar1"}}; }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    // MuJoCo 2.2 finds a single contact point between a cylinder and a box, so a cylinder
    // resting on a flat face rocks and rolls away: the parts that touch are boxes hidden inside
    // (or around) the round shapes that are seen.
    for (int j = 0; j < 2; ++j) {
      const std::string n = kJars[j];
      sim::Body jar;
      jar.name = n;
      jar.pos = sim::Vec3(0.0, j == 0 ? -0.1 : 0.1, 0.0);  // every episode places both
      const sim::Rgba white = {1, 1, 1, 1};                // recoloured per episode
      jar.geoms.push_back(VisualShell(Cylinder({.name = n + "_body",
                                                .radius = kJarRadius,
                                                .half_length = kJarBodyHeight / 2,
                                                .pos = {0, 0, kJarBodyHeight / 2},
                                                .rgba = white})));
      jar.geoms.push_back(VisualShell(Cylinder({.name = n + "_neck",
                                                .radius = kNeckRadius,
                                                .half_length = kNeckHeight / 2,
                                                .pos = {0, 0, kJarBodyHeight + kNeckHeight / 2},
                                                .rgba = white})));
      // The open mouth: a dark disc on the neck.
      jar.geoms.push_back(VisualShell(Cylinder({.name = n + "_mouth",
                                                .radius = kNeckRadius - 0.005,
                                                .half_length = 0.0008,
                                                .pos = {0, 0, kMouthZ},
                                                .rgba = kMouthColor})));
      jar.geoms.push_back(CollisionOnly(Box({.name = n + "_body_box",
                                             .half = {0.032, 0.032, kJarBodyHeight / 2},
                                             .pos = {0, 0, kJarBodyHeight / 2},
                                             .rgba = white})));
      jar.geoms.push_back(CollisionOnly(Box({.name = n + "_neck_box",
                                             .half = {0.022, 0.022, kNeckHeight / 2},
                                             .pos = {0, 0, kJarBodyHeight + kNeckHeight / 2},
                                             .rgba = white})));
      base.children.push_back(jar);
    }

    sim::Body lid;
    lid.name = "lid";
    lid.joints.push_back(sim::FreeJoint("lid_free"));
    const sim::Rgba lid_grey = {0.42, 0.42, 0.45, 1};
    lid.geoms.push_back(VisualShell(Cylinder(
        {.name = "lid_disc", .radius = kLidRadius, .half_length = kLidHalfHeight, .rgba = lid_grey, .mass = 0.001})));
    // A lighter top face, so the lid reads as a cap from above.
    lid.geoms.push_back(VisualShell(Cylinder({.name = "lid_top",
                                              .radius = kLidRadius - 0.004,
                                              .half_length = 0.0008,
                                              .pos = {0, 0, kLidHalfHeight},
                                              .rgba = {0.65, 0.65, 0.68, 1},
                                              .mass = 0.001})));
    lid.geoms.push_back(CollisionOnly(Box(
        {.name = "lid_box", .half = {kLidBoxHalf, kLidBoxHalf, kLidHalfHeight}, .rgba = lid_grey, .mass = kLidMass})));
    builder.AddBody(lid);
    builder.AddGraspable("lid");
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    // The jars into the boundary, then the target's colour and another colour for the other jar.
    parts::SpawnBoundary boundary(kBoundaryCentre, kBoundaryHalf);
    for (const char* jar : kJars) {
      const double r = Scale(e, jar) * kJarRadius;
      const parts::SpawnBoundary::Placement at = boundary.Place(rng, Eigen::Vector2d(r, r), kJarMinDistance);
      e.PlaceStatic(jar, sim::Vec3(at.position.x(), at.position.y(), 0.0), parts::Yaw(at.yaw));
    }
    const int target = e.variation() % 2;
    int other = static_cast<int>(rng.Below(kColors.size() - 1));
    if (other >= e.variation()) ++other;
    e.choice["target"] = target;
    e.SetBodyColor(kJars[target], kColors[e.variation()].rgba());
    e.SetBodyColor(kJars[1 - target], kColors[other].rgba());
    for (const char* jar : kJars) e.SetGeomColor(std::string(jar) + "_mouth", kMouthColor);

    // The lid lies flat at its place. Just above the table: MuJoCo 2.2's box-box test can report a
    // metre-deep contact for a box exactly touching the table at some yaws, which would launch it.
    sim::Vec3 p = e.ToWorld(kLidAt);
    p.z() = sim::TableGeometry::kTopZ + Scale(e, "lid") * kLidHalfHeight + 0.0005;
    e.PlaceFree("lid", p, e.ToWorld(sim::Quat::Identity()));
  }

  ConditionPtr Success(const Episode& e) const override {
    // RLBench's `success` sensor: 0.05 x 0.05 x 0.02 m over the jar's axis, from 5 mm below the
    // jar's top to 15 mm above it, so a lid on the mouth reaches into it and one on the table does not.
    const Volume on_mouth{kJars[e.choice.at("target")], sim::Vec3(0, 0, kMouthZ + 0.005),
                          sim::Vec3(0.025, 0.025, 0.01)};
    return AllOf({Detected("lid", on_mouth), NothingGrasped()});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const double table = sim::TableGeometry::kTopZ;
    const sim::Pose lid_pose = e.BodyPose("lid");
    const sim::Vec3 lid = lid_pose.position;
    const sim::Vec3 jar = e.BodyPose(kJars[e.choice.at("target")]).position;
    // Fingers square to the lid's collision box, and of its two such turns the one whose hand
    // stays clear of the jars (they stand higher than the hand's underside).
    const sim::Vec3 x = lid_pose.orientation * sim::Vec3::UnitX();
    const double square = std::remainder(std::atan2(x.y(), x.x()), M_PI / 2);
    std::vector<parts::Column> jars;
    for (const char* j : kJars) jars.push_back({e.BodyPose(j).position, Scale(e, j) * kJarRadius});
    const sim::Quat down =
        TopDownGrasp(parts::ClearestGraspYaw(lid, {square, std::remainder(square + M_PI / 2, M_PI)}, jars));
    const double grasp_z = std::max(lid.z(), table + kGraspAboveTable);
    const double hold = grasp_z - lid.z();  // tool above the lid's centre while carrying it
    // The neck's top and the lid's half height as scaled (COLOSSEUM's size factors).
    const double mouth = Scale(e, kJars[e.choice.at("target")]) * kMouthZ;
    const double over_jar = table + mouth + Scale(e, "lid") * kLidHalfHeight + hold;
    return {
        Keyframe({lid.x(), lid.y(), grasp_z + kApproach}, down, true),
        Keyframe({lid.x(), lid.y(), grasp_z}, down, false, true),
        Keyframe({lid.x(), lid.y(), over_jar + kApproach}, down, false, true),
        Keyframe({jar.x(), jar.y(), over_jar + 0.05}, down, false),
        Keyframe({jar.x(), jar.y(), over_jar + kDropGap}, down, true, true),
        Keyframe({jar.x(), jar.y(), over_jar + kApproach}, down, true, true),
    };
  }
};

}  // namespace

std::unique_ptr<Task> Make_close_jar() { return std::make_unique<CloseJar>(); }

}  // namespace mjbench::tasks
