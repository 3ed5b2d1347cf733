#include "tasks/conditions.h"

#include <cmath>
#include <stdexcept>

#include "planner/volume_overlap.h"
#include "sim/gripper.h"

namespace mjbench::tasks {
namespace {

planner::SolidVolume WorldVolume(const sim::Simulation& sim, const Volume& volume) {
  sim::Pose frame;
  if (volume.body != "world") frame = sim.BodyPose(sim.scene().BodyId(volume.body));
  planner::SolidVolume out;
  out.shape =
      volume.shape == Volume::Shape::kBox ? planner::SolidVolume::Shape::kBox : planner::SolidVolume::Shape::kCylinder;
  out.pose.linear() = (frame.orientation * volume.orientation).toRotationMatrix();
  out.pose.translation() = frame.position + frame.orientation * volume.centre;
  out.half_extents = volume.half_extents;
  return out;
}

int JointId(const sim::Simulation& sim, const std::string& name) {
  const int id = mj_name2id(sim.model(), mjOBJ_JOINT, name.c_str());
  if (id < 0) throw std::invalid_argument("condition names unknown joint '" + name + "'");
  return id;
}

class JointMovedCondition : public Condition {
 public:
  JointMovedCondition(std::string joint, double threshold) : joint_(std::move(joint)), threshold_(threshold) {}
  void Reset(const sim::Simulation& sim) override {
    adr_ = sim.model()->jnt_qposadr[JointId(sim, joint_)];
    start_ = sim.data()->qpos[adr_];
  }
  bool Met(const sim::Simulation& sim) override {
    return adr_ >= 0 && std::abs(sim.data()->qpos[adr_] - start_) > threshold_;
  }
  std::string Describe() const override {
    return "joint " + joint_ + " moved by more than " + std::to_string(threshold_);
  }

 private:
  std::string joint_;
  double threshold_;
  int adr_ = -1;
  double start_ = 0.0;
};

class DetectedCondition : public Condition {
 public:
  DetectedCondition(std::vector<std::string> bodies, Volume volume, int n, bool negated)
      : bodies_(std::move(bodies)), volume_(std::move(volume)), n_(n), negated_(negated) {}
  void Reset(const sim::Simulation& sim) override {
    overlaps_.clear();
    for (const std::string& b : bodies_) overlaps_.emplace_back(sim.model(), sim.scene().BodyId(b));
  }
  bool Met(const sim::Simulation& sim) override {
    const planner::SolidVolume volume = WorldVolume(sim, volume_);
    int inside = 0;
    for (planner::BodyOverlap& body : overlaps_) inside += body.Overlaps(sim.data(), volume) ? 1 : 0;
    return (inside >= n_) != negated_;
  }
  std::string Describe() const override {
    std::string what =
        bodies_.size() == 1 ? bodies_[0] : std::to_string(n_) + " of " + std::to_string(bodies_.size()) + " bodies";
    return what + (negated_ ? " not" : "") + " inside a volume of " + volume_.body;
  }

 private:
  std::vector<std::string> bodies_;
  Volume volume_;
  int n_;
  bool negated_;
  std::vector<planner::BodyOverlap> overlaps_;
};

class NothingGraspedCondition : public Condition {
 public:
  bool Met(const sim::Simulation& sim) override { return sim::GraspedBodies(sim.scene()).empty(); }
  std::string Describe() const override { return "nothing grasped"; }
};

class GraspedCondition : public Condition {
 public:
  explicit GraspedCondition(std::string body) : body_(std::move(body)) {}
  void Reset(const sim::Simulation& sim) override { id_ = sim.scene().BodyId(body_); }
  bool Met(const sim::Simulation& sim) override {
    for (int b : sim::GraspedBodies(sim.scene())) {
      if (b == id_) return true;
    }
    return false;
  }
  std::string Describe() const override { return body_ + " grasped"; }

 private:
  std::string body_;
  int id_ = -1;
};

class AllOfCondition : public Condition {
 public:
  AllOfCondition(std::vector<ConditionPtr> c, bool ordered) : conditions_(std::move(c)), ordered_(ordered) {}
  void Reset(const sim::Simulation& sim) override {
    for (auto& c : conditions_) c->Reset(sim);
    progress_ = 0;
  }
  bool Met(const sim::Simulation& sim) override {
    if (!ordered_) {
      bool all = true;
      for (auto& c : conditions_) all &= c->Met(sim);
      return all;
    }
    // Ordered: advance through the list; a later condition met out of turn does not count.
    while (progress_ < conditions_.size() && conditions_[progress_]->Met(sim)) ++progress_;
    return progress_ == conditions_.size();
  }
  std::string Describe() const override {
    std::string s = ordered_ ? "in order: " : "all of: ";
    for (size_t i = 0; i < conditions_.size(); ++i) s += (i ? "; " : "") + conditions_[i]->Describe();
    return s;
  }

 private:
  std::vector<ConditionPtr> conditions_;
  bool ordered_;
  size_t progress_ = 0;
};

class AnyOfCondition : public Condition {
 public:
  explicit AnyOfCondition(std::vector<ConditionPtr> c) : conditions_(std::move(c)) {}
  void Reset(const sim::Simulation& sim) override {
    for (auto& c : conditions_) c->Reset(sim);
  }
  bool Met(const sim::Simulation& sim) override {
    bool any = false;
    for (auto& c : conditions_) any |= c->Met(sim);  // every one is queried: ordered sets keep state
    return any;
  }
  std::string Describe() const override {
    std::string s = "any of: ";
    for (size_t i = 0; i < conditions_.size(); ++i) s += (i ? "; " : "") + conditions_[i]->Describe();
    return s;
  }

 private:
  std::vector<ConditionPtr> conditions_;
};

}  // namespace

Volume Cylinder(const std::string& body, const sim::Vec3& centre, double radius, double half_height,
                const sim::Quat& orientation) {
  return Volume{.body = body,
                .centre = centre,
                .half_extents = sim::Vec3(radius, radius, half_height),
                .orientation = orientation,
                .shape = Volume::Shape::kCylinder};
}

ConditionPtr JointMoved(const std::string& joint, double threshold) {
  return std::make_shared<JointMovedCondition>(joint, threshold);
}
ConditionPtr Detected(const std::string& body, const Volume& volume, bool negated) {
  return std::make_shared<DetectedCondition>(std::vector<std::string>{body}, volume, 1, negated);
}
ConditionPtr DetectedSeveral(const std::vector<std::string>& bodies, const Volume& volume, int n) {
  return std::make_shared<DetectedCondition>(bodies, volume, n, false);
}
ConditionPtr NothingGrasped() { return std::make_shared<NothingGraspedCondition>(); }
ConditionPtr Grasped(const std::string& body) { return std::make_shared<GraspedCondition>(body); }
ConditionPtr AllOf(std::vector<ConditionPtr> conditions, bool order_matters) {
  return std::make_shared<AllOfCondition>(std::move(conditions), order_matters);
}
ConditionPtr AnyOf(std::vector<ConditionPtr> conditions) {
  return std::make_shared<AnyOfCondition>(std::move(conditions));
}

}  // namespace mjbench::tasks
