// sweep_to_dustpan_of_size: sweep the dirt into the tall or the short dustpan with the broom
// (FORK rlbench/tasks/sweep_to_dustpan_of_size.py, new in the PerAct fork).
//
// Laid out where RLBench's scene file has things, in the task base's frame: five flakes of dirt at
// the file's fixed spots (0.05, -0.05), (0.025, 0), (0, -0.05), (0.05, 0) and (0, -0.075); the tall
// dustpan (larger, high walls, an upright pole) centred at (0, -0.30) on the robot's right and the
// short one (smaller, low walls, a stub handle) at (0.044, 0.203) on its left, both fixed and
// facing the dirt. Two variations: the dustpan's size. Success: all five flakes detected on the
// chosen dustpan's floor (a volume as wide and deep as the floor, 0.05 m high for the tall pan
// and 0.03 m for the short one, as RLBench's success_tall / success_short).
//
// The dustpans' floors are raised 3 mm with a shallow ramp at the entry that the flakes slide up.
// The expert grasps the handle from above, turns the broom so that its head faces the chosen
// pan, lowers it behind the dirt and sweeps in one stroke: along the table, up the ramp, into
// the pan. The sloping handle clears the dustpans' walls while the broom turns.
//
// Differences: the dustpans and the broom are ours (RLBench's are meshes: a pan 0.28 x 0.22 m, a
// broom standing in a holder at the back left); the broom lies beyond the dirt, its head on the
// table and its handle sloping up. RLBench turns the base by any yaw; here by at most +-pi/8, and
// it stays near the table's middle, so that the broom's strokes stay in reach (with any yaw the
// expert solved 47 of 50 training episodes, its arm pressing the broom into the table on the short
// pan's side; with +-pi/8, 49).
#include <algorithm>
#include <cmath>

#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

constexpr int kDirt = 5;
const sim::Vec3 kDirtHalf(0.009, 0.009, 0.005);  // flat flakes: a push does not tip them
// Broom, in its own frame: origin at the bristles' bottom centre, x from the head towards the
// handle, which rises from the head's back at kHandleSlope.
const sim::Vec3 kBristlesHalf(0.02, 0.075, 0.012);
const sim::Vec3 kBackHalf(0.02, 0.08, 0.008);
constexpr double kHandleRadius = 0.009;
constexpr double kHandleLength = 0.24;
constexpr double kHandleSlope = M_PI / 6;
const sim::Vec3 kHandleFoot(0.0, 0.0, 0.035);
constexpr double kGripAlong = 0.21;  // where the fingers close, along the handle
sim::Vec3 HandleAxis() { return sim::Vec3(std::cos(kHandleSlope), 0, std::sin(kHandleSlope)); }
// Dustpans, in their own frame: origin at the floor's centre on the table, x from the entry in.
constexpr double kFloorTop = 0.003;
constexpr double kRampLength = 0.02;
constexpr double kWall = 0.004;  // half thickness
struct PanSize {
  const char* name;
  double depth, width, wall_height;
};
const PanSize kPans[] = {{"tall", 0.12, 0.21, 0.06}, {"short", 0.10, 0.18, 0.03}};

// Where the pans' centres stand in the task base's frame, and their yaw (their x, from the entry in,
// points away from the dirt).
const sim::Vec3 kPanAt[] = {{-0.0008, -0.3013, 0}, {0.0435, 0.2032, 0}};
const double kPanYaw[] = {-M_PI / 2, M_PI / 2};
const sim::Vec3 kDirtAt[kDirt] = {{0.05, -0.05, 0}, {0.025, 0, 0}, {0, -0.05, 0}, {0.05, 0, 0}, {0, -0.075, 0}};

std::string Pan(int k) { return std::string("dustpan_") + kPans[k].name; }
double Scale(const Episode& e, const std::string& body) { return e.scene().BodyScale(e.scene().BodyId(body)); }
std::string Dirt(int k) { return "dirt" + std::to_string(k); }

