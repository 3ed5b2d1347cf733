// wipe_desk: pick up the sponge and wipe the dirt off the desk. COLOSSEUM's wipe_desk
// (colosseum/rlbench/tasks/wipe_desk.py in COLOSSEUM's repository), which is RLBench's.
//
// Laid out as RLBench's scene file has it, in the task base's frame (any base yaw in
// [-3.14, 3.14], RLBench's default): the sponge, a 0.125 x 0.058 x 0.033 m block of 93 g, lies on
// the table at (0.047, 0.175), its long side along the base's x; the dirt boundary, a 0.2986 m
// square, lies on the table centred at (0.05, -0.025). Every episode RLBench's init_episode makes
// 50 dirt spots, 5 x 5 x 1 mm squares of brown (0.58, 0.29, 0), without mass or contacts, 1 mm above
// the table (their centres), dropped into the boundary one by one with no minimum distance and
// no turn (they keep the world's axes, whatever the base's yaw).
//
// Removal and success: at every control tick RLBench's step() removes each spot that the sponge's
// proximity sensor detects; success is RLBench's EmptyCondition on the list of spots: all 50
// removed. The sensor is the file's: a pyramid under the sponge, its near face 1.5 mm below the
// sponge's underside (the file's (-0.86 mm, 0, -17.9 mm) from the sponge's centre), 0.1 x 0.042 m
// there (0.1 along the sponge's long side), narrowing to 0.03 x 0.03 m 8 mm higher; a spot counts
// as detected when a corner of its square lies inside that volume. Tick() does RLBench's step():
// it removes every spot still there that the sensor detects.
//
// How this maps to RLBench's spawning and removal: RLBench creates 50 new shapes in every
// init_episode and deletes each wiped one (Shape.remove()). A MuJoCo model is compiled once per
// worker and cannot gain or lose bodies, so the 50 spots are compiled once, as static bodies on
// the task base, parked 1 m below the table; every episode's set-up moves all 50 (RLBench's count
// is always 50: none is ever unused) onto the desk where the boundary drops them, and Tick()
// removes a wiped spot by moving it back to the parking place, 1 m below the table (under the
// floor: out of every camera's sight and mask), through the scene's edit API
// (Episode::PlaceStatic). The next reset restores the compiled model and places them all again.
// A spot is "there" while it is above the table's top; the success condition counts those.
//
// The expert follows the file's waypoints: waypoint0 4.3 cm above the grasp, waypoint1 (the grasp
// at the sponge's centre, 0.26 mm below it) where the gripper closes across the sponge's 5.8 cm,
// waypoint2 at the path's start (0.174, 0.224), then waypoint3, the file's wiping path of 25
// points: six lanes along the base's y, 5 cm apart from x 0.175 to -0.075, each from y -0.175 to
// 0.125 (the first and last from 0.225), back and forth over the boundary. The expert stops at the
// path's corners (points 4, 5, 8, 9, 12, 13, 16, 17, 20, 21 and 24, which is waypoint4 but for
// 1.3 mm): the points between them lie on the straight lanes, which the arm follows in straight
// lines (the keyframes ignore collisions: PyRep's linear path). 15 keyframes; the episode ends at
// the tick the last spot goes.
//
// Where this differs from COLOSSEUM and RLBench, and why:
// - The spots are compiled once and moved on and off the desk (above) instead of created and
//   deleted.
// - The sponge wipes 1 mm above the table instead of touching it: the file's path (tool 16.16 mm
//   above the table, the sponge's underside 0.04 mm above it when grasped at its rest) would press
//   a sponge welded to the hand into the table, against the arm's servos. The sensor reaches 1.5
//   mm below the sponge, so at 1 mm the spots (0.5-1.5 mm above the table) are still inside it
//   (0.125 to 0.25 of its height up, where it is 8.3-9.1 cm by 3.9-4.05 cm).
// - The sponge is one box, its collision shape, coloured as the file's visual (1, 0.78, 0.25). The
//   file's visual is a mesh larger than the box (0.176 x 0.088 x 0.047 m); shown here, the fingers
//   closing on the box would be drawn inside it.
// - RLBench's step() removes the detected spots from the list it is walking (a Python for loop
//   over dirt_spots with dirt_spots.remove(d) inside), so the spot after a removed one is not
//   looked at in that step. RLBench's demos move the sponge along the path by a few millimetres a
//   step and the skipped spot goes at the next; here a keyframe's arm moves the sponge up to 3.6
//   cm in a 50 ms tick while a spot is inside the 4.2 cm sensor (with the spot's 5 mm) for one or
//   two ticks, and with the skip the expert left a spot in 3 of 25 test episodes (none without).
//   Every detected spot is removed, which is what RLBench's step() means to do.
// - "Some part of the spot inside the sensor" is tested on the spot's eight corners; for a 5 mm
//   square against a volume centimetres wide, a spot that only an edge of it crosses is the
//   difference.
// - COLOSSEUM's MO_Size scales the sponge; the sensor under it scales with it (its offset and its
//   sizes), so that it stays at the scaled sponge's underside. The expert's grasp and wiping
//   height follow the scaled sponge; its path does not (it is the file's, over the boundary).
// - RLBench drops the task base anywhere on its workspace and retries placements whose waypoints
//   the arm cannot reach; here the base is drawn in front of the robot (x 0.2-0.3, y -0.15-0.15)
//   and a placement with any keyframe outside 0.3-0.78 m of the robot's base (horizontally) is
//   drawn again: the path spans 0.25 x 0.4 m, so about 40% of the base's yaws are kept.
// - The hand may be turned half a turn about the tool's axis from the file's (the gripper and the
//   sponge are symmetric): of the two, the expert takes the one whose wrist stays nearer the middle
//   of its range over the whole wipe.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/parts/spawn_boundary.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

