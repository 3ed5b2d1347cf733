// put_umbrella_in_umbrella_stand: lift the umbrella by its handle off the top of the stand and put
// it in the stand. RLBench's put_umbrella_in_umbrella_stand
// (rlbench/tasks/put_umbrella_in_umbrella_stand.py in RLBench's repository).
//
// Success: the umbrella is detected in `success` and nothing is grasped (RLBench:
// DetectedCondition(umbrella, success), NothingGrasped). `success` is the file's pyramid whose
// near and far faces are both 8 cm square (a box), on the stand's axis from its floor (z 0.0175)
// to 0.1175 m above the table: the umbrella counts once some part of it is inside the stand and
// below 0.1175 m, its tip 8.4 cm down the 0.2 m stand.
//
// Laid out as RLBench's scene file has it, in the task base's frame (any base yaw: the file's task
// does not override RLBench's default bounds; nothing else is sampled):
// - The stand (static) at (0.051, -0.099): the file's collision compound of twelve convex pieces
//   that make a square tube 0.105 m across and 0.203 m tall, open 7.3 x 7.6 cm inside, on a floor
//   1.4-1.7 cm thick with one quarter of it 1.6 cm higher. The pieces are box-like meshes (10-13
//   vertices) aligned with the stand; each is made here as the box of its bounding box in the
//   file. The file's visual (a textured 112k-triangle mesh 0.1007 m square) is not re-created:
//   the boxes are what is seen.
// - The umbrella (dynamic, the file's 2.8 g) lies across the stand's top, resting on two opposite
//   rims, its handle beyond the stand's -y wall and its hook hanging down. The file's umbrella is
//   a compound of five convex meshes under a textured visual of 1,160 vertices; here it is built
//   from primitives with the visual's sizes: the closed canopy 0.2 m long, 3.06 x 5.7 cm across
//   (seen as a box, touching through four hidden 6 mm capsules along its edges: a round canopy
//   rolled off the rims), a 4 mm tip, and the J-shaped handle (capsules: 8.7 cm long, 6.1 cm
//   across its hook, 1.54 cm thick). Capsules, because MuJoCo 2.2's box-box contacts on a resting
//   box can be a metre deep (tasks/README.md). It starts in the file's orientation levelled (the
//   file's axis rises 5.3 degrees towards the tip; level, it rests on both rims at once) and 1.1 cm
//   higher than the file has it, where its capsules clear the rims by parts::kRestGap: the file's
//   collision meshes are thinner than its visual where they cross the rims.
// - The umbrella's contacts are stiff and rule every pair it is in (solref 0.004 1, solimp 0.99
//   0.99 0.001, priority 1; the charger's in parts/charger_socket.h), chosen by measurement: with
//   MuJoCo's defaults the fingers sank 4.3 mm into the 2.8 g handle as they closed.
//
// The expert follows the file's waypoints: 4.5 cm out from the handle's end along the umbrella's
// axis (waypoint0), straight in to grasp the handle's bottom bar across its thickness, the hand's
// axis along the umbrella's (waypoint1, closing there), 5 cm up, then to 0.51 m above
// the table over the stand with the umbrella hanging straight down (waypoint2), straight down
// 0.192 m (waypoint3), its tip then 5.8 cm above the stand's floor, and lets go there: the
// umbrella drops onto the floor and leans against the stand's walls, and stays.
//
// Where this differs from RLBench, and why:
// - The umbrella is made of capsules, not the file's meshes, and starts 1.1 cm higher and level
//   (above); the stand's pieces are boxes.
// - The grasp is on the handle's bottom bar (1.1 cm further out along the axis than waypoint1,
//   which lies inside the curve of our J), the hand's axis exactly along the umbrella's (the
//   file's is 7 degrees off it). Reaching away from the robot, the hand is turned half a turn about
//   its axis from the file's waypoint1 (its back down), the way the Panda's wrist holds a hand
//   pointing forward: the file's way round, the wrist is at the end of its range there, and the
//   move after the grasp swung the arm round (1 of the first 50 training episodes).
// - Over the stand the hand points straight down (the file's waypoint2/3 are 7.5 degrees off),
//   the canopy's centre line over the opening's middle (the handle is 1.1 cm off that line, and the
//   canopy has 1 cm to spare each side across its width), its sides along the walls, and of the
//   four such turns the one whose wrist is nearest the middle of its range.
// - The 5 cm lift after the grasp (planned, as waypoint2 is) is not in the file: from the rims, the
//   planner found no way over the stand in 1 of the first 25 test episodes.
// - RLBench drops the task base anywhere in its workspace and retries placements the arm cannot
//   reach; here the handle and the stand must also lie 0.3-0.75 m from the arm's base: closer in,
//   the arm hit the umbrella with its own links (2 of 100 training episodes).
#include <algorithm>
#include <cmath>
#include <limits>

