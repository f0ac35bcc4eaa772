#include "tools/runs/learning_loader.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>

#include "planners/registry.hpp"

namespace quadplan {
namespace {

std::string& configured_path() {
  static std::string path;
  return path;
}

std::filesystem::path module_path() {
  if (const char* path = std::getenv("QUADPLAN_LEARNING_MODULE")) return path;
  if (!configured_path().empty()) return configured_path();
  return std::filesystem::read_symlink("/proc/self/exe").parent_path() / "libquadplan_learning.so";
}

const learning::ModuleApi* load() {
  const std::string path = module_path().string();
  // OpenBLAS (under torch) reads this when it loads: one thread per call, since each worker
  // thread already runs its own planner; a user's own setting wins.
  ::setenv("OPENBLAS_NUM_THREADS", "1", 0);
  // Never closed: torch's libraries do not unload cleanly.
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    throw std::runtime_error("cannot load the learning module " + path + " (" + ::dlerror() +
                             "); is quadplan built with QUADPLAN_LEARNING=ON?");
  }
  using Entry = const learning::ModuleApi* (*)();
  const auto entry = reinterpret_cast<Entry>(::dlsym(handle, learning::kModuleEntry));
  if (entry == nullptr || entry()->version != learning::kModuleVersion) {
    throw std::runtime_error(path + " is not a learning module of this quadplan version");
  }
  return entry();
}

std::unique_ptr<Planner> make_through_module(const ConfigNode& section) {
  const learning::ModuleApi* api = nullptr;
  try {
    api = &learning_module();
  } catch (const std::runtime_error& e) {
    section.fail(e.what());
  }
  return api->make_planner(section);
}

}  // namespace

const learning::ModuleApi& learning_module() {
  static std::once_flag once;
  static const learning::ModuleApi* api = nullptr;
  static std::string failure;
  std::call_once(once, [] {
    try {
      api = load();
    } catch (const std::runtime_error& e) {
      failure = e.what();
    }
  });
  if (api == nullptr) throw std::runtime_error(failure);
  return *api;
}

void set_learning_module_path(const std::string& path) {
  configured_path() = path;
}

void install_learned_planners() {
  set_learned_planner_factory(make_through_module);
}

}  // namespace quadplan
