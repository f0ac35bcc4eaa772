#include "agents/fields.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

namespace quadplan {

void FieldVisitor::integer(const char* name, int& value, const char* unit, Limits limits,
                           const char* doc) {
  std::int64_t wide = value;
  integer(name, wide, unit, limits, doc);
  value = static_cast<int>(wide);  // the limits keep it in range
}

namespace {

void check(const ConfigNode& node, double value, Limits limits, const char* unit) {
  limits.unit = unit;
  node.check_limits(value, limits, node.yaml().Scalar());
}

std::string join(const std::vector<std::string>& items) {
  std::string text;
  for (const std::string& item : items) text += (text.empty() ? "" : ", ") + item;
  return text;
}

YAML::Node flow_vector(const Eigen::Vector3d& v) {
  YAML::Node node(YAML::NodeType::Sequence);
  for (int i = 0; i < 3; ++i) node.push_back(format_number(v[i]));
  node.SetStyle(YAML::EmitterStyle::Flow);
  return node;
}

std::string vector_text(const Eigen::Vector3d& v) {
  if (v.x() == v.y() && v.y() == v.z()) return format_number(v.x());
  // Appended, not "[" + ...: GCC 12 warns falsely (-Wrestrict) on the latter.
  std::string text = "[";
  text += format_number(v.x()) + ", " + format_number(v.y()) + ", " + format_number(v.z()) + "]";
  return text;
}

}  // namespace

// ---- reading ----------------------------------------------------------------------------------

void ReadFields::number(const char* name, double& value, const char* unit, Limits limits,
                        const char*) {
  const auto node = section_.optional_child(name);
  if (!node) return;
  const double read = node->as_number();
  check(*node, read, limits, unit);
  value = read;
}

void ReadFields::integer(const char* name, std::int64_t& value, const char* unit, Limits limits,
                         const char*) {
  const auto node = section_.optional_child(name);
  if (!node) return;
  // Read as a number (so 1e6 is a million); the limits keep it well inside 2^53.
  const double read = node->as_number();
  if (read != std::floor(read)) node->fail("expected an integer, got " + node->describe());
  check(*node, read, limits, unit);
  value = static_cast<std::int64_t>(read);
}

void ReadFields::boolean(const char* name, bool& value, const char*) {
  if (const auto node = section_.optional_child(name)) value = node->as_bool();
}

void ReadFields::choice(const char* name, std::string& value,
                        const std::vector<std::string>& choices, const char*) {
  const auto node = section_.optional_child(name);
  if (!node) return;
  const std::string read = node->as_string();
  if (std::find(choices.begin(), choices.end(), read) == choices.end()) {
    node->fail("must be one of " + join(choices) + "; got " + node->describe());
  }
  value = read;
}

void ReadFields::vector3(const char* name, Eigen::Vector3d& value, const char* unit, Limits limits,
                         const char*) {
  const auto node = section_.optional_child(name);
  if (!node) return;
  if (node->is_scalar()) {
    const double read = node->as_number();
    check(*node, read, limits, unit);
    value = Eigen::Vector3d::Constant(read);
    return;
  }
  const Eigen::Vector3d read = node->as_vector3();
  for (int axis = 0; axis < 3; ++axis) check(node->element(axis), read[axis], limits, unit);
  value = read;
}

// ---- writing ----------------------------------------------------------------------------------

void WriteFields::number(const char* name, double& value, const char*, Limits, const char*) {
  map_[name] = format_number(value);
}

void WriteFields::integer(const char* name, std::int64_t& value, const char*, Limits, const char*) {
  map_[name] = std::to_string(value);
}

void WriteFields::boolean(const char* name, bool& value, const char*) {
  map_[name] = value ? "true" : "false";
}

void WriteFields::choice(const char* name, std::string& value, const std::vector<std::string>&,
                         const char*) {
  map_[name] = value;
}

void WriteFields::vector3(const char* name, Eigen::Vector3d& value, const char*, Limits,
                          const char*) {
  map_[name] = flow_vector(value);
}

// ---- documenting ------------------------------------------------------------------------------

void DocFields::number(const char* name, double& value, const char* unit, Limits limits,
                       const char* doc) {
  rows.push_back({name, format_number(value), unit, limits_text(limits), doc});
}

void DocFields::integer(const char* name, std::int64_t& value, const char* unit, Limits limits,
                        const char* doc) {
  rows.push_back({name, std::to_string(value), unit, limits_text(limits), doc});
}

void DocFields::boolean(const char* name, bool& value, const char* doc) {
  rows.push_back({name, value ? "true" : "false", "", "true, false", doc});
}

void DocFields::choice(const char* name, std::string& value,
                       const std::vector<std::string>& choices, const char* doc) {
  rows.push_back({name, value, "", join(choices), doc});
}

void DocFields::vector3(const char* name, Eigen::Vector3d& value, const char* unit, Limits limits,
                        const char* doc) {
  rows.push_back({name, vector_text(value), unit, limits_text(limits) + " per axis", doc});
}

}  // namespace quadplan
