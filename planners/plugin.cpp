// `plugin`: a planner of the user's own in a shared library, loaded with dlopen and driven
// through the C ABI of planners/include/quadplan/planner_plugin.h.
#include <dlfcn.h>

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>

#include "agents/yaml_json.hpp"
#include "planners/registry.hpp"
#include "quadplan/planner_plugin.h"

namespace quadplan {
namespace {

constexpr const char* kEntry = "quadplan_planner_plugin";

// A loaded library, shared by the planners of all threads that use it; closed with the last.
struct PluginLibrary {
  void* handle = nullptr;
  const quadplan_planner_api* api = nullptr;
  // The table's decide_direction; NULL for a version-1 table, which ends before it.
  decltype(quadplan_planner_api::decide_direction) decide_direction = nullptr;
  ~PluginLibrary() {
    if (handle != nullptr) dlclose(handle);
  }
};

// One library per path, loaded once however many planners (one a worker) use it.
std::shared_ptr<const PluginLibrary> load_library(const std::string& path,
                                                  const ConfigNode& field) {
  static std::mutex mutex;
  static std::map<std::string, std::weak_ptr<const PluginLibrary>> loaded;
  const std::lock_guard<std::mutex> lock(mutex);
  if (auto library = loaded[path].lock()) return library;
  auto library = std::make_shared<PluginLibrary>();
  // Absolute: a bare file name would make dlopen search the system's library folders instead.
  const std::string file = std::filesystem::absolute(path).lexically_normal().string();
  library->handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (library->handle == nullptr) field.fail(std::string("cannot load the plugin: ") + dlerror());
  using Entry = const quadplan_planner_api* (*)();
  const auto entry = reinterpret_cast<Entry>(dlsym(library->handle, kEntry));
  if (entry == nullptr) {
    field.fail(path + " exports no " + kEntry +
               "() (a planner plugin defines it: quadplan/planner_plugin.h)");
  }
  library->api = entry();
  if (library->api == nullptr) field.fail(std::string(kEntry) + "() returned NULL");
  const std::uint32_t version = library->api->abi_version;
  if (version != 1 && version != QUADPLAN_PLANNER_ABI_VERSION) {
    field.fail("the plugin speaks planner ABI version " + std::to_string(version) +
               ", this quadplan versions 1 and " + std::to_string(QUADPLAN_PLANNER_ABI_VERSION) +
               ": rebuild it against this quadplan's quadplan/planner_plugin.h");
  }
  const quadplan_planner_api& api = *library->api;
  if (!api.create || !api.reset || !api.destroy) {
    field.fail("the plugin's function table has a NULL entry (create, reset, destroy)");
  }
  if (version >= 2) library->decide_direction = api.decide_direction;
  loaded[path] = library;
  return library;
}

struct PluginParams {
  std::string library;              // as read: relative to the scenario's folder, normalised
  YAML::Node params;                // the section's `params`, handed over as JSON
  std::optional<ConfigNode> field;  // `library`, for messages
};

PluginParams read_plugin_params(const ConfigNode& section) {
  if (!section.has("library")) {
    section.fail("missing field `library` (path of the planner's shared library)");
  }
  PluginParams p;
  p.field = section.child("library");
  std::filesystem::path path(p.field->as_string());
  // A path in the file is relative to the file; one given with --set, to the working folder.
  if (path.is_relative() && !p.field->from_command_line()) {
    path = std::filesystem::path(section.file()).parent_path() / path;
  }
  p.library = path.lexically_normal().string();
  p.params = foreign_params(section, "handed to the plugin as JSON");
  return p;
}

class PluginPlanner final : public Planner {
 public:
  PluginPlanner(std::shared_ptr<const PluginLibrary> library, void* planner)
      : library_(std::move(library)), planner_(planner) {}
  ~PluginPlanner() override { library_->api->destroy(planner_); }
  PluginPlanner(const PluginPlanner&) = delete;
  PluginPlanner& operator=(const PluginPlanner&) = delete;

  void reset(std::uint64_t seed) override { library_->api->reset(planner_, seed); }

  int decide(const Observation& o) override {
    char error[512] = "";
    const std::int32_t action =
        library_->api->decide(planner_, &observation(o), error, sizeof error);
    if (action < 0 || action >= kActionCount) {
      // The planner's failure, not the input's: that episode ends with planner_error.
      error[sizeof error - 1] = '\0';
      throw PlannerError(action == -1 && error[0] != '\0'
                             ? std::string("the plugin's decide failed: ") + error
                             : "the plugin's decide returned " + std::to_string(action) +
                                   ", not an action in [0, " + std::to_string(kActionCount) + ")");
    }
    return action;
  }

