// push_buttons: push one, two or three coloured buttons in the named order (RLBench's
// push_buttons, FORK rlbench/tasks/push_buttons.py).
//
// Laid out as RLBench's scene file has it: three buttons, each a 0.1 m square base of its colour
// (0.021 m tall, sunk 2 mm into the table) under a red round plate (0.056 m across) on a slide
// joint with 10 mm of travel, are dropped one by one into a 0.516 x 0.678 m boundary centred on
// the task base (RLBench's SpawnBoundary: any yaw, footprints apart, centres at least 0.1 m
// apart). RLBench drives the plate's joint with a position-controlled motor back to its upper
// stop; here a spring preloaded against that stop does the same. The 50 variations walk the colour
// permutations of RLBench's colours without red and lime (18, itertools order): variation i colours
// the buttons with permutation i / 3 and asks for the first 1 + i % 3 of them, in order; as in
// RLBench, the buttons not asked for are then recoloured with distinct colours drawn from the 18
// less the asked-for ones, so only the named colours are fixed by the variation. Success:
// each asked-for button's joint moved by more than 1 mm, in order.
//
// The plates stay red, as they do in RLBench: its step() means to turn a pushed plate green, but it
// tests `JointCondition.condition_met() == (True, True)` while that method returns (met, False),
// so the test never holds and RLBench's demos and evaluations never show a lit plate. A policy
// trained on them should not meet a cue here that it never saw there.
#include <algorithm>
#include <array>
#include <cmath>

#include "tasks/colors.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/hand.h"
#include "tasks/parts/reach.h"
#include "tasks/parts/spawn_boundary.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

constexpr int kButtons = 3;
const sim::Vec3 kBaseHalf(0.05, 0.05, 0.0105);
constexpr double kBaseCentreZ = 0.0085;  // on the button's origin, which is on the table
constexpr double kPlateRadius = 0.028;
// The plate and its wrap (RLBench's topPlate and wrap, which move and light together) as one
// cylinder from kPlateBottomZ up, at the joint's upper stop.
constexpr double kPlateBottomZ = 0.0204;
constexpr double kPlateHeight = 0.01;
constexpr double kTravel = 0.010;     // RLBench's range [-0.007, 0.003], shifted so that the upper stop is 0
constexpr double kPress = 0.006;      // how far the expert pushes it
constexpr double kMinDistance = 0.1;  // RLBench's SpawnBoundary min_distance
const Eigen::Vector2d kBoundaryHalf(0.516 / 2, 0.678 / 2);  // push_buttons_boundary
constexpr double kPressedBy = 0.001;                        // RLBench's JointCondition threshold
const sim::Rgba kPlateRed = {1, 0, 0, 1};

// RLBench's colours less red and lime (the plate's colours, red and lit).
std::vector<int> ButtonColors() {
  std::vector<int> out;
  for (int i = 0; i < static_cast<int>(kColors.size()); ++i) {
    const std::string n = kColors[i].name;
    if (n != "red" && n != "lime") out.push_back(i);
  }
  return out;
}

// The k-th 3-permutation of the button colours in itertools.permutations order.
std::array<int, kButtons> Permutation(int k) {
  std::vector<int> pool = ButtonColors();
  std::array<int, kButtons> out{};
  for (int j = 0; j < kButtons; ++j) {
    // Permutations sharing the first j + 1 picks: P(pool - 1, kButtons - j - 1).
    int block = 1;
    for (int m = 1; m < kButtons - j; ++m) block *= static_cast<int>(pool.size()) - m;
    const int pick = k / block;
    k %= block;
    out[j] = pool[pick];
    pool.erase(pool.begin() + pick);
  }
  return out;
}

std::string Button(int k) { return "button" + std::to_string(k); }

class PushButtons : public Task {
 public:
  std::string name() const override { return "push_buttons"; }
  int variation_count() const override { return 50; }  // min(P(18, 3) * 3, 50)
  ColosseumObjects colosseum_objects() const override { return {{"button0", "button1", "button2"}, {}}; }

  std::vector<std::string> Instructions(int variation) const override {
    const auto colors = Permutation(variation / kButtons);
    const int n = 1 + variation % kButtons;
    std::string push = "push the " + std::string(kColors[colors[0]].name) + " button";
    std::string press = "press the " + std::string(kColors[colors[0]].name) + " button";
    std::string base = "push down the button with the " + std::string(kColors[colors[0]].name) + " base";
    for (int k = 1; k < n; ++k) {
      const std::string c = kColors[colors[k]].name;
      push += ", then push the " + c + " button";
      press += ", then press the " + c + " button";
      base += ", then the " + c + " one";
    }
    return {push, press, base};
  }

