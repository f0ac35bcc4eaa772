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

std::string json_text(const nlohmann::json& json, int indent) {
  return json.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

nlohmann::json to_json(const YAML::Node& node) {
  if (node.IsMap()) {
    nlohmann::json object = nlohmann::json::object();
    for (const auto& item : node) object[item.first.as<std::string>()] = to_json(item.second);
    return object;
  }
  if (node.IsSequence()) {
    nlohmann::json array = nlohmann::json::array();
    for (const auto& item : node) array.push_back(to_json(item));
    return array;
  }
  if (!node.IsScalar()) return nullptr;
  const std::string text = node.Scalar();
  if (text == "true" || text == "false") return text == "true";
  std::istringstream in(text);
  double number;
  if (in >> number && in.eof()) return number;
  return text;
}

}  // namespace quadplan
