#include "policy/flow2act/config.h"

#include <fstream>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace mjbench::flow2act {
namespace {

using nlohmann::json;

// Reads the fields of one JSON object into a struct, remembering which keys it knew so that the
// leftover (misspelt) ones are reported with their path.
class ObjectReader {
 public:
  ObjectReader(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object()) throw std::invalid_argument("config: '" + path_ + "' must be an object");
  }
  ~ObjectReader() noexcept(false) {
    if (std::uncaught_exceptions()) return;
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (!known_.count(it.key())) {
        std::string list;
        for (const std::string& k : known_) list += (list.empty() ? "" : ", ") + k;
        throw std::invalid_argument("config: unknown key '" + Path(it.key()) + "' (known: " + list + ")");
      }
    }
  }

  template <typename T>
  void Read(const char* key, T* value) {
    known_.insert(key);
    if (!j_.contains(key)) return;
    try {
      *value = j_.at(key).get<T>();
    } catch (const json::exception&) {
      throw std::invalid_argument("config: '" + Path(key) + "' = " + j_.at(key).dump() + " has the wrong type");
    }
  }
  // A nested object, read by `fn(const json&, path)`.
  template <typename Fn>
  void Object(const char* key, Fn fn) {
    known_.insert(key);
    if (j_.contains(key)) fn(j_.at(key), Path(key));
  }

 private:
  std::string Path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const json& j_;
  std::string path_;
  std::set<std::string> known_;
};

void ReadFusion(const json& j, const std::string& path, FusionConfig* f) {
  ObjectReader r(j, path);
  r.Read("kind", &f->kind);
  r.Read("layers", &f->layers);
  r.Read("d_state", &f->d_state);
  r.Read("headdim", &f->headdim);
  r.Read("expand", &f->expand);
  r.Read("d_conv", &f->d_conv);
  r.Read("chunk", &f->chunk);
  r.Read("spatial_injection", &f->spatial_injection);
  r.Read("heads", &f->heads);
  r.Read("mlp_ratio", &f->mlp_ratio);
}

void ReadModel(const json& j, const std::string& path, ModelConfig* m) {
  ObjectReader r(j, path);
  r.Read("cameras", &m->cameras);
  r.Read("image_size", &m->image_size);
  r.Read("backbone", &m->backbone);
  r.Read("radio_weights", &m->radio_weights);
  r.Read("scratch_channels", &m->scratch_channels);
  r.Read("d_model", &m->d_model);
  r.Object("fusion", [&](const json& o, const std::string& p) { ReadFusion(o, p, &m->fusion); });
  r.Read("points", &m->points);
  r.Read("geo_tokens", &m->geo_tokens);
  r.Read("group_size", &m->group_size);
  r.Read("remove_table", &m->remove_table);
  r.Read("image_tokens", &m->image_tokens);
  r.Read("relative_spatial", &m->relative_spatial);
  r.Read("target_pointer", &m->target_pointer);
  r.Read("pointer_tokens", &m->pointer_tokens);
  r.Read("pointer_residual", &m->pointer_residual);
  r.Read("pointer_query", &m->pointer_query);
  r.Read("drs", &m->drs);
  r.Read("drs_r0", &m->drs_r0);
  r.Read("drs_r_min", &m->drs_r_min);
  r.Read("drs_global_above", &m->drs_global_above);
  // Configs and checkpoints from before the switch: every one of them ran with FlowRAM's rule.
  if (j.contains("drs_global_above") && !j.contains("drs_global_at_high_noise")) m->drs_global_at_high_noise = true;
  r.Read("drs_global_at_high_noise", &m->drs_global_at_high_noise);
  r.Read("curriculum_fraction", &m->curriculum_fraction);
  r.Read("text_max_tokens", &m->text_max_tokens);
  r.Read("text_layers", &m->text_layers);
  r.Read("text_embeddings", &m->text_embeddings);
  r.Read("history", &m->history);
  r.Read("head", &m->head);
  r.Read("head_hidden", &m->head_hidden);
  r.Read("workspace_margin", &m->workspace_margin);
}

void ReadObjective(const json& j, const std::string& path, ObjectiveConfig* o) {
  ObjectReader r(j, path);
  r.Read("time_distribution", &o->time_distribution);
  r.Read("time_mean", &o->time_mean);
  r.Read("time_std", &o->time_std);
  r.Read("fraction_r_equals_t", &o->fraction_r_equals_t);
  r.Read("fraction_r_zero", &o->fraction_r_zero);
  r.Read("adaptive_p", &o->adaptive_p);
  r.Read("adaptive_c", &o->adaptive_c);
  r.Read("flow_matching_time_mean", &o->flow_matching_time_mean);
  r.Read("flow_matching_time_std", &o->flow_matching_time_std);
  r.Read("open_weight", &o->open_weight);
  r.Read("ignore_collisions_weight", &o->ignore_collisions_weight);
  r.Read("pointer_weight", &o->pointer_weight);
}

