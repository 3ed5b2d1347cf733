#include "policy/flow2act/inputs.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include <Eigen/Geometry>

#include "sim/scene.h"

namespace mjbench::flow2act {
namespace {

// remove_table drops cloud points lower than this above the table top: the plane and its noise, while a 6 cm
// block keeps its upper 5 cm.
constexpr double kTableClearance = 0.01;

// 6D of a rotation matrix: its first two columns (geometry.h's order).
void Write6D(const Eigen::Matrix3d& R, float* out) {
  for (int c = 0; c < 2; ++c) {
    for (int r = 0; r < 3; ++r) out[3 * c + r] = static_cast<float>(R(r, c));
  }
}

float NormalizeAxis(double v, const Workspace& w, int axis) {
  return static_cast<float>(2 * (v - w.min[axis]) / (w.max[axis] - w.min[axis]) - 1);
}

bool InWorkspace(const Eigen::Vector3d& p, const Workspace& w) {
  for (int i = 0; i < 3; ++i) {
    if (!(p[i] >= w.min[i] && p[i] <= w.max[i])) return false;  // also false for NaN
  }
  return true;
}

// The scene motion of one augmented sample: p -> R (p - c) + c + t, c the workspace centre.
struct SceneMotion {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  Eigen::Vector3d Apply(const Eigen::Vector3d& p) const { return R * (p - centre) + centre + shift; }
};

}  // namespace

std::vector<std::string> Tokenize(const std::string& text) {
  std::vector<std::string> words;
  std::string word;
  for (char ch : text) {
    if (std::isalnum(static_cast<unsigned char>(ch))) {
      word += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    } else if (!word.empty()) {
      words.push_back(word);
      word.clear();
    }
  }
  if (!word.empty()) words.push_back(word);
  return words;
}

Vocabulary Vocabulary::FromInstructions(const std::vector<std::string>& instructions) {
  std::set<std::string> seen;
  for (const std::string& s : instructions) {
    for (const std::string& w : Tokenize(s)) seen.insert(w);
  }
  Vocabulary v;
  v.words.insert(v.words.end(), seen.begin(), seen.end());  // sorted: the same instructions, the same ids
  return v;
}

std::vector<int64_t> Vocabulary::Encode(const std::string& text, int64_t max_tokens) const {
  std::map<std::string, int64_t> index;
  for (size_t i = 0; i < words.size(); ++i) index[words[i]] = static_cast<int64_t>(i);
  std::vector<int64_t> ids;
  for (const std::string& w : Tokenize(text)) {
    if (static_cast<int64_t>(ids.size()) == max_tokens) break;
    const auto it = index.find(w);
    ids.push_back(it == index.end() ? 1 : it->second);
  }
  ids.resize(max_tokens, 0);
  return ids;
}

GripperPose PoseOf(const sim::LowDimState& s) {
  return GripperPose{s.gripper_position, s.gripper_orientation, s.gripper_open};
}

std::vector<GripperPose> PadHistory(const std::vector<GripperPose>& poses, int64_t length) {
  if (poses.empty()) throw std::invalid_argument("PadHistory: no gripper pose");
  std::vector<GripperPose> out;
  const int64_t n = static_cast<int64_t>(poses.size());
  for (int64_t i = n - length; i < n; ++i) out.push_back(poses[std::max<int64_t>(i, 0)]);
  return out;
}

RawSample SampleFromObservation(const sim::Observation& obs, const ModelConfig& model,
                                const std::vector<GripperPose>& history, const std::vector<std::string>& instructions) {
  RawSample s;
  for (const std::string& name : model.cameras) {
    const sim::CameraFrame& f = obs.camera(name);
    if (f.camera.width != model.image_size || f.camera.height != model.image_size) {
      throw std::invalid_argument("camera '" + name + "' is " + std::to_string(f.camera.width) + "x" +
                                  std::to_string(f.camera.height) + "; the model expects " +
                                  std::to_string(model.image_size) + "x" + std::to_string(model.image_size));
    }
    if (f.rgb.size() != f.pixels() * 3 || f.points.size() != f.pixels() * 3) {
      throw std::invalid_argument("camera '" + name + "' has no RGB or no point cloud; Flow2Act needs both");
    }
    s.rgb.push_back(f.rgb);
    s.xyz.push_back(f.points);
  }
  s.history = PadHistory(history, model.history);
  s.instructions = instructions;
  return s;
}

torch::Tensor ImagesOf(const RawSample& sample, int64_t S) {
  const int64_t C = static_cast<int64_t>(sample.rgb.size());
  torch::Tensor images = torch::empty({C, 3, S, S}, torch::kFloat32);
  float* rgb = images.data_ptr<float>();
  for (int64_t c = 0; c < C; ++c) {
    if (static_cast<int64_t>(sample.rgb[c].size()) != S * S * 3) {
      throw std::invalid_argument("sample camera " + std::to_string(c) + " is not " + std::to_string(S) + "x" +
                                  std::to_string(S));
    }
    for (int64_t px = 0; px < S * S; ++px) {
      for (int64_t k = 0; k < 3; ++k) rgb[(c * 3 + k) * S * S + px] = sample.rgb[c][3 * px + k] / 255.0f;
    }
  }
  return images;
}

Features Featurize(const RawSample& sample, const ModelConfig& model, const Workspace& workspace,
                   const Vocabulary& vocab, const FeaturizeOptions& options, sim::Rng& rng) {
  const int64_t S = model.image_size, C = static_cast<int64_t>(sample.rgb.size());
  const int64_t grid = S / kPatch, patches = grid * grid;
  if (C != static_cast<int64_t>(model.cameras.size())) {
    throw std::invalid_argument("sample has " + std::to_string(C) + " cameras; the model expects " +
                                std::to_string(model.cameras.size()));
  }

  SceneMotion motion;
  for (int i = 0; i < 3; ++i) motion.centre[i] = 0.5 * (workspace.min[i] + workspace.max[i]);
  if (options.augment) {
    const AugmentConfig& a = options.augment_config;
    const double yaw = rng.Uniform(-a.yaw_deg, a.yaw_deg) * M_PI / 180.0;
    motion.R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (int i = 0; i < 3; ++i) motion.shift[i] = rng.Uniform(-a.translate, a.translate);
  }
  const double jitter = options.augment ? options.augment_config.point_jitter : 0.0;

  Features out;
  out.feature_index = sample.feature_index;
  out.rgb = ImagesOf(sample, S);
  out.patch_pos = torch::zeros({C * patches, 3}, torch::kFloat32);
  out.patch_has = torch::zeros({C * patches}, torch::kFloat32);
  std::vector<float> cloud;  // valid points: x y z r g b (normalised xyz)
  float* ppos = out.patch_pos.data_ptr<float>();
  float* phas = out.patch_has.data_ptr<float>();
  for (int64_t c = 0; c < C; ++c) {
    if (static_cast<int64_t>(sample.rgb[c].size()) != S * S * 3 ||
        static_cast<int64_t>(sample.xyz[c].size()) != S * S * 3) {
      throw std::invalid_argument("sample camera " + std::to_string(c) + " is not " + std::to_string(S) + "x" +
                                  std::to_string(S));
    }
    std::vector<int> patch_count(patches, 0);
    for (int64_t v = 0; v < S; ++v) {
      for (int64_t u = 0; u < S; ++u) {
        const int64_t px = v * S + u;
        const Eigen::Vector3d p(sample.xyz[c][3 * px], sample.xyz[c][3 * px + 1], sample.xyz[c][3 * px + 2]);
        if (!p.allFinite()) continue;
        const Eigen::Vector3d q = motion.Apply(p);
        if (!InWorkspace(q, workspace)) continue;
        // The table plane, judged before the augmentation moves the scene. Patches keep its points (a patch's
        // position is where its pixels are); only the cloud loses them.
        const bool on_table = model.remove_table && p.z() < sim::TableGeometry::kTopZ + kTableClearance;
        const int64_t patch = c * patches + (v / kPatch) * grid + (u / kPatch);
        float n[3];
        for (int k = 0; k < 3; ++k) {
          n[k] = NormalizeAxis(q[k], workspace, k);
          ppos[3 * patch + k] += n[k];
        }
        ++patch_count[patch - c * patches];
        if (on_table) continue;
        for (int k = 0; k < 3; ++k) {
          const double jittered = jitter > 0 ? q[k] + rng.Uniform(-jitter, jitter) : q[k];
          cloud.push_back(NormalizeAxis(jittered, workspace, k));
        }
        for (int k = 0; k < 3; ++k) cloud.push_back(sample.rgb[c][3 * px + k] / 255.0f);
      }
    }
    for (int64_t p = 0; p < patches; ++p) {
      if (patch_count[p] == 0) continue;
      for (int k = 0; k < 3; ++k) ppos[3 * (c * patches + p) + k] /= patch_count[p];
      phas[c * patches + p] = 1;
    }
  }

  // A fixed number of points: a seeded subset without replacement, or repeats when there are too few.
  const int64_t valid = static_cast<int64_t>(cloud.size() / 6), N = model.points;
  out.points = torch::zeros({N, 6}, torch::kFloat32);
  if (valid > 0) {
    std::vector<int64_t> order(valid);
    for (int64_t i = 0; i < valid; ++i) order[i] = i;
    for (int64_t i = 0; i < std::min(N, valid); ++i) {  // partial Fisher-Yates
      const int64_t j = i + static_cast<int64_t>(rng.Uniform() * static_cast<double>(valid - i));
      std::swap(order[i], order[std::min(j, valid - 1)]);
    }
    float* pts = out.points.data_ptr<float>();
    for (int64_t i = 0; i < N; ++i) {
      const int64_t src = order[i % valid];
      std::copy(cloud.begin() + 6 * src, cloud.begin() + 6 * src + 6, pts + 6 * i);
    }
  }

  // Gripper history: normalised position, 6D rotation, open.
  const int64_t H = static_cast<int64_t>(sample.history.size());
  out.history = torch::empty({H, kPoseDim}, torch::kFloat32);
  float* hist = out.history.data_ptr<float>();
  for (int64_t h = 0; h < H; ++h) {
    const GripperPose& g = sample.history[h];
    const Eigen::Vector3d p = motion.Apply(g.position);
    for (int k = 0; k < 3; ++k) hist[h * kPoseDim + k] = NormalizeAxis(p[k], workspace, k);
    Write6D(motion.R * g.orientation.normalized().toRotationMatrix(), hist + h * kPoseDim + 3);
    hist[h * kPoseDim + 9] = g.open ? 1.0f : 0.0f;
  }

  // Instruction: the first template, or (augmenting) any of them.
  std::string instruction = sample.instructions.empty() ? "" : sample.instructions.front();
  if (options.random_instruction && sample.instructions.size() > 1) {
    instruction =
        sample
            .instructions[static_cast<size_t>(rng.Uniform() * sample.instructions.size()) % sample.instructions.size()];
  }
  out.text = torch::tensor(vocab.Encode(instruction, model.text_max_tokens), torch::kInt64);

  out.action = torch::zeros({kActionDim}, torch::kFloat32);
  if (sample.action) {
    const planner::KeyframeAction& a = *sample.action;
    const Eigen::Vector3d p = motion.Apply(a.position);
    float* act = out.action.data_ptr<float>();
    for (int k = 0; k < 3; ++k) act[k] = NormalizeAxis(p[k], workspace, k);
    Write6D(motion.R * a.orientation.normalized().toRotationMatrix(), act + 3);
    out.open = a.gripper_open ? 1.0f : 0.0f;
    out.ignore_collisions = a.ignore_collisions ? 1.0f : 0.0f;
  }
  return out;
}

Batch Collate(const std::vector<Features>& samples) {
  if (samples.empty()) throw std::invalid_argument("Collate: empty batch");
  auto stack = [&](auto field) {
    std::vector<torch::Tensor> parts;
    for (const Features& f : samples) parts.push_back(field(f));
    return torch::stack(parts);
  };
  Batch b;
  b.rgb = stack([](const Features& f) { return f.rgb; });
  b.points = stack([](const Features& f) { return f.points; });
  b.patch_pos = stack([](const Features& f) { return f.patch_pos; });
  b.patch_has = stack([](const Features& f) { return f.patch_has; });
  b.history = stack([](const Features& f) { return f.history; });
  b.text = stack([](const Features& f) { return f.text; });
  b.action = stack([](const Features& f) { return f.action; });
  std::vector<float> open, ign;
  std::vector<int64_t> index;
  for (const Features& f : samples) {
    open.push_back(f.open);
    ign.push_back(f.ignore_collisions);
    index.push_back(f.feature_index);
  }
  b.open = torch::tensor(open);
  b.ignore_collisions = torch::tensor(ign);
  b.feature_index = torch::tensor(index, torch::kInt64);
  return b;
}

planner::KeyframeAction ActionFromPrediction(const torch::Tensor& action9, bool open, bool ignore_collisions,
                                             const Workspace& workspace) {
  using torch::indexing::Slice;
  const auto a = action9.detach().to(torch::kFloat64).reshape({kActionDim});
  const auto pos = workspace.Denormalize(a.index({Slice(0, 3)}));
  const auto R = RotationFrom6D(a.index({Slice(3, 9)}));
  const auto q = RotationToQuaternion(R);  // w x y z
  planner::KeyframeAction out;
  const sim::Bounds bounds = sim::ActionBounds();
  for (int k = 0; k < 3; ++k) out.position[k] = std::clamp(pos[k].item<double>(), bounds.min[k], bounds.max[k]);
  out.orientation = sim::Quat(q[0].item<double>(), q[1].item<double>(), q[2].item<double>(), q[3].item<double>());
  out.gripper_open = open;
  out.ignore_collisions = ignore_collisions;
  return out;
}

torch::Tensor ActionToVector(const planner::KeyframeAction& action, const Workspace& workspace) {
  auto v = torch::empty({kActionDim}, torch::kFloat32);
  float* p = v.data_ptr<float>();
  for (int k = 0; k < 3; ++k) p[k] = NormalizeAxis(action.position[k], workspace, k);
  Write6D(action.orientation.normalized().toRotationMatrix(), p + 3);
  return v;
}

}  // namespace mjbench::flow2act
