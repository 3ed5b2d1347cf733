#include "benchmark/record.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <ostream>
#include <set>
#include <stdexcept>
#include <type_traits>

#include "benchmark/json_input.h"

namespace mjbench::benchmark {
namespace {

using nlohmann::json;

std::string Errno(const std::string& what) { return what + ": " + std::strerror(errno); }

// A value for a message: its JSON text, cut to 40 characters.
std::string Shortened(const json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

// An integer field in T's range, never narrowed: 4294967296 or 0.9 for an int is an error, not 0.
template <class T>
T Integer(const json& value, const char* key) {
  const auto wrong = [&](const std::string& expected) {
    return std::invalid_argument(std::string("field '") + key + "' must be " + expected + ", not " + Shortened(value));
  };
  if (!value.is_number_integer()) throw wrong("an integer");
  const std::string range = "an integer in [" + std::to_string(std::numeric_limits<T>::min()) + ", " +
                            std::to_string(std::numeric_limits<T>::max()) + "]";
  if (value.is_number_unsigned()) {
    const uint64_t v = value.get<uint64_t>();
    if (v > static_cast<uint64_t>(std::numeric_limits<T>::max())) throw wrong(range);
    return static_cast<T>(v);
  }
  const int64_t v = value.get<int64_t>();
  if constexpr (std::is_unsigned_v<T>) {
    if (v < 0) throw wrong(range);
    return static_cast<T>(v);
  } else {
    if (v < std::numeric_limits<T>::min() || v > std::numeric_limits<T>::max()) throw wrong(range);
    return static_cast<T>(v);
  }
}

template <class T>
T Get(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end()) throw std::invalid_argument(std::string("field '") + key + "' is missing");
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    return Integer<T>(*it, key);
  } else {
    try {
      return it->get<T>();
    } catch (const json::exception&) {
      throw std::invalid_argument(std::string("field '") + key + "' has the wrong type: " + Shortened(*it));
    }
  }
}

// An integer field that must be at least `min`.
int AtLeast(int value, int min, const char* key) {
  if (value < min) {
    throw std::invalid_argument(std::string("field '") + key + "' must be at least " + std::to_string(min) + ", not " +
                                std::to_string(value));
  }
  return value;
}

template <class T>
T GetOr(const json& j, const char* key, T fallback) {
  return j.contains(key) ? Get<T>(j, key) : fallback;
}

// A records line that parses as a record (a last line that lacks only its newline).
bool IsWholeRecord(const std::string& line) {
  try {
    ParseRecordLine(line);
    return true;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

}  // namespace

const char* Version() { return MJBENCH_VERSION; }

const std::vector<Failure>& AllFailures() {
  static const std::vector<Failure> all = {
      Failure::kNone,           Failure::kMaxSteps,        Failure::kInvalidAction,   Failure::kIkFailed,
      Failure::kPlanningFailed, Failure::kPlanningTimeout, Failure::kSimulationError, Failure::kPolicyError,
      Failure::kPolicyNan,      Failure::kPolicyTimeout,   Failure::kResetFailed,     Failure::kWorkerCrashed};
  return all;
}

const char* FailureName(Failure failure) {
  switch (failure) {
    case Failure::kNone:
      return "";
    case Failure::kMaxSteps:
      return "max_steps";
    case Failure::kInvalidAction:
      return "invalid_action";
    case Failure::kIkFailed:
      return "ik_failed";
    case Failure::kPlanningFailed:
      return "planning_failed";
    case Failure::kPlanningTimeout:
      return "planning_timeout";
    case Failure::kSimulationError:
      return "simulation_error";
    case Failure::kPolicyError:
      return "policy_error";
    case Failure::kPolicyNan:
      return "policy_nan";
    case Failure::kPolicyTimeout:
      return "policy_timeout";
    case Failure::kResetFailed:
      return "reset_failed";
    case Failure::kWorkerCrashed:
      return "worker_crashed";
  }
  return "";
}

Failure ParseFailure(const std::string& name) {
  std::string valid;
  for (Failure f : AllFailures()) {
    if (name == FailureName(f)) return f;
    if (f != Failure::kNone) valid += std::string(valid.empty() ? "" : ", ") + FailureName(f);
  }
  throw std::invalid_argument("unknown failure '" + name + "'; expected \"\" (success) or one of: " + valid);
}

std::ostream& operator<<(std::ostream& out, Failure failure) {
  return out << (failure == Failure::kNone ? "none" : FailureName(failure));
}

json ToJson(const EpisodeRecord& r) {
  json t = {{"policy_ms_mean", r.timings.policy_ms_mean},
            {"policy_ms_max", r.timings.policy_ms_max},
            {"planning_ms_mean", r.timings.planning_ms_mean},
            {"planning_ms_max", r.timings.planning_ms_max},
            {"render_ms_mean", r.timings.render_ms_mean},
            {"reset_s", r.timings.reset_s},
            {"sim_s", r.timings.sim_s},
            {"wall_s", r.timings.wall_s}};
  return json{{"method", r.method},
              {"policy", r.policy},
              {"policy_options", r.policy_options},
              {"policy_settings", r.policy_settings},
              {"checkpoint", r.checkpoint},
              {"checkpoint_hash", r.checkpoint_hash},
              {"protocol", r.protocol},
              {"setting", r.setting},
              {"perturbations", r.perturbations},
              {"perturbations_applied", r.perturbations_applied},
              {"perturbation_parameters", r.perturbation_parameters},
              {"task", r.task},
              {"variation_mode", r.variation_mode},
              {"variation", r.variation},
              {"episode", r.episode},
              {"base_seed", r.base_seed},
              {"seed", r.seed},
              {"seed_index", r.seed_index},
              {"episode_length", r.episode_length},
              {"cameras", r.cameras},
              {"image_size", r.image_size},
              {"success", r.success},
              {"steps", r.steps},
              {"failure", FailureName(r.failure)},
              {"failure_detail", r.failure_detail},
              {"action_status", r.action_status},
              {"instruction", r.instruction},
              {"video", r.video},
              {"timings", t},
              {"mjbench_version", r.mjbench_version}};
}

EpisodeRecord RecordFromJson(const json& j) {
  if (!j.is_object()) throw std::invalid_argument("a record must be a JSON object");
  EpisodeRecord r;
  r.method = Get<std::string>(j, "method");
  r.policy = Get<std::string>(j, "policy");
  r.policy_options = GetOr<std::map<std::string, std::string>>(j, "policy_options", {});
  r.policy_settings = GetOr<std::map<std::string, std::string>>(j, "policy_settings", {});
  r.checkpoint = GetOr<std::string>(j, "checkpoint", "");
  r.checkpoint_hash = GetOr<std::string>(j, "checkpoint_hash", "");
  r.protocol = Get<std::string>(j, "protocol");
  r.setting = GetOr<std::string>(j, "setting", "");
  r.perturbations = GetOr<std::vector<std::string>>(j, "perturbations", {});
  r.perturbations_applied = GetOr<bool>(j, "perturbations_applied", false);
  r.perturbation_parameters =
      GetOr<std::map<std::string, std::map<std::string, std::vector<double>>>>(j, "perturbation_parameters", {});
  r.task = Get<std::string>(j, "task");
  r.variation_mode = GetOr<std::string>(j, "variation_mode", "all");
  r.variation = AtLeast(Get<int>(j, "variation"), -1, "variation");
  r.episode = AtLeast(Get<int>(j, "episode"), 0, "episode");
  r.base_seed = GetOr<uint64_t>(j, "base_seed", 0);
  r.seed = Get<uint64_t>(j, "seed");
  r.seed_index = AtLeast(Get<int>(j, "seed_index"), 0, "seed_index");
  r.episode_length = AtLeast(GetOr<int>(j, "episode_length", 25), 1, "episode_length");
  r.cameras = GetOr<std::vector<std::string>>(j, "cameras", {});
  r.image_size = AtLeast(GetOr<int>(j, "image_size", 0), 0, "image_size");
  r.success = Get<bool>(j, "success");
  r.steps = AtLeast(Get<int>(j, "steps"), 0, "steps");
  const std::string failure = GetOr<std::string>(j, "failure", "");
  try {
    r.failure = ParseFailure(failure);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("field 'failure': ") + e.what());
  }
  r.failure_detail = GetOr<std::string>(j, "failure_detail", "");
  r.action_status = GetOr<std::vector<std::string>>(j, "action_status", {});
  r.instruction = GetOr<std::string>(j, "instruction", "");
  r.video = GetOr<std::string>(j, "video", "");
  if (j.contains("timings")) {
    const json& t = j.at("timings");
    if (!t.is_object()) throw std::invalid_argument("field 'timings' must be an object");
    r.timings.policy_ms_mean = GetOr<double>(t, "policy_ms_mean", 0);
    r.timings.policy_ms_max = GetOr<double>(t, "policy_ms_max", 0);
    r.timings.planning_ms_mean = GetOr<double>(t, "planning_ms_mean", 0);
    r.timings.planning_ms_max = GetOr<double>(t, "planning_ms_max", 0);
    r.timings.render_ms_mean = GetOr<double>(t, "render_ms_mean", 0);
    r.timings.reset_s = GetOr<double>(t, "reset_s", 0);
    r.timings.sim_s = GetOr<double>(t, "sim_s", 0);
    r.timings.wall_s = GetOr<double>(t, "wall_s", 0);
  }
  r.mjbench_version = GetOr<std::string>(j, "mjbench_version", "");
  return r;
}

std::string SerializeRecord(const EpisodeRecord& record) {
  // nlohmann::json keeps object keys sorted, so the same record is the same bytes.
  return ToJson(record).dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

std::string RecordKey(const EpisodeRecord& r) {
  const json key = {r.method,         json(r.policy_options).dump(),
                    r.protocol,       r.setting,
                    r.variation_mode, r.variation_mode == "fixed" ? r.variation : -1,
                    r.base_seed,      r.task,
                    r.seed_index,     r.episode};
  return key.dump();
}

std::vector<std::string> ResultConditionDifferences(const EpisodeRecord& recorded, const EpisodeRecord& planned) {
  std::vector<std::string> out;
  auto differ = [&out](const char* field, const std::string& was, const std::string& now) {
    if (was != now) out.push_back(std::string(field) + ": recorded '" + was + "', this run '" + now + "'");
  };
  auto list = [](const std::vector<std::string>& items) {
    std::string s;
    for (const std::string& item : items) s += (s.empty() ? "" : ",") + item;
    return s;
  };
  differ("policy", recorded.policy, planned.policy);
  // The hash, not the path: the same weights under another name are the same policy.
  if (recorded.checkpoint_hash != planned.checkpoint_hash) {
    auto named = [](const EpisodeRecord& r) {
      return r.checkpoint.empty() ? std::string("none") : r.checkpoint_hash + " (" + r.checkpoint + ")";
    };
    differ("checkpoint", named(recorded), named(planned));
  }
  if (!recorded.cameras.empty()) differ("cameras", list(recorded.cameras), list(planned.cameras));
  if (recorded.image_size > 0) {
    differ("image_size", std::to_string(recorded.image_size), std::to_string(planned.image_size));
  }
  differ("episode_length", std::to_string(recorded.episode_length), std::to_string(planned.episode_length));
  differ("perturbations", list(recorded.perturbations), list(planned.perturbations));
  return out;
}

RecordWriter::RecordWriter(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(Errno("cannot open records file " + path));
  // A writer killed mid-line leaves a last line without its newline: cut it off, or the next
  // record would be glued to it. A last line that is a whole record and lacks only its newline
  // (an editor that strips it) is a result: it gets its newline and stays.
  const off_t size = ::lseek(fd_, 0, SEEK_END);
  if (size > 0) {
    off_t end = size;
    char c = 0;
    while (end > 0) {
      if (::pread(fd_, &c, 1, end - 1) != 1) throw std::runtime_error(Errno("cannot read " + path));
      if (c == '\n') break;
      --end;
    }
    if (end != size) {
      std::string last(static_cast<size_t>(size - end), '\0');
      if (::pread(fd_, last.data(), last.size(), end) != static_cast<ssize_t>(last.size())) {
        throw std::runtime_error(Errno("cannot read " + path));
      }
      if (IsWholeRecord(last)) {
        if (::write(fd_, "\n", 1) != 1) throw std::runtime_error(Errno("cannot append to " + path));
      } else if (::ftruncate(fd_, end) != 0) {
        throw std::runtime_error(Errno("cannot truncate " + path));
      }
      if (::fsync(fd_) != 0) throw std::runtime_error(Errno("cannot fsync " + path));
    }
  }
}

RecordWriter::~RecordWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void RecordWriter::Append(const EpisodeRecord& record) {
  const std::string line = SerializeRecord(record);
  // O_APPEND and one write() per line: the line lands whole or not at all.
  const ssize_t n = ::write(fd_, line.data(), line.size());
  if (n != static_cast<ssize_t>(line.size())) {
    throw std::runtime_error(n < 0 ? Errno("cannot append to " + path_) : "short write appending to " + path_);
  }
  if (::fsync(fd_) != 0) throw std::runtime_error(Errno("cannot fsync " + path_));
}

EpisodeRecord ParseRecordLine(const std::string& line) {
  // nlohmann's messages start with "[json.exception.parse_error.101] "; a number too large to parse
  // is echoed whole: keep the rest, on one readable line.
  auto message = [](const json::exception& e) {
    std::string m = e.what();
    const size_t close = m.find("] ");
    if (close != std::string::npos) m = m.substr(close + 2);
    if (m.size() > 160) m = m.substr(0, 157) + "...";
    return m;
  };
  json j;
  try {
    j = ParseJsonRejectingDuplicateKeys(line);  // a repeated key is std::invalid_argument already
  } catch (const json::exception& e) {          // malformed JSON, or a number out of any range (1e400)
    throw std::invalid_argument(message(e));
  }
  try {
    return RecordFromJson(j);
  } catch (const json::exception& e) {
    throw std::invalid_argument(message(e));
  }
}

std::string RecordsFileName(int shard_index, int shard_count) {
  return "records-" + std::to_string(shard_index) + "of" + std::to_string(shard_count) + ".jsonl";
}

RecordSet ReadRecords(const std::vector<std::string>& paths) {
  std::vector<std::string> files;
  for (const std::string& p : paths) {
    if (std::filesystem::is_directory(p)) {
      std::vector<std::string> inside;
      for (const auto& e : std::filesystem::directory_iterator(p)) {
        const std::string name = e.path().filename().string();
        if (e.is_regular_file() && name.starts_with("records-") && name.ends_with(".jsonl")) {
          inside.push_back(e.path().string());
        }
      }
      std::sort(inside.begin(), inside.end());
      files.insert(files.end(), inside.begin(), inside.end());
    } else if (std::filesystem::exists(p)) {
      files.push_back(p);
    } else {
      throw std::runtime_error("records path " + p + " does not exist");
    }
  }
  RecordSet set;
  std::set<std::string> keys;
  for (const std::string& file : files) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read records file " + file);
    std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    size_t start = 0;
    int line_no = 0;
    while (start < content.size()) {
      ++line_no;
      const size_t end = content.find('\n', start);
      const std::string where = file + ":" + std::to_string(line_no) + ": ";
      const std::string line = content.substr(start, end == std::string::npos ? std::string::npos : end - start);
      if (end == std::string::npos && !IsWholeRecord(line)) {
        set.warnings.push_back(where + "truncated last line (an interrupted write) ignored");
        break;
      }
      start = end == std::string::npos ? content.size() : end + 1;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      EpisodeRecord r;
      try {
        r = ParseRecordLine(line);
      } catch (const std::invalid_argument& e) {
        set.warnings.push_back(where + "corrupt record skipped: " + e.what());
        continue;
      }
      if (!keys.insert(RecordKey(r)).second) {
        set.warnings.push_back(where + "duplicate of an earlier record (" + r.task + " episode " +
                               std::to_string(r.episode) + ") skipped");
        continue;
      }
      set.records.push_back(std::move(r));
    }
  }
  return set;
}

}  // namespace mjbench::benchmark