// The scene file's parts, in the task base's frame (metres; z up from the table).
const sim::Vec3 kSpongeAt(0.04687, 0.175, 0.0);  // its centre, over the table
const sim::Vec3 kSpongeHalf(0.0625, 0.02896, 0.016385);
constexpr double kSpongeMass = 0.093109;
constexpr sim::Rgba kSpongeColor = {1.0, 0.78, 0.25, 1.0};  // the file's sponge_visual
// The sensor's origin (the middle of its near face) in the sponge's frame, and its pyramid: half
// sizes along the sponge's x and y at the near face and at the far face, `kSensorRange` above.
const sim::Vec3 kSensorAt(-0.00086, 0.0, -0.01787);
constexpr double kSensorRange = 0.008;
constexpr std::array<double, 2> kSensorNearHalf = {0.05, 0.021};
constexpr std::array<double, 2> kSensorFarHalf = {0.015, 0.015};

constexpr int kDirtSpots = 50;  // RLBench's DIRT_NUM
const Eigen::Vector2d kDirtBoundaryAt(0.05, -0.025);
const Eigen::Vector2d kDirtBoundaryHalf(0.1493, 0.1493);
const sim::Vec3 kDirtHalf(0.0025, 0.0025, 0.0005);
constexpr double kDirtAboveTable = 0.001;  // its centre: RLBench's boundary z + 0.001
constexpr sim::Rgba kDirtColor = {0.58, 0.29, 0.0, 1.0};
// Where spots are compiled and where a wiped one goes: under the floor.
const sim::Vec3 kParked(0.0, 0.0, -1.0);
// A spot whose centre is lower than this below the table's top has been wiped.
constexpr double kGoneBelowTable = 0.1;

// The file's waypoints: waypoint1 (the grasp) from the sponge's centre, waypoint0 above it.
const sim::Vec3 kGraspFromSponge(0.0011, 0.00238, -0.00026);
constexpr double kAboveGrasp = 0.04302;
// waypoint2, then the wiping path's corners (points 4, 5, 8, 9, 12, 13, 16, 17, 20, 21, 24), the
// tool's x and y over the table.
constexpr std::array<std::array<double, 2>, 12> kWipe = {{
    {0.17423, 0.2239},
    {0.175, -0.175},
    {0.125, -0.175},
    {0.125, 0.125},
    {0.075, 0.125},
    {0.075, -0.175},
    {0.025, -0.175},
    {0.025, 0.125},
    {-0.025, 0.125},
    {-0.025, -0.175},
    {-0.075, -0.175},
    {-0.075, 0.225},
}};
// The sponge's underside above the table while it wipes (see the header).
constexpr double kWipeHover = 0.001;
// Horizontal distances from the robot's base that every keyframe must keep.
constexpr double kMinReach = 0.3, kMaxReach = 0.78;