#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;
using parts::Capsule;

const sim::Rgba kStandGrey = {0.6, 0.6, 0.6, 1.0};
const sim::Rgba kCanopyBlue = {0.12, 0.16, 0.35, 1.0};
const sim::Rgba kHandleBrown = {0.35, 0.2, 0.1, 1.0};
const sim::Rgba kTipMetal = {0.75, 0.75, 0.75, 1.0};

// The stand, in the task base's frame: its frame at the file's pose (turned -90 degrees about z),
// and its twelve pieces as boxes in that frame (the file's bounding boxes: min, max).
const sim::Vec3 kStandAt(0.05099, -0.09856, 0.09952);
constexpr double kStandYaw = -M_PI / 2;
struct Piece {
  sim::Vec3 min, max;
};
const Piece kStandPieces[12] = {
    {{0.03651, -0.00477, -0.06667}, {0.05238, 0.05238, 0.10159}},
    {{-0.05238, -0.05238, -0.10155}, {-0.03651, -0.02063, 0.10156}},
    {{-0.05238, -0.02064, -0.10155}, {-0.03651, 0.05238, 0.10157}},
    {{0.03651, -0.05238, -0.10155}, {0.05238, -0.00476, 0.10156}},
    {{-0.00476, -0.00476, -0.10158}, {0.05238, 0.05238, -0.06666}},
    {{-0.0365, -0.05237, -0.10158}, {-0.00476, -0.02063, -0.08254}},
    {{-0.0365, -0.05238, -0.08254}, {-0.00476, -0.03968, 0.10158}},
    {{-0.0365, -0.02062, -0.10159}, {-0.00476, 0.04921, -0.08254}},
    {{-0.0365, 0.03968, -0.08254}, {-0.00476, 0.05238, 0.10159}},
    {{-0.00476, -0.05238, -0.10155}, {0.03651, -0.0365, 0.10156}},
    {{-0.00476, -0.0365, -0.10159}, {0.03651, -0.00476, -0.08571}},
    {{-0.00476, 0.03968, -0.06667}, {0.03651, 0.05238, 0.10158}},
};
// The middle of the stand's opening at its rims, in the task base's frame: between the walls'
// inner faces, x 0.0145-0.0907 (one piece of the -x wall 3 mm thinner) and y -0.1351 to -0.0621.
const sim::Vec3 kOpeningCentre(0.0526, -0.0986, 0.20111);

// `success`: the file's 8 cm pyramid with equal faces (a box), 0.1 m tall, in the base's frame.
const sim::Vec3 kSuccessCentre(0.05099, -0.09856, 0.06752);
const sim::Vec3 kSuccessHalf(0.04, 0.04, 0.05);

