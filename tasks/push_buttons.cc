// push_buttons: push one, two or three coloured buttons in the named order (RLBench's
// push_buttons, FORK rlbench/tasks/push_buttons.py).
//
// Three buttons stand inside a boundary on the table, at least 0.1 m apart. Each has a base of its
// colour and a red top plate on a sprung slide joint. The 50 variations walk the colour
// permutations of RLBench's colours without red and lime (18, itertools order): variation i colours
// the buttons with permutation i / 3 and asks for the first 1 + i % 3 of them, in order. Success:
// each asked-for button's joint moved by more than 1 mm, in order.
//
// Simplified: RLBench turns a pressed button's plate green from its per-step code; tasks here have
// no per-step hook, so the plates stay red.
#include <array>
#include <cmath>

#include "tasks/colors.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/hand.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

constexpr int kButtons = 3;
constexpr double kBaseRadius = 0.04;
constexpr double kBaseHeight = 0.025;
constexpr double kPlateRadius = 0.026;
constexpr double kPlateHeight = 0.012;
constexpr double kTravel = 0.012;                       // how far the plate can sink into the base
constexpr double kPress = 0.006;                        // how far the expert pushes it
constexpr double kMinDistance = 0.1;                    // RLBench's SpawnBoundary min_distance
constexpr double kBoundaryX = 0.12, kBoundaryY = 0.15;  // half sizes of the spawn boundary

// RLBench's colours less red and lime: a pressed plate is lit in those.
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
    const sim::Rgba red = {1, 0, 0, 1};
    for (int k = 0; k < kButtons; ++k) {
      sim::Body button;
      button.name = Button(k);
      button.geoms.push_back(parts::Cylinder({.name = Button(k) + "_base",
                                              .radius = kBaseRadius,
                                              .half_length = kBaseHeight / 2,
                                              .pos = {0, 0, kBaseHeight / 2},
                                              .rgba = {0.5, 0.5, 0.5, 1}}));
      sim::Body plate;
      plate.name = Button(k) + "_plate";
      plate.pos = sim::Vec3(0, 0, kBaseHeight);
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
                                             .rgba = red,
                                             .mass = 0.02}));
      button.children.push_back(plate);
      base.children.push_back(button);
    }
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    const auto colors = Permutation(e.variation() / kButtons);
    std::vector<sim::Vec3> placed;
    for (int k = 0; k < kButtons; ++k) {
      e.SetGeomColor(Button(k) + "_base", kColors[colors[k]].rgba());
      sim::Vec3 p;
      for (int tries = 0;; ++tries) {
        if (tries > 100) throw PlacementError("buttons do not fit the boundary");
        p = sim::Vec3(rng.Uniform(-kBoundaryX, kBoundaryX), rng.Uniform(-kBoundaryY, kBoundaryY), 0.0);
        bool far = true;
        for (const sim::Vec3& q : placed) far &= (p - q).norm() >= kMinDistance;
        if (far) break;
      }
      placed.push_back(p);
      if (k < 1 + e.variation() % kButtons) parts::RequireReach(e, e.ToWorld(p));
      // The buttons are children of the task base: PlaceStatic writes the pose in its frame.
      e.PlaceStatic(Button(k), p, sim::Quat::Identity());
      e.SetJoint(Button(k) + "_joint", 0.0);
    }
  }

  ConditionPtr Success(const Episode& e) const override {
    std::vector<ConditionPtr> pushed;
    for (int k = 0; k < 1 + e.variation() % kButtons; ++k) pushed.push_back(JointMoved(Button(k) + "_joint", 0.001));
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