std::string Sponge() { return "sponge"; }
std::string Spot(int k) { return "dirt_spot" + std::to_string(k); }

double SpongeScale(const Episode& e) { return e.scene().BodyScale(e.scene().BodyId(Sponge())); }

bool SpotThere(const sim::Simulation& sim, int body) {
  return sim.data()->xpos[3 * body + 2] > sim::TableGeometry::kTopZ - kGoneBelowTable;
}

// RLBench's EmptyCondition on the list of dirt spots: none is left on the desk.
class AllDirtWiped : public Condition {
 public:
  void Reset(const sim::Simulation& sim) override {
    spots_.clear();
    for (int k = 0; k < kDirtSpots; ++k) spots_.push_back(sim.scene().BodyId(Spot(k)));
  }
  bool Met(const sim::Simulation& sim) override {
    if (spots_.empty()) Reset(sim);
    for (const int b : spots_) {
      if (SpotThere(sim, b)) return false;
    }
    return true;
  }
  std::string Describe() const override { return "all " + std::to_string(kDirtSpots) + " dirt spots wiped"; }

 private:
  std::vector<int> spots_;
};

class WipeDesk : public Task {
 public:
  std::string name() const override { return "wipe_desk"; }
  int variation_count() const override { return 1; }

  std::vector<std::string> Instructions(int) const override {
    return {"wipe dirt off the desk",
            "use the sponge to clean up the desk",
            "remove the dirt from the desk",
            "grip the sponge and wipe it back and forth over any dirt you see",
            "clean up the mess",
            "wipe the dirt up"};
  }

