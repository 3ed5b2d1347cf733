#include "policy/flow2act/checkpoint.h"

#include "policy/flow2act/backbone.h"
#include "results/output_file.h"

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace mjbench::flow2act {
namespace {

std::string Shape(const torch::Tensor& t) {
  std::string s = "[";
  for (int64_t i = 0; i < t.dim(); ++i) s += (i ? ", " : "") + std::to_string(t.size(i));
  return s + "]";
}

void WriteModule(torch::nn::Module& module, torch::serialize::OutputArchive& archive) {
  for (const auto& p : module.named_parameters()) archive.write(p.key(), p.value());
  for (const auto& b : module.named_buffers()) archive.write(b.key(), b.value(), /*is_buffer=*/true);
}

// libtorch's own Module::load resizes tensors to whatever the file holds; this refuses instead.
void ReadModuleStrict(torch::nn::Module& module, torch::serialize::InputArchive& archive, const std::string& path,
                      const std::string& what) {
  torch::NoGradGuard no_grad;
  auto read = [&](const std::string& key, torch::Tensor& target, bool buffer) {
    torch::Tensor value;
    if (!archive.try_read(key, value, buffer)) {
      throw std::runtime_error("checkpoint '" + path + "': " + what + " has no tensor '" + key + "' (expected shape " +
                               Shape(target) + ")");
    }
    if (value.sizes() != target.sizes()) {
      throw std::runtime_error("checkpoint '" + path + "': " + what + " tensor '" + key + "' has shape " +
                               Shape(value) + "; the config's network expects " + Shape(target));
    }
    target.copy_(value);
  };
  for (auto& p : module.named_parameters()) read(p.key(), p.value(), false);
  for (auto& b : module.named_buffers()) read(b.key(), b.value(), true);
}

std::string JoinLines(const std::vector<std::string>& words) {
  std::string s;
  for (const std::string& w : words) s += w + "\n";
  return s;
}

std::vector<std::string> SplitLines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::string ReadString(torch::serialize::InputArchive& a, const std::string& key, const std::string& path) {
  c10::IValue v;
  if (!a.try_read(key, v) || !v.isString()) {
    throw std::runtime_error("checkpoint '" + path + "': missing '" + key + "' (not a Flow2Act checkpoint?)");
  }
  return v.toStringRef();
}

// The first line of an exception's message (c10::Error's carry a backtrace).
std::string FirstLine(const std::exception& e) {
  const auto* c10_error = dynamic_cast<const c10::Error*>(&e);
  const std::string m = c10_error ? c10_error->what_without_backtrace() : e.what();
  return m.substr(0, m.find('\n'));
}

}  // namespace

int64_t BackboneDim(const ModelConfig& model) { return model.backbone == "radio" ? kRadioFeatureDim : 0; }

Flow2ActNet MakeNetwork(const Checkpoint& meta) {
  return Flow2ActNet(meta.config.model, static_cast<int64_t>(meta.vocab.words.size()), BackboneDim(meta.config.model));
}

Flow2ActNet RebuildWithWeights(const Checkpoint& meta, Flow2ActNet& from) {
  Flow2ActNet net = MakeNetwork(meta);
  torch::NoGradGuard no_grad;
  const auto weights = from->named_parameters();
  for (auto& p : net->named_parameters()) p.value().copy_(weights[p.key()]);
  const auto buffers = from->named_buffers();
  for (auto& b : net->named_buffers()) b.value().copy_(buffers[b.key()]);
  return net;
}

void SaveCheckpoint(const std::string& path, const Checkpoint& meta, Flow2ActNet& model, Flow2ActNet& ema,
                    torch::optim::Optimizer* optimizer) {
  torch::serialize::OutputArchive archive;
  archive.write("format", c10::IValue(std::string(kCheckpointFormat)));
  archive.write("config", c10::IValue(ToJson(meta.config).dump()));
  archive.write("vocab", c10::IValue(JoinLines(meta.vocab.words)));
  archive.write("tasks", c10::IValue(meta.tasks));
  archive.write("workspace", torch::tensor({meta.workspace.min[0], meta.workspace.min[1], meta.workspace.min[2],
                                            meta.workspace.max[0], meta.workspace.max[1], meta.workspace.max[2]},
                                           torch::kFloat64));
  archive.write("step", torch::tensor({meta.step, meta.total_steps}, torch::kInt64));
  torch::serialize::OutputArchive m, e;
  WriteModule(*model, m);
  WriteModule(*ema, e);
  archive.write("model", m);
  archive.write("ema", e);
  if (optimizer) {
    torch::serialize::OutputArchive o;
    optimizer->save(o);
    archive.write("optimizer", o);
  }
  // Serialised in memory and written by WriteFileAtomically, whose every write, fsync, close and
  // rename is checked: libtorch's own file writer leaves a full disk to a stream state it may not
  // check, and never syncs.
  std::string bytes;
  try {
    archive.save_to([&bytes](const void* data, size_t size) {
      bytes.append(static_cast<const char*>(data), size);
      return size;
    });
  } catch (const c10::Error& err) {
    throw std::runtime_error("checkpoint '" + path + "': cannot be serialised: " + err.what_without_backtrace());
  }
  results::WriteFileAtomically(path, bytes);
}

namespace {

// Reads a loaded archive; `path` names the file in every error.
LoadedCheckpoint ReadCheckpointArchive(torch::serialize::InputArchive& archive, const std::string& path) {
  const std::string format = ReadString(archive, "format", path);
  if (format != kCheckpointFormat) {
    throw std::runtime_error("checkpoint '" + path + "': format '" + format + "', expected '" + kCheckpointFormat +
                             "'");
  }
  LoadedCheckpoint out;
  try {
    out.meta.config = ConfigFromJson(nlohmann::json::parse(ReadString(archive, "config", path)));
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint '" + path + "': bad config: " + e.what());
  }
  out.meta.vocab.words = SplitLines(ReadString(archive, "vocab", path));
  out.meta.tasks = ReadString(archive, "tasks", path);
  torch::Tensor ws, step;
  if (!archive.try_read("workspace", ws) || ws.numel() != 6 || !archive.try_read("step", step) || step.numel() != 2) {
    throw std::runtime_error("checkpoint '" + path + "': missing or malformed 'workspace'/'step'");
  }
  const auto w = ws.to(torch::kFloat64);
  for (int i = 0; i < 3; ++i) {
    out.meta.workspace.min[i] = w[i].item<double>();
    out.meta.workspace.max[i] = w[i + 3].item<double>();
  }
  out.meta.step = step[0].item<int64_t>();
  out.meta.total_steps = step[1].item<int64_t>();
  out.model = MakeNetwork(out.meta);
  out.ema = MakeNetwork(out.meta);
  torch::serialize::InputArchive m, e;
  if (!archive.try_read("model", m) || !archive.try_read("ema", e)) {
    throw std::runtime_error("checkpoint '" + path + "': missing 'model' or 'ema' weights");
  }
  ReadModuleStrict(*out.model, m, path, "model");
  ReadModuleStrict(*out.ema, e, path, "ema");
  return out;
}

// ReadCheckpointArchive with what libtorch throws on a malformed archive (c10::Error, and
// std::out_of_range or std::bad_alloc from its unpickler and tensors) as one line naming the file.
LoadedCheckpoint ReadChecked(torch::serialize::InputArchive& archive, const std::string& path) {
  try {
    return ReadCheckpointArchive(archive, path);
  } catch (const std::runtime_error&) {
    throw;  // ours, naming the file already
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint '" + path + "': malformed (" + FirstLine(e) + ")");
  }
}

}  // namespace

LoadedCheckpoint LoadCheckpoint(const std::string& path, torch::optim::Optimizer* optimizer_out) {
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error("checkpoint '" + path + "': no such file");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const std::exception& err) {  // c10::Error, or std::out_of_range from its unpickler
    throw std::runtime_error("checkpoint '" + path + "': not a readable libtorch archive (corrupt or truncated?)");
  }
  LoadedCheckpoint out = ReadChecked(archive, path);
  if (optimizer_out) LoadOptimizerState(path, *optimizer_out);
  return out;
}

LoadedCheckpoint LoadCheckpointBytes(const std::string& bytes, const std::string& name) {
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(bytes.data(), bytes.size());
  } catch (const std::exception& err) {  // c10::Error, or std::out_of_range from its unpickler
    throw std::runtime_error("checkpoint '" + name + "': not a readable libtorch archive (corrupt or truncated?)");
  }
  return ReadChecked(archive, name);
}

void LoadOptimizerState(const std::string& path, torch::optim::Optimizer& optimizer) {
  torch::serialize::InputArchive archive, o;
  archive.load_from(path);
  if (!archive.try_read("optimizer", o)) throw std::runtime_error("checkpoint '" + path + "': has no optimiser state");
  try {
    optimizer.load(o);
  } catch (const c10::Error& err) {
    throw std::runtime_error("checkpoint '" + path +
                             "': optimiser state does not match: " + err.what_without_backtrace());
  }
}

}  // namespace mjbench::flow2act
