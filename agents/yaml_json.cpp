#include "agents/yaml_json.hpp"

#include <charconv>
#include <cstdint>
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
  // A whole number stays one (a planner's `steps: 10` reads as 10, not 10.0).
  std::int64_t whole;
  const char* end = text.data() + text.size();
  if (const auto [at, error] = std::from_chars(text.data(), end, whole);
      error == std::errc() && at == end) {
    return whole;
  }
  std::istringstream in(text);
  double number;
  if (in >> number && in.eof()) return number;
  return text;
}

}  // namespace quadplan