  void Build(sim::SceneBuilder&, sim::Body& base) const override {
    for (int k = 0; k < kButtons; ++k) {
      sim::Body button;
      button.name = Button(k);
      button.geoms.push_back(parts::Box(
          {.name = Button(k) + "_base", .half = kBaseHalf, .pos = {0, 0, kBaseCentreZ}, .rgba = {0.5, 0.5, 0.5, 1}}));
      sim::Body plate;
      plate.name = Button(k) + "_plate";
      plate.pos = sim::Vec3(0, 0, kPlateBottomZ);
      // A spring preloaded against the upper stop: its rest position (springref) lies above the
      // joint's range, so the plate sits up with a force (0.45 N, twice its weight) and a press
      // has to overcome it, like a real button.
      plate.joints.push_back(sim::Joint{.name = Button(k) + "_joint",
                                        .type = sim::JointType::kSlide,
                                        .axis = sim::Vec3::UnitZ(),
                                        .range = std::array<double, 2>{-kTravel, 0.0},
                                        .damping = 0.5,
                                        .stiffness = 15.0,
                                        .springref = 0.03});
      plate.geoms.push_back(parts::Cylinder({.name = Button(k) + "_top",
                                             .radius = kPlateRadius,
                                             .half_length = kPlateHeight / 2,
                                             .pos = {0, 0, kPlateHeight / 2},
                                             .rgba = kPlateRed,
                                             .mass = 0.02}));
      button.children.push_back(plate);
      base.children.push_back(button);
    }
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    const int asked = 1 + e.variation() % kButtons;
    std::array<int, kButtons> colors = Permutation(e.variation() / kButtons);
    std::vector<int> spare = ButtonColors();
    for (int k = 0; k < asked; ++k) spare.erase(std::find(spare.begin(), spare.end(), colors[k]));
    for (int k = asked; k < kButtons; ++k) {
      const auto pick = spare.begin() + static_cast<long>(rng.Below(spare.size()));
      colors[k] = *pick;
      spare.erase(pick);
    }
    parts::SpawnBoundary boundary(Eigen::Vector2d::Zero(), kBoundaryHalf);
    for (int k = 0; k < kButtons; ++k) {
      e.SetGeomColor(Button(k) + "_base", kColors[colors[k]].rgba());
      const parts::SpawnBoundary::Placement at = boundary.Place(rng, kBaseHalf.head<2>(), kMinDistance);
      const sim::Vec3 p(at.position.x(), at.position.y(), 0.0);
      if (k < asked) parts::RequireReach(e, e.ToWorld(p));
      // The buttons are children of the task base: PlaceStatic writes the pose in its frame.
      e.PlaceStatic(Button(k), p, parts::Yaw(at.yaw));
      e.SetJoint(Button(k) + "_joint", 0.0);
    }
  }

  ConditionPtr Success(const Episode& e) const override {
    std::vector<ConditionPtr> pushed;
    for (int k = 0; k < 1 + e.variation() % kButtons; ++k) {
      pushed.push_back(JointMoved(Button(k) + "_joint", kPressedBy));
    }
    return AllOf(pushed, /*order_matters=*/true);
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    // Closed fingers from above: hover, press the plate down by kPress, come back up.
    std::vector<planner::KeyframeAction> out;
    const sim::Quat down = TopDownGrasp(0.0);
    for (int k = 0; k < 1 + e.variation() % kButtons; ++k) {
      const double plate_height = e.scene().BodyScale(e.scene().BodyId(Button(k))) * kPlateHeight;  // as scaled
      const sim::Vec3 top = e.BodyPose(Button(k) + "_plate").position + sim::Vec3(0, 0, plate_height);
      const sim::Vec3 press = top + sim::Vec3(0, 0, parts::kToolAboveFingertips - kPress);
      out.push_back(Keyframe(press + sim::Vec3(0, 0, 0.08), down, false));
      out.push_back(Keyframe(press, down, false, true));
      out.push_back(Keyframe(press + sim::Vec3(0, 0, 0.08), down, false, true));
    }
    return out;
  }
};

}  // namespace

std::unique_ptr<Task> Make_push_buttons() { return std::make_unique<PushButtons>(); }

}  // namespace mjbench::tasks
