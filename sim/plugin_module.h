// Loading a plugin module of this build (a shared library dlopen'ed on first use, so that the
// programs that never need it do not map its dependencies at start: libtorch's ~290 libraries,
// OpenCV videoio's 244). A module exports one C function returning its API table, a struct whose
// first field is `int version`; a table of another version is another build's module.
#pragma once

#include <dlfcn.h>

#include <mutex>
#include <stdexcept>
#include <string>

namespace mjbench::sim {

// Loads the module at `path` once per process (and per Api type: one module per table type) and
// returns its table; it stays loaded. Throws std::runtime_error, the same every call, when the
// module cannot be loaded or is not this build's: "cannot load <what>: <dlerror>" or "<what> <path>
// is not this build's (rebuild the target <target>)".
template <typename Api>
const Api& LoadPluginModule(const char* path, const char* entry_symbol, int version, const char* what,
                            const char* target) {
  static const Api* api = nullptr;
  static std::string error;
  static std::once_flag once;
  std::call_once(once, [&] {
    void* handle = ::dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = ::dlerror();
      error = std::string("cannot load ") + what + ": " + (why ? why : path);
      return;
    }
    using Entry = const Api* (*)();
    const auto entry = reinterpret_cast<Entry>(::dlsym(handle, entry_symbol));
    if (!entry || !entry() || entry()->version != version) {
      error = std::string(what) + " " + path + " is not this build's (rebuild the target " + target + ")";
      return;
    }
    api = entry();
  });
  if (!api) throw std::runtime_error(error);
  return *api;
}

}  // namespace mjbench::sim