sim::Body MakePan(int k) {
  const PanSize& s = kPans[k];
  const sim::Rgba body = {0.15, 0.45, 0.3, 1}, dark = {0.1, 0.3, 0.2, 1};
  sim::Body pan;
  pan.name = Pan(k);
  const std::string n = pan.name;
  pan.geoms.push_back(parts::Box({.name = n + "_floor",
                                  .half = {s.depth / 2, s.width / 2, kFloorTop / 2},
                                  .pos = {0, 0, kFloorTop / 2},
                                  .rgba = body}));
  // The ramp: a thin plate whose top runs from the table at the entry up to the floor.
  const double angle = std::atan2(kFloorTop, kRampLength), t = 0.0015;
  const sim::Vec3 mid_top(-s.depth / 2 - kRampLength / 2, 0, kFloorTop / 2);
  const sim::Vec3 normal(-std::sin(angle), 0, std::cos(angle));
  pan.geoms.push_back(parts::Box({.name = n + "_ramp",
                                  .half = {std::hypot(kRampLength, kFloorTop) / 2, s.width / 2, t},
                                  .pos = mid_top - t * normal,
                                  .quat = parts::AxisAngle(sim::Vec3::UnitY(), -angle),
                                  .rgba = body}));
  const double h = s.wall_height;
  for (double side : {-1.0, 1.0}) {
    pan.geoms.push_back(parts::Box({.name = n + (side < 0 ? "_wall_right" : "_wall_left"),
                                    .half = {s.depth / 2, kWall, h / 2},
                                    .pos = {0, side * (s.width / 2 + kWall), h / 2},
                                    .rgba = body}));
  }
  pan.geoms.push_back(parts::Box({.name = n + "_wall_back",
                                  .half = {kWall, s.width / 2 + 2 * kWall, h / 2},
                                  .pos = {s.depth / 2 + kWall, 0, h / 2},
                                  .rgba = body}));
  if (k == 0) {  // an upright pole
    pan.geoms.push_back(parts::Cylinder({.name = n + "_pole",
                                         .radius = 0.01,
                                         .half_length = 0.12,
                                         .pos = {s.depth / 2 + kWall, 0, h + 0.12},
                                         .rgba = dark}));
  } else {  // a stub handle sticking out behind
    pan.geoms.push_back(parts::Cylinder({.name = n + "_handle",
                                         .radius = 0.01,
                                         .half_length = 0.04,
                                         .pos = {s.depth / 2 + 2 * kWall + 0.04, 0, h / 2},
                                         .quat = parts::AxisAngle(sim::Vec3::UnitY(), M_PI / 2),
                                         .rgba = dark}));
  }
  return pan;
}

