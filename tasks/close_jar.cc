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
// Simplified: the jars are static parts of the task base at fixed places (RLBench spawns them in
// a boundary; the target jar is drawn per episode here), the lid is a plain disc that sits on the
// jar's neck (no thread), and the expert does not turn the lid.
#include <algorithm>
#include <cmath>

#include "tasks/colors.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/grasp.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;
using parts::CollisionOnly;
using parts::Cylinder;
using parts::VisualShell;

// Jar: a body cylinder with a narrower neck on top; the dark disc makes the mouth look open.
constexpr double kJarRadius = 0.035;
constexpr double kJarBodyHeight = 0.08;
constexpr double kNeckRadius = 0.029;
constexpr double kNeckHeight = 0.012;
constexpr double kMouthZ = kJarBodyHeight + kNeckHeight;  // top of the neck, above the table
// Lid: a disc wider than the neck, narrow enough for the open gripper (0.08 m).
constexpr double kLidRadius = 0.033;
constexpr double kLidHalfHeight = 0.014;
constexpr double kLidMass = 0.08;
constexpr double kLidBoxHalf = 0.025;  // the square the lid collides with
// The jars sit at fixed places on the task base; the lid is spawned around them.
constexpr double kJarY = 0.09;
constexpr double kLidMinDistance = 0.12;  // lid centre to either jar's centre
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
      jar.pos = sim::Vec3(0.0, j == 0 ? -kJarY : kJarY, 0.0);
      const sim::Rgba white = {1, 1, 1, 1};  // recoloured per episode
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
                                             .half = {0.028, 0.028, kJarBodyHeight / 2},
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
    // Which jar is the target, its colour, and another colour for the distractor.
    const int target = static_cast<int>(rng.Below(2));
    int other = static_cast<int>(rng.Below(kColors.size() - 1));
    if (other >= e.variation()) ++other;
    e.choice["target"] = target;
    e.SetBodyColor(kJars[target], kColors[e.variation()].rgba());
    e.SetBodyColor(kJars[1 - target], kColors[other].rgba());
    for (const char* jar : kJars) e.SetGeomColor(std::string(jar) + "_mouth", kMouthColor);

    // The lid lies flat on the table around the jars, clear of both.
    sim::Vec3 local;
    for (int tries = 0;; ++tries) {
      if (tries > 100) throw PlacementError("no place for the lid");
      local = sim::Vec3(rng.Uniform(-0.17, 0.17), rng.Uniform(-0.2, 0.2), 0.0);
      bool clear = true;
      for (double y : {-kJarY, kJarY}) clear &= (local - sim::Vec3(0, y, 0)).norm() > kLidMinDistance;
      if (clear) break;
    }
    sim::Vec3 p = e.ToWorld(local);
    // Just above the table: MuJoCo 2.2's box-box test can report a metre-deep contact for a box
    // exactly touching the table at some yaws, which would launch the lid.
    p.z() = sim::TableGeometry::kTopZ + Scale(e, "lid") * kLidHalfHeight + 0.0005;
    e.PlaceFree("lid", p, parts::Yaw(rng.Uniform(-M_PI, M_PI)));
  }

  ConditionPtr Success(const Episode& e) const override {
    // RLBench's `success` sensor: 0.05 x 0.05 x 0.02 m over the jar's axis, from 9 mm below the
    // jar's top to 11 mm above it, so a lid on the mouth reaches into it and one on the table does not.
    const Volume on_mouth{kJars[e.choice.at("target")], sim::Vec3(0, 0, kMouthZ + 0.001),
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
