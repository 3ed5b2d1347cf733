#include "benchmark/protocol.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "benchmark/json_input.h"
#include "perturbations/factors.h"
#include "sim/scene.h"
#include "tasks/registry.h"

namespace mjbench::benchmark {
namespace {

using nlohmann::json;

std::string Join(const std::vector<std::string>& items, const char* sep = ", ") {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : sep) + s;
  return out;
}

// nlohmann's messages start with "[json.exception.parse_error.101] "; the rest is the useful part.
std::string JsonMessage(const std::exception& e) {
  std::string m = e.what();
  if (!m.empty() && m[0] == '[') {
    const size_t close = m.find("] ");
    if (close != std::string::npos) m = m.substr(close + 2);
  }
  std::replace(m.begin(), m.end(), '\n', ' ');
  // A number too large to parse is echoed whole: keep the message one readable line.
  if (m.size() > 160) m = m.substr(0, 157) + "...";
  return m;
}

// Reads an object's fields, naming the file and the field in every error; Finish() rejects
// fields nobody asked for (typos would otherwise be silently ignored).
class Fields {
 public:
  Fields(const json& object, std::string where) : object_(object), where_(std::move(where)) {
    if (!object_.is_object()) Fail("expected a JSON object, got " + std::string(object_.type_name()));
  }

  [[noreturn]] void Fail(const std::string& what) const { throw ProtocolError(where_ + ": " + what); }

  const json* Find(const std::string& key) {
    seen_.insert(key);
    auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }
  std::string String(const std::string& key, const std::string& fallback, bool required = false) {
    const json* v = Find(key);
    if (!v) {
      if (required) Fail("field '" + key + "' is missing");
      return fallback;
    }
    if (!v->is_string()) Fail("field '" + key + "' must be a string, got " + v->dump());
    return v->get<std::string>();
  }
  int PositiveInt(const std::string& key, int fallback, bool required = false) {
    const json* v = Find(key);
    if (!v) {
      if (required) Fail("field '" + key + "' is missing");
      return fallback;
    }
    if (!v->is_number_integer() || v->get<long long>() <= 0 || v->get<long long>() > 1000000) {
      Fail("field '" + key + "' must be a positive integer, got " + v->dump());
    }
    return v->get<int>();
  }
  std::vector<std::string> Strings(const std::string& key, const std::vector<std::string>& fallback,
                                   bool required = false) {
    const json* v = Find(key);
    if (!v) {
      if (required) Fail("field '" + key + "' is missing");
      return fallback;
    }
    if (!v->is_array()) Fail("field '" + key + "' must be an array of strings, got " + v->dump());
    std::vector<std::string> out;
    for (const json& item : *v) {
      if (!item.is_string())
        Fail("field '" + key + "' must be an array of strings; element " + item.dump() + " is not");
      out.push_back(item.get<std::string>());
    }
    return out;
  }
  // "all" -> -1, or a non-negative variation index.
  int Variation(const std::string& key) {
    const json* v = Find(key);
    if (!v || (v->is_string() && v->get<std::string>() == "all")) return -1;
    if (v->is_number_integer() && v->get<long long>() >= 0 && v->get<long long>() <= 100000) return v->get<int>();
    Fail("field '" + key + "' must be \"all\" or a variation index, got " + v->dump());
  }
  void Finish() const {
    for (auto it = object_.begin(); it != object_.end(); ++it) {
      if (!seen_.count(it.key())) Fail("unknown field '" + it.key() + "'");
    }
  }

