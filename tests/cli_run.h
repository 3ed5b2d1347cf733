// Running shell commands and the mjbench binary from a test (the binary's path comes from the
// test's MJBENCH_CLI definition in tests/CMakeLists.txt).
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace mjbench::testing {

struct Output {
  int status = -1;   // exit status, -1 if the command did not exit normally
  std::string text;  // what it printed on stdout (and stderr, for Mjbench)
};

// Runs a shell command line, capturing what it prints on stdout.
inline Output Shell(const std::string& cmd) {
  Output out;
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.text.append(buf, n);
  const int status = ::pclose(p);
  out.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

#ifdef MJBENCH_CLI
// Runs the mjbench binary with arguments (shell-quoted by the caller where needed), stderr included.
// (Appended in place: with the precompiled headers, GCC 12 at -O3 reports a false -Warray-bounds
// inside libstdc++'s string code for the chained operator+ this was.)
inline Output Mjbench(const std::string& args) {
  std::string cmd = MJBENCH_CLI;
  cmd.append(" ").append(args).append(" 2>&1");
  return Shell(cmd);
}
#endif

}  // namespace mjbench::testing