  Eigen::Vector3d decide_direction(const Observation& o) override {
    char error[512] = "";
    double direction[3] = {0, 0, 0};
    const std::int32_t status =
        library_->decide_direction(planner_, &observation(o), direction, error, sizeof error);
    if (status != 0) {
      error[sizeof error - 1] = '\0';
      throw PlannerError(status == -1 && error[0] != '\0'
                             ? std::string("the plugin's decide_direction failed: ") + error
                             : "the plugin's decide_direction returned " + std::to_string(status) +
                                   ", not 0");
    }
    return {direction[0], direction[1], direction[2]};
  }

 private:
  // The C view of an observation, in storage kept from one call to the next.
  const quadplan_observation& observation(const Observation& o) {
    quadplan_observation& c = c_;
    c.step = o.step;
    c.time = o.time;
    for (int a = 0; a < 3; ++a) {
      c.position[a] = o.vehicle.position[a];
      c.velocity[a] = o.vehicle.velocity[a];
      c.goal[a] = o.goal[a];
    }
    spheres_.resize(7 * o.obstacles.size());  // capacity kept: no allocation after the first
    double* row = spheres_.data();
    for (const ObstacleView& s : o.obstacles) {
      for (int a = 0; a < 3; ++a) row[a] = s.center[a];
      for (int a = 0; a < 3; ++a) row[3 + a] = s.velocity[a];
      row[6] = s.radius;
      row += 7;
    }
    c.sphere_count = static_cast<std::int32_t>(o.obstacles.size());
    c.spheres = spheres_.data();
    c.feature_count = static_cast<std::int32_t>(o.features.size());
    c.features = o.features.data();
    return c;
  }

  std::shared_ptr<const PluginLibrary> library_;
  void* planner_;
  std::vector<double> spheres_;
  quadplan_observation c_{};
};

std::unique_ptr<Planner> make_plugin_planner(const ConfigNode& section, ActionSpace actions) {
  const PluginParams p = read_plugin_params(section);
  const auto library = load_library(p.library, *p.field);
  if (actions == ActionSpace::kContinuous && library->decide_direction == nullptr) {
    p.field->fail(library->api->abi_version == 1
                      ? "task.actions is continuous, but the plugin speaks ABI version 1, which "
                        "has no decide_direction: rebuild it against this quadplan's "
                        "quadplan/planner_plugin.h and give decide_direction"
                      : "task.actions is continuous, but the plugin's decide_direction is NULL "
                        "(it commands discrete actions only)");
  }
  if (actions == ActionSpace::kDiscrete && library->api->decide == nullptr) {
    p.field->fail(
        "the plugin's decide is NULL (it commands directions only): set task.actions: "
        "continuous");
  }
  const std::string json = to_json(p.params).dump();
  char error[512] = "";
  void* planner = library->api->create(json.c_str(), error, sizeof error);
  if (planner == nullptr) {
    error[sizeof error - 1] = '\0';
    const ConfigNode where = section.has("params") ? section.child("params") : *p.field;
    where.fail(std::string("the plugin refused its params: ") +
               (error[0] != '\0' ? error : "(no reason given)"));
  }
  return std::make_unique<PluginPlanner>(library, planner);
}

}  // namespace

PlannerKind plugin_planner() {
  PlannerKind row;
  row.kind = "plugin";
  row.doc = "a planner of your own in a shared library (C ABI: quadplan/planner_plugin.h)";
  row.make = make_plugin_planner;
  row.continuous_actions = true;
  row.resolve = [](const ConfigNode& section) {
    const PluginParams p = read_plugin_params(section);
    YAML::Node map(YAML::NodeType::Map);
    // Absolute, so that a run folder's copy of the section finds the same library.
    map["library"] =
        std::filesystem::absolute(std::filesystem::path(p.library)).lexically_normal().string();
    map["params"] = p.params;
    map["params"].SetStyle(YAML::EmitterStyle::Flow);  // one line, whether given or not
    return map;
  };
  row.cost = [](const ConfigNode& section) {
    read_plugin_params(section);
    return PlannerCost{};  // unknown: the plugin's own business
  };
  row.parameters = [] {
    return std::vector<FieldDoc>{
        {"", "library", "(required)", "", "a file path",
         "the plugin's shared library (exports quadplan_planner_plugin()), relative to the "
         "scenario file's folder, or to the working folder when given with --set"},
        {"", "params", "{}", "", "a map",
         "handed to the plugin's create() as JSON text, unchecked by quadplan"}};
  };
  return row;
}

}  // namespace quadplan