class SweepToDustpanOfSize : public Task {
 public:
  std::string name() const override { return "sweep_to_dustpan_of_size"; }
  int variation_count() const override { return 2; }
  ColosseumObjects colosseum_objects() const override { return {{"broom"}, {"dustpan_tall", "dustpan_short"}}; }
  std::pair<double, double> base_rotation_bounds() const override { return {-M_PI / 8, M_PI / 8}; }
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.12, -0.15, sim::TableGeometry::kTopZ), sim::Vec3(0.2, 0.15, sim::TableGeometry::kTopZ)};
  }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string s = kPans[variation].name;
    return {"sweep dirt to the " + s + " dustpan", "sweep the dirt up into the " + s + " dustpan",
            "use the broom to brush the dirt into the " + s + " dustpan", "clean up the dirt with the " + s + " pan"};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    for (int k = 0; k < 2; ++k) base.children.push_back(MakePan(k));

    sim::Body broom;
    broom.name = "broom";
    broom.joints.push_back(sim::FreeJoint("broom_joint"));
    broom.geoms = {
        parts::Box({.name = "broom_bristles",
                    .half = kBristlesHalf,
                    .pos = {0, 0, kBristlesHalf.z()},
                    .rgba = {0.85, 0.7, 0.35, 1},
                    .mass = 0.15}),
        parts::Box({.name = "broom_back",
                    .half = kBackHalf,
                    .pos = {0, 0, 2 * kBristlesHalf.z() + kBackHalf.z()},
                    .rgba = {0.45, 0.25, 0.1, 1},
                    .mass = 0.05}),
        parts::Cylinder({.name = "broom_handle",
                         .radius = kHandleRadius,
                         .half_length = kHandleLength / 2,
                         .pos = kHandleFoot + kHandleLength / 2 * HandleAxis(),
                         .quat = parts::AxisAngle(sim::Vec3::UnitY(), M_PI / 2 - kHandleSlope),
                         .rgba = {0.6, 0.15, 0.1, 1},
                         .mass = 0.02}),  // light: the broom stands on its bristles
    };
    builder.AddBody(broom);
    builder.AddGraspable("broom");

    for (int k = 0; k < kDirt; ++k) {
      sim::Body d;
      d.name = Dirt(k);
      d.joints.push_back(sim::FreeJoint(Dirt(k) + "_joint"));
      d.geoms.push_back(
          parts::Box({.name = Dirt(k) + "_geom", .half = kDirtHalf, .rgba = {0.3, 0.22, 0.15, 1}, .mass = 0.05}));
      builder.AddBody(d);
    }
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    for (int k = 0; k < kDirt; ++k) {
      const sim::Vec3 p = kDirtAt[k] + sim::Vec3(0, 0, kDirtHalf.z() + parts::kRestGap);
      e.PlaceFree(Dirt(k), e.ToWorld(p), e.ToWorld(sim::Quat::Identity()));
    }
    for (int k = 0; k < 2; ++k) e.PlaceStatic(Pan(k), kPanAt[k], parts::Yaw(kPanYaw[k]));  // base frame
    // The broom beyond the dirt, its handle pointing away from the robot.
    const sim::Vec3 head(0.1 + rng.Uniform(-0.01, 0.01), rng.Uniform(-0.015, 0.015), parts::kRestGap);
    e.PlaceFree("broom", e.ToWorld(head), e.ToWorld(parts::Yaw(rng.Uniform(-0.15, 0.15))));
    e.sim().Forward();
    for (const planner::KeyframeAction& k : Expert(e)) parts::RequireReach(e, k.position);
  }

  ConditionPtr Success(const Episode& e) const override {
    const PanSize& s = kPans[e.variation()];
    // RLBench's success_tall / success_short sensors: the pan's floor, 0.05 / 0.03 m high; a dirt
    // flake touching it counts.
    const double h = s.wall_height < 0.05 ? 0.015 : 0.025;
    const Volume inside{Pan(e.variation()), sim::Vec3(0, 0, h), sim::Vec3(s.depth / 2, s.width / 2, h)};
    std::vector<ConditionPtr> all;
    for (int k = 0; k < kDirt; ++k) all.push_back(Detected(Dirt(k), inside));
    return AllOf(all);
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const sim::Pose broom = e.BodyPose("broom");
    const sim::Vec3 bx = broom.orientation * sim::Vec3::UnitX();
    const double broom_yaw = std::atan2(bx.y(), bx.x());
    // Sizes as scaled (COLOSSEUM's size factors): the broom about its origin under the bristles,
    // the pan about its floor's centre.
    const double broom_scale = Scale(e, "broom"), pan_scale = Scale(e, Pan(e.variation()));
    const sim::Vec3 grasp =
        broom.position + broom.orientation * (broom_scale * (kHandleFoot + kGripAlong * HandleAxis()));

    // The stroke runs along the chosen pan's axis, from behind the farthest flake into the pan.
    const PanSize& size = kPans[e.variation()];
    const sim::Pose pan = e.BodyPose(Pan(e.variation()));
    sim::Vec3 s = pan.orientation * sim::Vec3::UnitX();
    s.z() = 0;
    s.normalize();
    const double turn = parts::WrapAngle(std::atan2(-s.y(), -s.x()) - broom_yaw);  // handle trails the head
    const double table = sim::TableGeometry::kTopZ;
    const double hd = broom_scale * kBristlesHalf.x();
    const double half_depth = pan_scale * size.depth / 2, floor_top = pan_scale * kFloorTop;
    // Head positions (bottom centre) as distance along the stroke from the pan's centre, and
    // height of the bristles above the table.
    double farthest = 0.0;  // of the flakes from the pan's centre, along the stroke
    for (int k = 0; k < kDirt; ++k)
      farthest = std::max(farthest, -(e.BodyPose(Dirt(k)).position - pan.position).dot(s));
    const double ramp_foot = -half_depth - pan_scale * kRampLength;
    const std::vector<std::pair<double, double>> stroke = {
        {-farthest - 0.045, 0.002},                     // behind the dirt
        {ramp_foot - 0.005 - hd, 0.002},                // along the table to the ramp
        {-half_depth - hd, floor_top + 0.0035},         // up the ramp
        {half_depth - 0.045 - hd, floor_top + 0.0035},  // into the pan
    };

    // Either way round of the symmetric grasp; keep the one that keeps the wrist nearer the middle.
    std::vector<planner::KeyframeAction> best;
    double best_cost = 1e9;
    const double y0 = parts::SymmetricYaw(broom_yaw);
    for (double grasp_yaw : {y0, parts::WrapAngle(y0 + M_PI)}) {
      const sim::Quat g = TopDownGrasp(grasp_yaw);
      const sim::Vec3 rel = g.conjugate() * (broom.position - grasp);  // broom origin in the tool frame
      const double sweep_yaw = parts::WrapAngle(grasp_yaw + turn);
      const sim::Quat d = TopDownGrasp(sweep_yaw);
      const sim::Vec3 up(0, 0, 0.1);
      std::vector<planner::KeyframeAction> keys;
      double cost = 0.0;
      auto add = [&](const sim::Vec3& p, double yaw, bool open, bool ignore) {
        keys.push_back(Keyframe(p, TopDownGrasp(yaw), open, ignore));
        cost = std::max(cost, std::abs(parts::WristEstimate(e, p, yaw)));
      };
      add(grasp + up, grasp_yaw, true, false);
      add(grasp, grasp_yaw, true, true);
      add(grasp, grasp_yaw, false, true);
      add(grasp + up, grasp_yaw, false, true);
      for (size_t i = 0; i < stroke.size(); ++i) {
        sim::Vec3 head = pan.position + stroke[i].first * s;
        head.z() = table + stroke[i].second;
        const sim::Vec3 tool = head - d * rel;
        if (i == 0) add(tool + up, sweep_yaw, false, false);
        add(tool, sweep_yaw, false, true);
      }
      if (cost < best_cost) {
        best_cost = cost;
        best = keys;
      }
    }
    return best;
  }
};

}  // namespace

std::unique_ptr<Task> Make_sweep_to_dustpan_of_size() { return std::make_unique<SweepToDustpanOfSize>(); }

}  // namespace mjbench::tasks