// The umbrella, in its own frame (the file's umbrella_visual frame): z along its axis from the
// handle's end (-0.1256) to the tip (+0.1256), y across the handle's hook (the hook curls to +y),
// x across the hook's thickness.
struct Rod {
  const char* name;
  sim::Vec3 from, to;
  double radius;
  sim::Rgba rgba;
};
constexpr double kHalfLength = 0.12556;
// The closed canopy: 3.06 cm thick (x), 5.7 cm wide (y), from the handle's top to the tip.
constexpr double kCanopyHalfX = 0.0153, kCanopyMinY = -0.0351, kCanopyMaxY = 0.0218;
constexpr double kCanopyBottom = -0.0743, kCanopyTop = 0.105;
// It touches through four hidden capsules along its long edges: lying across the rims it rests on
// two of them (one round canopy would roll off the rims).
constexpr double kEdgeRadius = 0.006;
constexpr double kEdgeX = kCanopyHalfX - kEdgeRadius;
constexpr double kEdgeY[2] = {kCanopyMinY + kEdgeRadius, kCanopyMaxY - kEdgeRadius};
constexpr double kShaftY = (kCanopyMinY + kCanopyMaxY) / 2;
constexpr double kHandleRadius = 0.0077;                      // the handle is 1.54 cm thick
constexpr double kHandleY = -0.0258 + kHandleRadius;          // the straight part, to -y ...
constexpr double kHookY = 0.0351 - kHandleRadius;             // ... the hook's end, to +y
constexpr double kHandleBarZ = -kHalfLength + kHandleRadius;  // the J's bottom bar
constexpr double kEdgeFrom = kCanopyBottom + kEdgeRadius, kEdgeTo = kCanopyTop - kEdgeRadius;
const Rod kRods[] = {
    {"umbrella_edge0", {-kEdgeX, kEdgeY[0], kEdgeFrom}, {-kEdgeX, kEdgeY[0], kEdgeTo}, kEdgeRadius, kCanopyBlue},
    {"umbrella_edge1", {kEdgeX, kEdgeY[0], kEdgeFrom}, {kEdgeX, kEdgeY[0], kEdgeTo}, kEdgeRadius, kCanopyBlue},
    {"umbrella_edge2", {-kEdgeX, kEdgeY[1], kEdgeFrom}, {-kEdgeX, kEdgeY[1], kEdgeTo}, kEdgeRadius, kCanopyBlue},
    {"umbrella_edge3", {kEdgeX, kEdgeY[1], kEdgeFrom}, {kEdgeX, kEdgeY[1], kEdgeTo}, kEdgeRadius, kCanopyBlue},
    {"umbrella_tip", {0, kShaftY, kCanopyTop - 0.01}, {0, kShaftY, kHalfLength - 0.004}, 0.004, kTipMetal},
    {"umbrella_handle", {0, kHandleY, -0.0387}, {0, kHandleY, kHandleBarZ}, kHandleRadius, kHandleBrown},
    {"umbrella_hook_bar", {0, kHandleY, kHandleBarZ}, {0, kHookY, kHandleBarZ}, kHandleRadius, kHandleBrown},
    {"umbrella_hook_end", {0, kHookY, kHandleBarZ}, {0, kHookY, -0.095}, kHandleRadius, kHandleBrown},
};
constexpr int kFirstEdge = 0, kEdges = 4;
constexpr double kUmbrellaMass = 0.002827;  // the file's
// Its contacts rule every pair it is in (priority), stiff (see the top comment).
constexpr const char* kUmbrellaSolref = "0.004 1";
constexpr const char* kUmbrellaSolimp = "0.99 0.99 0.001";

// Where it lies in the file (umbrella_visual's pose in the base's frame).
const sim::Vec3 kUmbrellaAt(0.03378, -0.07422, 0.21145);
const sim::Quat kUmbrellaLying(0.73836, -0.67361, 0.02091, -0.02518);  // w, x, y, z

// The expert's grasp in the umbrella's frame: on the hook's bottom bar, between the J's arms; the
// tool's x along -y (the hand's depth across the bar), y along x (the fingers close across the
// handle's thickness), z along the umbrella's axis.
const sim::Vec3 kGraspInUmbrella(0, (kHandleY + kHookY) / 2, kHandleBarZ);
sim::Quat ToolInUmbrella() { return parts::FromAxes({0, -1, 0}, {1, 0, 0}, {0, 0, 1}); }
// The same grasp with the hand turned half a turn about its axis (the fingers swapped).
sim::Quat ToolInUmbrellaTurned() { return parts::FromAxes({0, 1, 0}, {-1, 0, 0}, {0, 0, 1}); }
// waypoint0: this far back from the grasp along the umbrella's axis.
constexpr double kApproach = 0.0449;
// Up off the rims after the grasp (a planned move, as waypoint2's is), so that the move over the
// stand starts clear of it (not in the file: from the rims, the planner found no way in 1 of the
// first 25 test episodes).
constexpr double kLift = 0.05;
// Where the handle and the stand lie from the arm's base (see the top comment).
constexpr double kMinReach = 0.3, kMaxReach = 0.75;
// waypoint2 and waypoint3: the file's tool heights; over the stand's opening.
constexpr double kOverStandZ = 0.51088, kLoweredZ = 0.31888;

