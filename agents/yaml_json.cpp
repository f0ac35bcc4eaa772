#include "agents/yaml_json.hpp"

#include <sstream>
#include <string>

namespace quadplan {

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
