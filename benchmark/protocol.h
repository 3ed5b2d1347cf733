// Evaluation protocols as data (benchmark/protocols/*.json): which tasks, cameras, image size,
// episodes, seeds and episode length a published table used, and for COLOSSEUM the perturbation
// settings. A protocol is named by its file stem (`few_shot_10`) or given as a path.
//
//   {"name": "few_shot_10", "tasks": [...], "cameras": ["front"], "image_size": 128,
//    "train_demos": 20, "eval_episodes": 25, "seeds": 3, "episode_length": 25}
//
// Optional fields: description, source, reference (a table of results/data/paper_tables.json),
// scene_bounds (6 numbers), observation (subset of rgb, depth, point_cloud, mask), variations
// ("all" or an index) and settings ([{"name", "perturbations": [...], "variations"}]).
// Unknown fields are errors.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace mjbench::benchmark {

// The protocol or records file is malformed: the message is one line naming the file and what is wrong.
class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One evaluation condition: every task is evaluated under each setting of its protocol.
struct Setting {
  std::string name;                        // "" for protocols without settings
  std::vector<std::string> perturbations;  // canonical COLOSSEUM factor names, applied and recorded
  int variation = -1;                      // -1: drawn per episode from its seed (all variations)
};

struct Protocol {
  std::string name;
  std::string description;
  std::string source;     // where the protocol comes from (paper, config file)
  std::string file;       // the file it was read from ("" when built in code)
  std::string reference;  // key of the paper's table in results/data/paper_tables.json, or ""
  std::vector<std::string> tasks;
  std::vector<std::string> cameras = {"front", "left_shoulder", "right_shoulder", "wrist"};
  std::vector<std::string> observation = {"rgb", "depth", "point_cloud"};
  int image_size = 128;
  std::vector<double> scene_bounds;  // x/y/z min then max (PerAct's voxel volume), empty if none
  int train_demos = 100;
  int eval_episodes = 25;
  int seeds = 1;
  int episode_length = 25;
  std::vector<Setting> settings = {Setting{}};
};

// Folder of the built-in protocols: $MJBENCH_PROTOCOLS if set, else the source tree's.
std::string ProtocolDir();
std::vector<std::string> BuiltinProtocolNames();
// A name of a built-in protocol or a path to a JSON file. Throws ProtocolError (malformed file,
// with the file and what is wrong) or std::invalid_argument (unknown name, listing the built-in ones).
Protocol LoadProtocol(const std::string& name_or_path);
Protocol ParseProtocol(const std::string& json_text, const std::string& file);

// The built-in protocols that list a task: suite membership is written only in the protocol
// files (benchmark/protocols/*.json), never in the tasks.
std::vector<std::string> SuitesOf(const std::string& task);

// Tasks of the protocol that are not registered (in the protocol's order).
std::vector<std::string> UnregisteredTasks(const Protocol& protocol);
// Throws std::invalid_argument naming every unregistered task of the protocol.
void RequireRegisteredTasks(const Protocol& protocol);

}  // namespace mjbench::benchmark