void ReadAugment(const json& j, const std::string& path, AugmentConfig* a) {
  ObjectReader r(j, path);
  r.Read("translate", &a->translate);
  r.Read("yaw_deg", &a->yaw_deg);
  r.Read("point_jitter", &a->point_jitter);
  r.Read("random_instruction", &a->random_instruction);
}

void ReadTrain(const json& j, const std::string& path, TrainConfig* t) {
  ObjectReader r(j, path);
  r.Read("steps", &t->steps);
  r.Read("batch", &t->batch);
  r.Read("lr", &t->lr);
  r.Read("warmup", &t->warmup);
  r.Read("weight_decay", &t->weight_decay);
  r.Read("ema_decay", &t->ema_decay);
  r.Read("grad_clip", &t->grad_clip);
  r.Read("seed", &t->seed);
  r.Read("loader_threads", &t->loader_threads);
  r.Read("log_every", &t->log_every);
  r.Read("checkpoint_every", &t->checkpoint_every);
  r.Object("augment", [&](const json& o, const std::string& p) { ReadAugment(o, p, &t->augment); });
}

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("config: " + what);
}

}  // namespace

Flow2ActConfig ConfigFromJson(const json& j) {
  Flow2ActConfig c;
  {
    ObjectReader r(j, "");
    r.Read("name", &c.name);
    r.Object("model", [&](const json& o, const std::string& p) { ReadModel(o, p, &c.model); });
    r.Object("objective", [&](const json& o, const std::string& p) { ReadObjective(o, p, &c.objective); });
    r.Object("train", [&](const json& o, const std::string& p) { ReadTrain(o, p, &c.train); });
  }
  Validate(c);
  return c;
}

json ToJson(const Flow2ActConfig& c) {
  const ModelConfig& m = c.model;
  const FusionConfig& f = m.fusion;
  const ObjectiveConfig& o = c.objective;
  const TrainConfig& t = c.train;
  const AugmentConfig& a = t.augment;
  return json{
      {"name", c.name},
      {"model",
       {{"cameras", m.cameras},
        {"image_size", m.image_size},
        {"backbone", m.backbone},
        {"radio_weights", m.radio_weights},
        {"scratch_channels", m.scratch_channels},
        {"d_model", m.d_model},
        {"fusion",
         {{"kind", f.kind},
          {"layers", f.layers},
          {"d_state", f.d_state},
          {"headdim", f.headdim},
          {"expand", f.expand},
          {"d_conv", f.d_conv},
          {"chunk", f.chunk},
          {"spatial_injection", f.spatial_injection},
          {"heads", f.heads},
          {"mlp_ratio", f.mlp_ratio}}},
        {"points", m.points},
        {"geo_tokens", m.geo_tokens},
        {"group_size", m.group_size},
        {"remove_table", m.remove_table},
        {"image_tokens", m.image_tokens},
        {"relative_spatial", m.relative_spatial},
        {"target_pointer", m.target_pointer},
        {"pointer_tokens", m.pointer_tokens},
        {"pointer_residual", m.pointer_residual},
        {"pointer_query", m.pointer_query},
        {"drs", m.drs},
        {"drs_r0", m.drs_r0},
        {"drs_r_min", m.drs_r_min},
        {"drs_global_at_high_noise", m.drs_global_at_high_noise},
        {"drs_global_above", m.drs_global_above},
        {"curriculum_fraction", m.curriculum_fraction},
        {"text_max_tokens", m.text_max_tokens},
        {"text_layers", m.text_layers},
        {"text_embeddings", m.text_embeddings},
        {"history", m.history},
        {"head", m.head},
        {"head_hidden", m.head_hidden},
        {"workspace_margin", m.workspace_margin}}},
      {"objective",
       {{"time_distribution", o.time_distribution},
        {"time_mean", o.time_mean},
        {"time_std", o.time_std},
        {"fraction_r_equals_t", o.fraction_r_equals_t},
        {"fraction_r_zero", o.fraction_r_zero},
        {"adaptive_p", o.adaptive_p},
        {"adaptive_c", o.adaptive_c},
        {"flow_matching_time_mean", o.flow_matching_time_mean},
        {"flow_matching_time_std", o.flow_matching_time_std},
        {"open_weight", o.open_weight},
        {"ignore_collisions_weight", o.ignore_collisions_weight},
        {"pointer_weight", o.pointer_weight}}},
      {"train",
       {{"steps", t.steps},
        {"batch", t.batch},
        {"lr", t.lr},
        {"warmup", t.warmup},
        {"weight_decay", t.weight_decay},
        {"ema_decay", t.ema_decay},
        {"grad_clip", t.grad_clip},
        {"seed", t.seed},
        {"loader_threads", t.loader_threads},
        {"log_every", t.log_every},
        {"checkpoint_every", t.checkpoint_every},
        {"augment",
         {{"translate", a.translate},
          {"yaw_deg", a.yaw_deg},
          {"point_jitter", a.point_jitter},
          {"random_instruction", a.random_instruction}}}}},
  };
}