 private:
  const json& object_;
  std::string where_;
  std::set<std::string> seen_;
};

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ProtocolError("protocol file " + path + ": cannot be read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::string ProtocolDir() {
  if (const char* env = std::getenv("MJBENCH_PROTOCOLS"); env && *env) return env;
  return MJBENCH_PROTOCOL_DIR;
}

std::vector<std::string> BuiltinProtocolNames() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(ProtocolDir(), ec)) {
    if (entry.path().extension() == ".json") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

Protocol LoadProtocol(const std::string& name_or_path) {
  std::string path = name_or_path;
  const bool looks_like_path =
      name_or_path.find('/') != std::string::npos || (name_or_path.size() > 5 && name_or_path.ends_with(".json"));
  if (!looks_like_path) {
    path = ProtocolDir() + "/" + name_or_path + ".json";
    if (!std::filesystem::exists(path)) {
      throw std::invalid_argument("unknown protocol '" + name_or_path + "'; built-in protocols: " +
                                  Join(BuiltinProtocolNames()) + " (or give a path to a .json file)");
    }
  } else if (!std::filesystem::exists(path)) {
    throw std::invalid_argument("protocol file " + path + " does not exist");
  }
  return ParseProtocol(ReadFile(path), path);
}

Protocol ParseProtocol(const std::string& json_text, const std::string& file) {
  const std::string where = "protocol file " + (file.empty() ? std::string("<memory>") : file);
  json j;
  try {
    j = ParseJsonRejectingDuplicateKeys(json_text);
  } catch (const json::exception& e) {  // malformed, or a number beyond any range (1e400)
    throw ProtocolError(where + ": invalid JSON: " + JsonMessage(e));
  } catch (const std::invalid_argument& e) {  // a key twice in one object
    throw ProtocolError(where + ": " + e.what());
  }
  Protocol p;
  p.file = file;
  Fields f(j, where);
  p.name = f.String("name", "", true);
  if (p.name.empty()) f.Fail("field 'name' is empty");
  p.description = f.String("description", "");
  p.source = f.String("source", "");
  p.reference = f.String("reference", "");
  p.tasks = f.Strings("tasks", {}, true);
  if (p.tasks.empty()) f.Fail("field 'tasks' is empty");
  std::set<std::string> unique(p.tasks.begin(), p.tasks.end());
  if (unique.size() != p.tasks.size()) f.Fail("field 'tasks' names a task twice");
  p.cameras = f.Strings("cameras", p.cameras);
  if (p.cameras.empty()) f.Fail("field 'cameras' is empty");
  for (const std::string& c : p.cameras) {
    const auto& all = sim::AllCameraNames();
    if (std::find(all.begin(), all.end(), c) == all.end()) {
      f.Fail("unknown camera '" + c + "' in 'cameras'; cameras: " + Join(all));
    }
  }
  p.observation = f.Strings("observation", p.observation);
  for (const std::string& o : p.observation) {
    if (o != "rgb" && o != "depth" && o != "point_cloud" && o != "mask") {
      f.Fail("unknown observation field '" + o + "'; expected rgb, depth, point_cloud or mask");
    }
  }
  p.image_size = f.PositiveInt("image_size", p.image_size);
  if (p.image_size < 16 || p.image_size > 1024) f.Fail("field 'image_size' must be in 16..1024");
  if (const json* b = f.Find("scene_bounds")) {
    if (!b->is_array() || b->size() != 6 ||
        !std::all_of(b->begin(), b->end(), [](const json& v) { return v.is_number(); })) {
      f.Fail("field 'scene_bounds' must be 6 numbers (x, y, z min, then max), got " + b->dump());
    }
    p.scene_bounds = b->get<std::vector<double>>();
    for (int axis = 0; axis < 3; ++axis) {
      if (!(p.scene_bounds[axis] < p.scene_bounds[axis + 3])) {
        f.Fail("field 'scene_bounds': " + std::string(1, "xyz"[axis]) + " min " + b->at(axis).dump() +
               " is not below its max " + b->at(axis + 3).dump());
      }
    }
  }
  p.train_demos = f.PositiveInt("train_demos", p.train_demos);
  p.eval_episodes = f.PositiveInt("eval_episodes", p.eval_episodes, true);
  p.seeds = f.PositiveInt("seeds", p.seeds);
  p.episode_length = f.PositiveInt("episode_length", p.episode_length, true);
  const int variation = f.Variation("variations");
  p.settings.clear();
  if (const json* settings = f.Find("settings")) {
    if (!settings->is_array() || settings->empty()) f.Fail("field 'settings' must be a non-empty array of objects");
    std::set<std::string> names;
    for (size_t i = 0; i < settings->size(); ++i) {
      Fields s((*settings)[i], where + ": settings[" + std::to_string(i) + "]");
      Setting setting;
      setting.name = s.String("name", "", true);
      if (setting.name.empty() || !names.insert(setting.name).second)
        s.Fail("setting names must be unique and non-empty");
      try {
        setting.perturbations = perturbations::ParseFactors(s.Strings("perturbations", {}));
      } catch (const std::invalid_argument& e) {
        s.Fail(e.what());
      }
      setting.variation = s.Find("variations") ? s.Variation("variations") : variation;
      s.Finish();
      p.settings.push_back(setting);
    }
  } else {
    p.settings.push_back(Setting{"", {}, variation});
  }
  f.Finish();
  return p;
}

std::vector<std::string> SuitesOf(const std::string& task) {
  std::vector<std::string> suites;
  for (const std::string& name : BuiltinProtocolNames()) {
    const Protocol p = LoadProtocol(name);
    if (std::find(p.tasks.begin(), p.tasks.end(), task) != p.tasks.end()) suites.push_back(p.name);
  }
  return suites;
}

std::vector<std::string> UnregisteredTasks(const Protocol& protocol) {
  std::vector<std::string> missing;
  for (const std::string& t : protocol.tasks) {
    if (!tasks::HasTask(t)) missing.push_back(t);
  }
  return missing;
}

void RequireRegisteredTasks(const Protocol& protocol) {
  const std::vector<std::string> missing = UnregisteredTasks(protocol);
  if (missing.empty()) return;
  throw std::invalid_argument("protocol " + protocol.name + " names " + std::to_string(missing.size()) + " of its " +
                              std::to_string(protocol.tasks.size()) + " tasks that are not registered: " +
                              Join(missing) + " (registered: " + Join(tasks::TaskNames()) + ")");
}

}  // namespace mjbench::benchmark
