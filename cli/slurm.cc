#include "cli/slurm.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "results/output_file.h"

namespace mjbench::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Single-quoted for bash: 'it'\''s'.
std::string ShellQuoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// #SBATCH lines are split at whitespace by sbatch, without shell quoting.
void RequireNoWhitespace(const std::string& what, const std::string& value) {
  if (value.find_first_of(" \t\n\r") != std::string::npos) {
    throw std::invalid_argument(what + " '" + value + "' has whitespace, which cannot go into an #SBATCH line");
  }
}

// "--mem=8G" or "#SBATCH --mem=8G" -> "#SBATCH --mem=8G".
std::string SbatchLine(const std::string& given) {
  if (given.find_first_of("\n\r") != std::string::npos) {
    throw std::invalid_argument("--sbatch-line '" + given.substr(0, 60) + "': expected one line");
  }
  std::string option = given;
  if (option.rfind("#SBATCH", 0) == 0) option = option.substr(7);
  option.erase(0, option.find_first_not_of(" \t"));
  if (option.empty() || option[0] != '-') {
    throw std::invalid_argument("--sbatch-line '" + given.substr(0, 60) +
                                "': expected an sbatch option such as --mem=8G or --gres=gpu:1");
  }
  return "#SBATCH " + option;
}

std::string FindOnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  for (size_t start = 0; start <= dirs.size();) {
    const size_t colon = std::min(dirs.find(':', start), dirs.size());
    const std::string candidate = dirs.substr(start, colon - start) + "/" + program;
    if (colon > start && ::access(candidate.c_str(), X_OK) == 0) return candidate;
    start = colon + 1;
  }
  return "";
}