Flow2ActConfig LoadConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("config '" + path + "': cannot be read");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw std::invalid_argument("config '" + path + "': not JSON (" + e.what() + ")");
  }
  try {
    return ConfigFromJson(j);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

void Validate(const Flow2ActConfig& c) {
  const ModelConfig& m = c.model;
  Require(!m.cameras.empty(), "model.cameras is empty; expected camera names such as [\"front\"]");
  Require(m.image_size > 0 && m.image_size % 16 == 0,
          "model.image_size = " + std::to_string(m.image_size) + "; expected a positive multiple of 16");
  Require(m.backbone == "scratch" || m.backbone == "radio",
          "model.backbone = '" + m.backbone + "'; expected 'scratch' or 'radio'");
  Require(m.backbone != "radio" || !m.radio_weights.empty(),
          "model.backbone = 'radio' needs model.radio_weights (a safetensors file, see docs/radio.md)");
  Require(!m.scratch_channels.empty(), "model.scratch_channels is empty");
  Require(m.fusion.kind == "ssd" || m.fusion.kind == "attention",
          "model.fusion.kind = '" + m.fusion.kind + "'; expected 'ssd' or 'attention'");
  Require(m.head == "meanflow" || m.head == "flowmatch",
          "model.head = '" + m.head + "'; expected 'meanflow' or 'flowmatch'");
  Require(m.d_model > 0 && m.fusion.layers > 0, "model.d_model and model.fusion.layers must be positive");
  Require(m.points >= m.geo_tokens && m.geo_tokens > 0 && m.group_size > 0,
          "model.points >= model.geo_tokens > 0 and model.group_size > 0 expected");
  Require(m.pointer_tokens > 0 && m.pointer_tokens <= m.points,
          "model.pointer_tokens = " + std::to_string(m.pointer_tokens) + "; expected 1..model.points (" +
              std::to_string(m.points) + ")");
  Require(!m.pointer_residual || m.target_pointer, "model.pointer_residual needs model.target_pointer");
  Require(!m.pointer_query || m.target_pointer, "model.pointer_query needs model.target_pointer");
  Require(c.objective.pointer_weight >= 0,
          "objective.pointer_weight = " + std::to_string(c.objective.pointer_weight) + "; expected >= 0");
  Require(m.drs_r0 >= m.drs_r_min && m.drs_r_min > 0, "model.drs_r0 >= model.drs_r_min > 0 expected (got " +
                                                          std::to_string(m.drs_r0) + ", " +
                                                          std::to_string(m.drs_r_min) + ")");
  Require(m.drs_global_above > 0 && m.drs_global_above <= 1,
          "model.drs_global_above = " + std::to_string(m.drs_global_above) + "; expected a noise level in (0, 1]");
  Require(m.curriculum_fraction >= 0 && m.curriculum_fraction <= 1,
          "model.curriculum_fraction = " + std::to_string(m.curriculum_fraction) + "; expected 0..1");
  Require(m.history >= 1, "model.history must be >= 1");
  Require(c.objective.fraction_r_equals_t >= 0 && c.objective.fraction_r_equals_t <= 1,
          "objective.fraction_r_equals_t must be in 0..1");
  Require(c.objective.fraction_r_zero >= 0 && c.objective.fraction_r_equals_t + c.objective.fraction_r_zero <= 1,
          "objective.fraction_r_zero = " + std::to_string(c.objective.fraction_r_zero) +
              "; expected >= 0 with fraction_r_equals_t + fraction_r_zero <= 1");
  Require(
      c.objective.time_distribution == "logit_normal" || c.objective.time_distribution == "uniform",
      "objective.time_distribution = '" + c.objective.time_distribution + "'; expected 'logit_normal' or 'uniform'");
  Require(c.train.steps > 0 && c.train.batch > 0, "train.steps and train.batch must be positive");
  Require(c.train.loader_threads >= 0, "train.loader_threads must be >= 0");
  Require(c.train.ema_decay >= 0 && c.train.ema_decay < 1, "train.ema_decay must be in [0, 1)");
}

}  // namespace mjbench::flow2act
