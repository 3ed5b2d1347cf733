#include "sim/mujoco_guard.h"

#include <atomic>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>

#include <mujoco/mujoco.h>

namespace mjbench::sim {
namespace {

thread_local std::jmp_buf* active_jump = nullptr;
thread_local char error_message[1024];
thread_local int warning_count = 0;
thread_local char warning_message[1024];
// Every warning of the process, never reset (tests fail on any: tests/mujoco_warning_check.cc).
std::atomic<long> total_warnings{0};
std::mutex total_mutex;
std::string total_last_message;

void OnMujocoError(const char* msg) {
  std::snprintf(error_message, sizeof(error_message), "%s", msg);
  if (active_jump != nullptr) std::longjmp(*active_jump, 1);
  // An error outside a guarded call leaves MuJoCo in an unknown state: stop loudly, never wait on stdin.
  std::fprintf(stderr, "mjbench: fatal MuJoCo error outside a guarded call: %s\n", msg);
  std::abort();
}

void OnMujocoWarning(const char* msg) {
  ++warning_count;
  std::snprintf(warning_message, sizeof(warning_message), "%s", msg);
  total_warnings.fetch_add(1);
  std::lock_guard<std::mutex> lock(total_mutex);
  total_last_message = msg;
}

}  // namespace

void InstallMujocoHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = OnMujocoError;
    mju_user_warning = OnMujocoWarning;
  });
}

int TakeMujocoWarnings(std::string* last_message) {
  int n = warning_count;
  if (last_message != nullptr && n > 0) *last_message = warning_message;
  warning_count = 0;
  return n;
}

long MujocoWarningsSoFar(std::string* last_message) {
  const long n = total_warnings.load();
  if (last_message != nullptr && n > 0) {
    std::lock_guard<std::mutex> lock(total_mutex);
    *last_message = total_last_message;
  }
  return n;
}

namespace internal {

void RunGuardedImpl(GuardedFn fn, void* context) {
  InstallMujocoHandlers();
  std::jmp_buf jump;
  std::jmp_buf* previous = active_jump;
  active_jump = &jump;
  if (setjmp(jump) == 0) {
    fn(context);
    active_jump = previous;
    return;
  }
  active_jump = previous;
  throw MujocoError(std::string("MuJoCo error: ") + error_message);
}

}  // namespace internal
}  // namespace mjbench::sim
