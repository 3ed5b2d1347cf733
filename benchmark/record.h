// Episode records: one JSON line per finished episode in DIR/records-<shard>.jsonl. They are the
// only output of an evaluation; tables and plots are regenerated from them (results/).
//
// Writing is crash-safe: each line goes out in a single write() of the whole line, then fsync, so
// kill -9 loses at most the episodes in flight. Reading reports a truncated last line (an
// interrupted write) and every corrupt line with its file and line number, and skips them.
// Sweeps resume by key: an episode whose key is already in the folder is not run again.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace mjbench::benchmark {

// mjbench's version (the CMake project version), written into every record.
const char* Version();

// Why an episode failed. Records store FailureName: "" on success, and these names otherwise.
enum class Failure {
  kNone,             // "": the episode succeeded
  kMaxSteps,         // "max_steps": not solved within the episode length
  kInvalidAction,    // "invalid_action": malformed or out-of-bounds action (planner::ActionStatus)
  kIkFailed,         // "ik_failed"
  kPlanningFailed,   // "planning_failed"
  kPlanningTimeout,  // "planning_timeout"
  kSimulationError,  // "simulation_error": MuJoCo diverged or warned, or something unexpected threw
  kPolicyError,      // "policy_error": Reset or Act threw
  kPolicyNan,        // "policy_nan": a non-finite action
  kPolicyTimeout,    // "policy_timeout": a policy call overran its time
  kResetFailed,      // "reset_failed": no valid placement for the episode
  kWorkerCrashed,    // "worker_crashed": the sweep's worker process died during the episode
};
// Every Failure, kNone first.
const std::vector<Failure>& AllFailures();
// The name records store ("" for kNone).
const char* FailureName(Failure failure);
// The Failure named `name`; throws std::invalid_argument naming it and listing the valid names.
Failure ParseFailure(const std::string& name);
std::ostream& operator<<(std::ostream& out, Failure failure);  // its name, "none" for kNone

struct EpisodeTimings {
  double policy_ms_mean = 0;  // per Act() call (Reset excluded)
  double policy_ms_max = 0;
  double planning_ms_mean = 0;  // IK + planning per action
  double planning_ms_max = 0;
  double render_ms_mean = 0;  // observation rendering per action (0 when the policy takes no images)
  double reset_s = 0;         // episode set-up
  double sim_s = 0;           // simulated time
  double wall_s = 0;          // the whole episode with its set-up (a worker's first episode of a task
                              // does not include compiling the scene)
};

struct EpisodeRecord {
  // What was evaluated.
  std::string method;  // row label of the tables (the policy name unless --method)
  std::string policy;
  std::map<std::string, std::string> policy_options;
  std::map<std::string, std::string> policy_settings;  // Policy::settings() (not part of the key)
  std::string checkpoint;                              // path as given ("" if none)
  std::string checkpoint_hash;                         // CheckpointHash (checkpoint_hash.h), "" if none
  std::string protocol;                                // protocol name ("eval" for `mjbench eval`)
  std::string setting;                                 // protocol setting (COLOSSEUM factor), "" if none
  std::vector<std::string> perturbations;              // canonical COLOSSEUM factors
  bool perturbations_applied = false;                  // false: not applied (records before factors existed)
  // What each factor set in the episode's scene (tasks::Episode::applied): factor -> parameter
  // (a body, a camera's rotation or offset, "rgb") -> values (colours, scales, kg, radians, metres).
  std::map<std::string, std::map<std::string, std::vector<double>>> perturbation_parameters;
  std::string task;
  std::string variation_mode = "all";  // "all" (drawn from the seed) or "fixed"
  int variation = 0;
  int episode = 0;  // test episode index k
  uint64_t base_seed = 0;
  uint64_t seed = 0;   // tasks::EpisodeSeed(task, test, k, base_seed)
  int seed_index = 0;  // training seed (the policy's checkpoint seed)
  int episode_length = 25;
  // What the policy observed: the protocol's cameras and image size (empty and 0 in records
  // written before they were recorded: not compared on resume).
  std::vector<std::string> cameras;
  int image_size = 0;
  // What happened.
  bool success = false;
  int steps = 0;                           // keyframe actions executed (or attempted)
  Failure failure = Failure::kNone;        // kNone on success; stored as FailureName
  std::string failure_detail;              // the message behind the failure
  std::vector<std::string> action_status;  // ActionStatusName per executed action
  std::string instruction;
  std::string video;  // path relative to the records folder, "" if none
  EpisodeTimings timings;
  std::string mjbench_version = Version();
};

nlohmann::json ToJson(const EpisodeRecord& record);
// Throws std::invalid_argument naming the missing or mistyped field (or the unknown failure).
EpisodeRecord RecordFromJson(const nlohmann::json& j);
// One records line (without its newline), as ReadRecords reads each: throws std::invalid_argument
// saying what is wrong (malformed JSON, a number out of any range, a missing or mistyped field).
EpisodeRecord ParseRecordLine(const std::string& line);
// The JSON line (sorted keys, '\n' terminated).
std::string SerializeRecord(const EpisodeRecord& record);
// The identity of an episode for resuming and de-duplication: method, policy options, protocol,
// setting, variation mode (and the variation when fixed), base seed, task, seed index and episode
// index. The only place keys are computed: a sweep finds what is still to run by building each
// planned episode's record (PlannedRecord, episode_runner.h) and taking its key.
std::string RecordKey(const EpisodeRecord& record);
// What else decides an episode's result but is not its identity: the policy, the checkpoint's
// content hash, the cameras, the image size, the episode length and the perturbation factors.
// Lists "field: recorded X, this run Y" for each one in which `planned` differs from `recorded`
// (a field an older record lacks is not compared). A sweep refuses to resume over a difference:
// the records it would skip were made by something else.
std::vector<std::string> ResultConditionDifferences(const EpisodeRecord& recorded, const EpisodeRecord& planned);

// Appends records to one file. Opening drops a truncated last line left by a killed writer.
class RecordWriter {
 public:
  explicit RecordWriter(const std::string& path);
  ~RecordWriter();
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;

  const std::string& path() const { return path_; }
  // One write() of the whole line, then fsync. Throws std::runtime_error on an I/O error.
  void Append(const EpisodeRecord& record);

 private:
  std::string path_;
  int fd_ = -1;
};

// The shard file of a sweep: DIR/records-<I>of<N>.jsonl.
std::string RecordsFileName(int shard_index, int shard_count);

struct RecordSet {
  std::vector<EpisodeRecord> records;  // de-duplicated by key, first occurrence kept
  std::vector<std::string> warnings;   // "FILE:LINE: what" for every line skipped
};
// Reads record files and folders (every records-*.jsonl inside, in name order).
RecordSet ReadRecords(const std::vector<std::string>& paths);

}  // namespace mjbench::benchmark
