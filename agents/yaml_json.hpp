// A YAML node as JSON: maps, lists, and scalars read as true/false, a number, or text. For the
// files quadplan writes (summary.json's settings) and the sections it hands to plugins.
#pragma once

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

namespace quadplan {

nlohmann::json to_json(const YAML::Node& node);

}  // namespace quadplan