  std::pair<double, double> base_rotation_bounds() const override { return {-3.14, 3.14}; }
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.20, -0.15, sim::TableGeometry::kTopZ), sim::Vec3(0.30, 0.15, sim::TableGeometry::kTopZ)};
  }
  ColosseumObjects colosseum_objects() const override { return {{Sponge()}, {}}; }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    sim::Body sponge;
    sponge.name = Sponge();
    sponge.pos = sim::Vec3(1.5, 1.5, kSpongeHalf.z());  // every episode places it
    sponge.joints.push_back(sim::FreeJoint("sponge_free"));
    sponge.geoms.push_back(
        parts::Box({.name = "sponge_block", .half = kSpongeHalf, .rgba = kSpongeColor, .mass = kSpongeMass}));
    builder.AddBody(sponge);
    builder.AddGraspable(Sponge());

    for (int k = 0; k < kDirtSpots; ++k) {
      sim::Body spot;
      spot.name = Spot(k);
      spot.pos = kParked;
      spot.geoms.push_back(
          parts::VisualOnly(parts::Box({.name = Spot(k) + "_geom", .half = kDirtHalf, .rgba = kDirtColor})));
      base.children.push_back(spot);
    }
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    const double s = SpongeScale(e);
    e.PlaceFree(Sponge(), e.ToWorld(kSpongeAt + sim::Vec3(0, 0, s * kSpongeHalf.z() + parts::kRestGap)),
                e.ToWorld(sim::Quat::Identity()));
    e.sim().Forward();
    for (const planner::KeyframeAction& k : Expert(e)) parts::RequireReach(e, k.position, kMinReach, kMaxReach);

    // RLBench's _place_dirt: each spot dropped into the boundary, no minimum distance, no turn
    // (the spot keeps the world's axes, so in the base's frame it is turned by minus its yaw).
    parts::SpawnBoundary boundary(kDirtBoundaryAt, kDirtBoundaryHalf);
    const double unturned = parts::WrapAngle(-e.base_yaw());
    for (int k = 0; k < kDirtSpots; ++k) {
      const parts::SpawnBoundary::Placement p =
          boundary.Place(rng, {kDirtHalf.x(), kDirtHalf.y()}, 0.0, unturned, unturned);
      e.PlaceStatic(Spot(k), sim::Vec3(p.position.x(), p.position.y(), kDirtAboveTable), parts::Yaw(p.yaw));
    }
  }

  ConditionPtr Success(const Episode&) const override { return std::make_shared<AllDirtWiped>(); }

  // RLBench's step(): the spots the sponge's sensor detects are removed.
  void Tick(Episode& e) const override {
    const sim::Simulation& sim = e.sim();
    const sim::Pose sponge = e.BodyPose(Sponge());
    const double s = SpongeScale(e);
    const sim::Vec3 sensor = sponge.position + sponge.orientation * (s * kSensorAt);
    const Eigen::Matrix3d to_sensor = sponge.orientation.toRotationMatrix().transpose();
    bool removed = false;
    for (int k = 0; k < kDirtSpots; ++k) {
      const int b = e.scene().BodyId(Spot(k));
      if (!SpotThere(sim, b) || !Detected(sim, b, sensor, to_sensor, s)) continue;
      e.PlaceStatic(Spot(k), kParked, sim::Quat::Identity());
      removed = true;
    }
    if (removed) e.sim().Forward();  // gone for this tick's success check and observers
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const sim::Pose sponge = e.BodyPose(Sponge());
    const double s = SpongeScale(e);
    const sim::Vec3 grasp = sponge.position + sponge.orientation * (s * kGraspFromSponge);
    const double underside = sponge.position.z() - s * kSpongeHalf.z();
    const double wipe_z = grasp.z() + sim::TableGeometry::kTopZ + kWipeHover - underside;
    std::vector<sim::Vec3> wipe;
    for (const auto& xy : kWipe) {
      sim::Vec3 p = e.ToWorld(sim::Vec3(xy[0], xy[1], 0.0));
      p.z() = wipe_z;
      wipe.push_back(p);
    }
    // The file's hand: tool x along the sponge's x (TopDownGrasp(0) has it towards the robot), or
    // half a turn from it, whichever keeps the wrist nearer the middle of its range.
    const sim::Vec3 sx = sponge.orientation * sim::Vec3::UnitX();
    const double file_yaw = parts::WrapAngle(std::atan2(sx.y(), sx.x()) + M_PI);
    double yaw = file_yaw, best = 1e9;
    for (const double candidate : {file_yaw, parts::WrapAngle(file_yaw + M_PI)}) {
      double worst = std::abs(parts::WristEstimate(e, grasp, candidate));
      for (const sim::Vec3& p : wipe) worst = std::max(worst, std::abs(parts::WristEstimate(e, p, candidate)));
      if (worst < best) {
        best = worst;
        yaw = candidate;
      }
    }
    const sim::Quat hand = TopDownGrasp(yaw);
    std::vector<planner::KeyframeAction> keys;
    keys.push_back(Keyframe(grasp + sim::Vec3(0, 0, s * kAboveGrasp), hand, true));
    keys.push_back(Keyframe(grasp, hand, true, true));
    keys.push_back(Keyframe(grasp, hand, false, true));
    for (const sim::Vec3& p : wipe) keys.push_back(Keyframe(p, hand, false, true));
    return keys;
  }

 private:
  // Whether a corner of the spot's square lies inside the sensor's pyramid (origin `sensor`,
  // `to_sensor` the world-to-sensor rotation, sizes scaled by `s`).
  static bool Detected(const sim::Simulation& sim, int spot, const sim::Vec3& sensor, const Eigen::Matrix3d& to_sensor,
                       double s) {
    const mjData* d = sim.data();
    const sim::Vec3 centre(d->xpos[3 * spot], d->xpos[3 * spot + 1], d->xpos[3 * spot + 2]);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> turn(d->xmat + 9 * spot);
    const double range = s * kSensorRange;
    for (const double cx : {-1.0, 1.0}) {
      for (const double cy : {-1.0, 1.0}) {
        for (const double cz : {-1.0, 1.0}) {
          const sim::Vec3 corner =
              centre + turn * sim::Vec3(cx * kDirtHalf.x(), cy * kDirtHalf.y(), cz * kDirtHalf.z());
          const sim::Vec3 q = to_sensor * (corner - sensor);
          if (q.z() < 0 || q.z() > range) continue;
          const double f = q.z() / range;
          const double hx = s * (kSensorNearHalf[0] + f * (kSensorFarHalf[0] - kSensorNearHalf[0]));
          const double hy = s * (kSensorNearHalf[1] + f * (kSensorFarHalf[1] - kSensorNearHalf[1]));
          if (std::abs(q.x()) <= hx && std::abs(q.y()) <= hy) return true;
        }
      }
    }
    return false;
  }
};

}  // namespace

std::unique_ptr<Task> Make_wipe_desk() { return std::make_unique<WipeDesk>(); }

}  // namespace mjbench::tasks