class PutUmbrellaInUmbrellaStand : public Task {
 public:
  std::string name() const override { return "put_umbrella_in_umbrella_stand"; }
  int variation_count() const override { return 1; }
  std::vector<std::string> Instructions(int) const override {
    // RLBench's list misses two commas, so Python joins its four templates into these two strings
    // (the first and second, the third and fourth); re-created as RLBench returns them.
    const std::string first =
        "put umbrella in umbrella stand"
        "pick up the umbrella and drop it in its stand";
    const std::string second =
        "use the handle to lift the umbrella and place it in its holder"
        "set the umbrella down inside the umbrella stand";
    return {first, second};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    sim::Body stand;
    stand.name = "stand";
    stand.pos = kStandAt;
    stand.quat = parts::Yaw(kStandYaw);
    for (size_t i = 0; i < std::size(kStandPieces); ++i) {
      const Piece& p = kStandPieces[i];
      stand.geoms.push_back(Box({.name = "stand_piece" + std::to_string(i),
                                 .half = (p.max - p.min) / 2,
                                 .pos = (p.max + p.min) / 2,
                                 .rgba = kStandGrey}));
    }
    base.children.push_back(stand);

    sim::Body umbrella;
    umbrella.name = "umbrella";
    umbrella.joints.push_back(sim::FreeJoint("umbrella_free"));
    double volume = 0;
    for (const Rod& r : kRods) volume += RodVolume(r);
    for (size_t i = 0; i < std::size(kRods); ++i) {
      const Rod& r = kRods[i];
      const sim::Vec3 axis = r.to - r.from;
      sim::Geom g = Capsule({.name = r.name,
                             .radius = r.radius,
                             .half_length = axis.norm() / 2,
                             .pos = (r.from + r.to) / 2,
                             .quat = sim::Quat::FromTwoVectors(sim::Vec3::UnitZ(), axis.normalized()),
                             .rgba = r.rgba,
                             .mass = kUmbrellaMass * RodVolume(r) / volume});
      g.solref = kUmbrellaSolref;
      g.solimp = kUmbrellaSolimp;
      g.priority = 1;
      const bool edge = static_cast<int>(i) >= kFirstEdge && static_cast<int>(i) < kFirstEdge + kEdges;
      umbrella.geoms.push_back(edge ? parts::CollisionOnly(g) : g);
    }
    // The canopy as it is seen, over its edges.
    umbrella.geoms.push_back(parts::VisualOnly(
        Box({.name = "umbrella_canopy",
             .half = {kCanopyHalfX, (kCanopyMaxY - kCanopyMinY) / 2, (kCanopyTop - kCanopyBottom) / 2},
             .pos = {0, kShaftY, (kCanopyTop + kCanopyBottom) / 2},
             .rgba = kCanopyBlue})));
    builder.AddBody(umbrella);
    builder.AddGraspable("umbrella");
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    const sim::Quat lying = Lying();
    const sim::Vec3 at = kUmbrellaAt + sim::Vec3(0, 0, LiftOffRims(kUmbrellaAt, lying));
    e.PlaceFree("umbrella", e.ToWorld(at), e.ToWorld(lying));
    // The handle and the stand where the arm works comfortably (see the top comment).
    parts::RequireReach(e, e.ToWorld(at + lying * kGraspInUmbrella), kMinReach, kMaxReach);
    parts::RequireReach(e, e.ToWorld(kOpeningCentre), kMinReach, kMaxReach);
  }

