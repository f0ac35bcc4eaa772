#include "tools/runs/outputs.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "agents/config_node.hpp"
#include "planners/registry.hpp"

namespace quadplan {
namespace fs = std::filesystem;

Scenario with_resolved_planners(const Scenario& scenario) {
  Scenario resolved = scenario;
  resolved.planner = ConfigNode::root(resolved_planner_section(scenario.planner), scenario.file);
  for (ConfigNode& section : resolved.compare) {
    section = ConfigNode::root(resolved_planner_section(section), scenario.file);
  }
  return resolved;
}

std::string planner_kind(const Scenario& scenario) {
  if (!scenario.planner || !scenario.planner->yaml()["kind"]) return "uniform";
  return scenario.planner->yaml()["kind"].as<std::string>("?");
}

void write_file(const fs::path& path, const std::string& text) {
  std::FILE* file = std::fopen(path.c_str(), "wbx");
  const auto fail = [&](int error) {
    if (file != nullptr) std::fclose(file);
    std::error_code ignored;
    if (error != EEXIST) fs::remove(path, ignored);
    throw std::runtime_error(path.string() + ": cannot write: " + std::strerror(error));
  };
  if (file == nullptr) fail(errno);
  if (std::fwrite(text.data(), 1, text.size(), file) != text.size() || std::fflush(file) != 0) {
    fail(errno);
  }
  const int closed = std::fclose(file);
  file = nullptr;
  if (closed != 0) fail(errno);
}

void write_file_whole(const fs::path& path, const std::string& text) {
  const fs::path written = fs::path(path).concat(".partial");
  std::error_code ignored;
  fs::remove(written, ignored);  // this function's own, left by a killed writer
  write_file(written, text);
  fs::rename(written, path);
}

std::string json_text(const nlohmann::json& json, int indent) {
  return json.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace quadplan
