// Safe calls into MuJoCo 2.2 from a headless process.
//
// MuJoCo's default error handler prints "Press Enter to exit", waits on stdin and exits: fatal for a
// benchmark runner. InstallMujocoHandlers() replaces it; RunGuarded() turns a MuJoCo error raised
// inside the callable into a C++ MujocoError. The jump back happens with longjmp over MuJoCo's C
// frames only, so the callable must not own objects with destructors.
#pragma once

#include <stdexcept>
#include <string>

namespace mjbench::sim {

class MujocoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Idempotent; every constructor of a Scene calls it before touching MuJoCo.
void InstallMujocoHandlers();

// Number of MuJoCo warnings seen by this thread since the last call, and the last message.
int TakeMujocoWarnings(std::string* last_message = nullptr);
// Number of MuJoCo warnings in the whole process so far (TakeMujocoWarnings does not reset it),
// and the last message.
long MujocoWarningsSoFar(std::string* last_message = nullptr);

namespace internal {
using GuardedFn = void (*)(void* context);
void RunGuardedImpl(GuardedFn fn, void* context);
}  // namespace internal

// Runs fn(); a MuJoCo error inside it becomes a MujocoError thrown from here.
template <class F>
void RunGuarded(F&& fn) {
  internal::RunGuardedImpl([](void* c) { (*static_cast<F*>(c))(); }, &fn);
}

}  // namespace mjbench::sim