  ConditionPtr Success(const Episode&) const override {
    return AllOf(
        {Detected("umbrella", Volume{.body = "task_base", .centre = kSuccessCentre, .half_extents = kSuccessHalf}),
         NothingGrasped()});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const sim::Pose umbrella = e.BodyPose("umbrella");
    // The hand's back (tool -x) up, as in the file's waypoint1, when it reaches towards the robot;
    // reaching away from it, the back down, the way the Panda's wrist holds a hand pointing forward
    // (the other way round its wrist is at the end of its range, and the lift that follows swung
    // the arm round: 1 of the first 50 training episodes).
    const sim::Vec3 along = umbrella.orientation * sim::Vec3::UnitZ();
    const sim::Vec3 from_robot = umbrella.position - e.scene().options().robot_base;
    const bool away = along.x() * from_robot.x() + along.y() * from_robot.y() > 0;
    const sim::Quat tool_in_umbrella = away ? ToolInUmbrellaTurned() : ToolInUmbrella();
    const sim::Quat take = umbrella.orientation * tool_in_umbrella;
    const sim::Vec3 grasp = umbrella.position + umbrella.orientation * kGraspInUmbrella;
    // Over the stand the umbrella hangs straight down from the hand, its canopy's centre line on
    // the opening's centre (the grasp is 1.1 cm off that line) and its sides along the stand's
    // walls; of the four such turns, the wrist's most comfortable.
    const sim::Quat put = TopDownGrasp(PutYaw(e));
    const sim::Quat hanging = put * tool_in_umbrella.conjugate();
    const sim::Vec3 centre_line = hanging * (kGraspInUmbrella - sim::Vec3(0, kShaftY, kGraspInUmbrella.z()));
    const sim::Vec3 opening = e.ToWorld(kOpeningCentre);
    const sim::Vec3 over(opening.x() + centre_line.x(), opening.y() + centre_line.y(),
                         e.ToWorld(sim::Vec3(0, 0, kOverStandZ)).z());
    const sim::Vec3 lowered = over - (kOverStandZ - kLoweredZ) * sim::Vec3::UnitZ();
    return {
        Keyframe(grasp - kApproach * along, take, true),
        Keyframe(grasp, take, false, true),
        Keyframe(grasp + kLift * sim::Vec3::UnitZ(), take, false),
        Keyframe(over, put, false),
        Keyframe(lowered, put, true, true),
    };
  }

 private:
  // The hand's yaw over the stand (TopDownGrasp's): the file's waypoint2 (the tool's x along the
  // base's -x) turned by a multiple of 90 degrees, the one whose wrist (joint 7, estimated) is
  // nearest the middle of its range.
  static double PutYaw(const Episode& e) {
    const sim::Vec3 over = e.ToWorld(kOpeningCentre);
    double best = e.base_yaw(), best_wrist = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 4; ++k) {
      const double yaw = parts::WrapAngle(e.base_yaw() + k * M_PI / 2);
      const double wrist = std::abs(parts::WristEstimate(e, over, yaw));
      if (wrist < best_wrist) best = yaw, best_wrist = wrist;
    }
    return best;
  }

  // The file's orientation, levelled: its axis horizontal, so that it lies on both rims at once.
  static sim::Quat Lying() {
    const sim::Quat file = kUmbrellaLying.normalized();
    const sim::Vec3 axis = file * sim::Vec3::UnitZ();
    const sim::Vec3 level = sim::Vec3(axis.x(), axis.y(), 0).normalized();
    return (sim::Quat::FromTwoVectors(axis, level) * file).normalized();
  }

  static double RodVolume(const Rod& r) {
    return M_PI * r.radius * r.radius * ((r.to - r.from).norm() + 4.0 / 3.0 * r.radius);
  }

  // How far the umbrella at `at`, `lying` (the base's frame) must go up for its capsules to clear
  // the stand's pieces from above by parts::kRestGap: each capsule sampled along its axis as
  // spheres, each sphere over each piece's top face.
  static double LiftOffRims(const sim::Vec3& at, const sim::Quat& lying) {
    const sim::Quat stand = parts::Yaw(kStandYaw);
    double lift = -std::numeric_limits<double>::infinity();
    for (const Rod& r : kRods) {
      constexpr int kSamples = 64;
      for (int k = 0; k <= kSamples; ++k) {
        const sim::Vec3 c = at + lying * (r.from + (r.to - r.from) * (static_cast<double>(k) / kSamples));
        const sim::Vec3 in_stand = stand.conjugate() * (c - kStandAt);
        for (const Piece& p : kStandPieces) {
          const double dx = std::max({p.min.x() - in_stand.x(), 0.0, in_stand.x() - p.max.x()});
          const double dy = std::max({p.min.y() - in_stand.y(), 0.0, in_stand.y() - p.max.y()});
          const double d2 = dx * dx + dy * dy;
          if (d2 >= r.radius * r.radius) continue;
          const double need = p.max.z() + std::sqrt(r.radius * r.radius - d2) + parts::kRestGap;
          lift = std::max(lift, need - in_stand.z());
        }
      }
    }
    return std::isfinite(lift) ? lift : 0.0;
  }
};

}  // namespace

std::unique_ptr<Task> Make_put_umbrella_in_umbrella_stand() { return std::make_unique<PutUmbrellaInUmbrellaStand>(); }

}  // namespace mjbench::tasks