// Runs argv (no shell), returns its exit status and what it wrote to stdout and stderr.
int RunProgram(const std::vector<std::string>& argv, std::string* output) {
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::dup2(pipe_fds[1], 1);
    ::dup2(pipe_fds[1], 2);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  ::close(pipe_fds[1]);
  char buf[4096];
  for (ssize_t n; (n = ::read(pipe_fds[0], buf, sizeof buf)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    output->append(buf, static_cast<size_t>(n));
  }
  ::close(pipe_fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

std::string UtcNow() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  ::gmtime_r(&now, &utc);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buf;
}

const std::set<std::string>& SlurmOptionNames() {
  static const std::set<std::string> names = {"--slurm", "--print",         "--shards",     "--partition",
                                              "--time",  "--cpus-per-task", "--sbatch-line"};
  return names;
}

}  // namespace

void AddSlurmOptions(CLI::App* cmd, SlurmArgs& args, CLI::Option* shard) {
  CLI::Option* slurm =
      cmd->add_flag("--slurm", args.slurm,
                    "Submit as a Slurm job array instead of running here: array task I runs --shard I/N into --out "
                    "(docs/cluster.md); submitting again runs only what is missing")
          ->excludes(shard);
  cmd->add_flag("--print", args.print, "With --slurm: write OUT/slurm/<command>.sbatch and print it, submit nothing")
      ->needs(slurm);
  cmd->add_option("--shards", args.shards, "With --slurm: shards N, one array task each (required)")
      ->check(IntegerInRange(1, 1000000))
      ->needs(slurm);
  cmd->add_option("--partition", args.partition, "With --slurm: sbatch --partition")->needs(slurm);
  cmd->add_option("--time", args.time, "With --slurm: sbatch --time per array task (e.g. 4:00:00, 1-00:00:00)")
      ->needs(slurm);
  cmd->add_option("--cpus-per-task", args.cpus_per_task,
                  "With --slurm: CPUs per array task (default: the workers; --workers defaults to it)")
      ->check(IntegerInRange(1, 4096))
      ->needs(slurm);
  cmd->add_option("--sbatch-line", args.sbatch_lines,
                  "With --slurm: an extra #SBATCH line, e.g. --sbatch-line=--mem=8G (repeatable)")
      ->needs(slurm);
}

std::vector<std::string> GivenArguments(const CLI::App* cmd, const std::set<std::string>& leave_out) {
  std::vector<std::string> out;
  for (const CLI::Option* option : cmd->get_options()) {
    const std::string name = option->get_name();
    if (option->count() == 0 || name == "--help" || leave_out.count(name) || SlurmOptionNames().count(name)) continue;
    if (option->get_expected_max() == 0) {
      out.push_back(name);  // a flag
      continue;
    }
    for (const std::string& value : option->results()) out.push_back(name + "=" + value);
  }
  return out;
}

std::string ArrayRanges(const std::vector<int>& ids) {
  std::string out;
  for (size_t i = 0; i < ids.size();) {
    size_t j = i;
    while (j + 1 < ids.size() && ids[j + 1] == ids[j] + 1) ++j;
    out += (out.empty() ? "" : ",") + std::to_string(ids[i]) + (j > i ? "-" + std::to_string(ids[j]) : "");
    i = j + 1;
  }
  return out;
}

std::string SubmitSlurmArray(const SlurmArgs& args, const SlurmJob& job) {
  if (args.shards < 1) throw std::invalid_argument("--slurm needs --shards N (the number of array tasks)");
  if (job.shards.empty()) throw std::invalid_argument("no shard to submit");
  if (!args.partition.empty()) RequireNoWhitespace("--partition", args.partition);
  if (!args.time.empty()) {
    if (args.time.find_first_not_of("0123456789:-") != std::string::npos) {
      throw std::invalid_argument("--time '" + args.time +
                                  "': expected a Slurm time limit such as 90, 4:00:00 or 1-12:00:00");
    }
  }
  std::vector<std::string> extra;
  for (const std::string& line : args.sbatch_lines) extra.push_back(SbatchLine(line));

  const std::string self = fs::read_symlink("/proc/self/exe").string();
  const std::string cwd = fs::current_path().string();
  const std::string out = fs::absolute(job.out).lexically_normal().string();
  RequireNoWhitespace("the mjbench binary's path", self);
  RequireNoWhitespace("the working directory", cwd);
  RequireNoWhitespace("--out", out);
  const std::string slurm_dir = out + "/slurm";
  fs::create_directories(slurm_dir);

  std::string script = "#!/bin/bash\n";
  script += "# mjbench " + job.command + " as a Slurm job array, written by `mjbench " + job.command +
            " --slurm`: array task I runs\n# shard I of " + std::to_string(args.shards) + " into " + out +
            " (submitting again runs only what is missing there).\n";
  script += "#SBATCH --job-name=" + job.job_name + "\n";
  script += "#SBATCH --array=" + ArrayRanges(job.shards) + "\n";
  script += "#SBATCH --ntasks=1\n";
  script += "#SBATCH --cpus-per-task=" + std::to_string(job.cpus_per_task) + "\n";
  if (!args.partition.empty()) script += "#SBATCH --partition=" + args.partition + "\n";
  if (!args.time.empty()) script += "#SBATCH --time=" + args.time + "\n";
  script += "#SBATCH --chdir=" + cwd + "\n";
  script += "#SBATCH --output=" + slurm_dir + "/" + job.command + "-%A_%a.out\n";
  for (const std::string& line : extra) script += line + "\n";
  script += "set -euo pipefail\n";
  script += "exec " + ShellQuoted(self) + " " + job.command;
  for (const std::string& a : job.arguments) script += " " + ShellQuoted(a);
  script += " --shard \"${SLURM_ARRAY_TASK_ID}/" + std::to_string(args.shards) + "\"\n";
  const std::string script_path = slurm_dir + "/" + job.command + ".sbatch";
  results::WriteFileAtomically(script_path, script);

  if (args.print) {
    std::printf("%s", script.c_str());
    std::printf("# written to %s (not submitted: sbatch %s)\n", script_path.c_str(), script_path.c_str());
    return "";
  }
  const std::string sbatch = FindOnPath("sbatch");
  if (sbatch.empty()) {
    throw std::runtime_error("sbatch is not on PATH: --slurm needs Slurm's client commands (the script is written to " +
                             script_path + "; --print only writes it)");
  }
  std::string output;
  const int status = RunProgram({sbatch, "--parsable", script_path}, &output);
  while (!output.empty() && (output.back() == '\n' || output.back() == '\r')) output.pop_back();
  if (status != 0) throw std::runtime_error("sbatch refused " + script_path + ": " + output);
  // --parsable: "JOBID" or "JOBID;CLUSTER", after any warnings sbatch printed.
  const size_t last_line = output.rfind('\n');
  std::string job_id = output.substr(last_line == std::string::npos ? 0 : last_line + 1);
  job_id = job_id.substr(0, job_id.find(';'));
  if (job_id.empty() || job_id.find_first_not_of("0123456789") != std::string::npos) {
    throw std::runtime_error("sbatch printed no job id for " + script_path + ": " + output);
  }
  const json line = {{"job_id", job_id},      {"command", job.command},           {"arguments", job.arguments},
                     {"shards", args.shards}, {"array", ArrayRanges(job.shards)}, {"cwd", cwd},
                     {"script", script_path}, {"submitted_at", UtcNow()}};
  results::OutputFile manifest(slurm_dir + "/submissions.jsonl", results::OutputFile::Mode::kAppend);
  manifest.Write(line.dump() + "\n");
  manifest.Sync();
  manifest.Close();
  return job_id;
}

std::vector<SlurmSubmission> ReadSlurmSubmissions(const std::string& out) {
  std::vector<SlurmSubmission> submissions;
  const std::string path = out + "/slurm/submissions.jsonl";
  std::ifstream in(path);
  std::string text;
  for (int number = 1; std::getline(in, text); ++number) {
    if (text.empty()) continue;
    try {
      const json j = json::parse(text);
      SlurmSubmission s;
      s.job_id = j.at("job_id").get<std::string>();
      s.command = j.at("command").get<std::string>();
      s.arguments = j.at("arguments").get<std::vector<std::string>>();
      s.shards = j.at("shards").get<int>();
      s.array = j.at("array").get<std::string>();
      s.cwd = j.at("cwd").get<std::string>();
      submissions.push_back(s);
    } catch (const std::exception& e) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": not a submission line (" + e.what() + ")");
    }
  }
  return submissions;
}

}  // namespace mjbench::cli
