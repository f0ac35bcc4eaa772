#include "agents/fields.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <string>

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

// "parent.key" (config_node.cpp's join_path does the same for its messages).
std::string field_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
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

std::string range_text(const Range& r) {
  if (r.lo == r.hi) return format_number(r.lo);
  std::string text = "[";
  text += format_number(r.lo) + ", " + format_number(r.hi) + "]";
  return text;
}

// A vector3 (a number for every axis, or [x, y, z]) within `limits`.
Eigen::Vector3d read_vector3(const ConfigNode& node, Limits limits, const char* unit) {
  if (node.is_scalar()) {
    const double read = node.as_number();
    check(node, read, limits, unit);
    return Eigen::Vector3d::Constant(read);
  }
  const Eigen::Vector3d read = node.as_vector3();
  for (int axis = 0; axis < 3; ++axis) check(node.element(axis), read[axis], limits, unit);
  return read;
}

// How a range was written, for "got ..." in messages about it.
std::string written(const ConfigNode& node, const Range& value) {
  if (node.is_scalar()) return node.yaml().Scalar();
  if (node.is_sequence() && node.size() == 2 && node.yaml()[0].IsScalar() &&
      node.yaml()[1].IsScalar()) {
    return "[" + node.yaml()[0].Scalar() + ", " + node.yaml()[1].Scalar() + "]";
  }
  return range_text(value);
}

std::uint64_t read_unsigned(const ConfigNode& node) {
  if (!node.is_plain_scalar()) {
    node.fail("expected a non-negative integer, got " + node.describe());
  }
  std::uint64_t value = 0;
  if (const std::string problem = seed_problem(node.yaml().Scalar(), value); !problem.empty()) {
    node.fail(problem);
  }
  return value;
}

}  // namespace

// ---- reading ----------------------------------------------------------------------------------

ReadFields::ReadFields(const ConfigNode& section, std::map<std::string, std::string>* locations)
    : section_(section), locations_(locations) {
  if (locations_) (*locations_)[section_.path()] = section_.location();
}

std::optional<ConfigNode> ReadFields::field(const char* name) {
  auto node = section_.optional_child(name);
  if (locations_) {
    (*locations_)[field_path(section_.path(), name)] =
        node ? node->location() : section_.location();
  }
  return node;
}

void ReadFields::number(const char* name, double& value, const char* unit, Limits limits,
                        const char*) {
  const auto node = field(name);
  if (!node) return;
  const double read = node->as_number();
  check(*node, read, limits, unit);
  value = read;
}

void ReadFields::integer(const char* name, std::int64_t& value, const char* unit, Limits limits,
                         const char*) {
  const auto node = field(name);
  if (!node) return;
  if (!node->is_scalar()) node->as_number();  // "expected a number, got a map"
  // Digits, as scenarios/README.md says: 5.0, 5e0 and 1e9 are refused (a decimal point or an
  // exponent says a measurement, not a count). The limits keep it well inside 2^53.
  const auto not_integer = [&] {
    double number = 0;
    const std::string& written = node->yaml().Scalar();
    const auto as_double = std::from_chars(written.data(), written.data() + written.size(), number);
    const bool numeric = !written.empty() && as_double.ptr == written.data() + written.size();
    node->fail(
        "expected an integer, got " + node->describe() +
        (numeric && node->is_plain_scalar() ? " (digits only: no decimal point or exponent)" : ""));
  };
  if (!node->is_plain_scalar()) not_integer();
  const std::string& text = node->yaml().Scalar();
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') ++begin;
  if (begin == end || *begin == '+' || (*begin == '-' && begin != text.data())) not_integer();
  std::int64_t read = 0;
  const auto parsed = std::from_chars(begin, end, read);
  if (parsed.ptr != end) not_integer();
  if (parsed.ec == std::errc::result_out_of_range) {
    check(*node, *begin == '-' ? -HUGE_VAL : HUGE_VAL, limits, unit);
  } else if (parsed.ec != std::errc()) {
    not_integer();
  }
  check(*node, static_cast<double>(read), limits, unit);
  value = read;
}

void ReadFields::seed(const char* name, std::uint64_t& value, const char*) {
  if (const auto node = field(name)) value = read_unsigned(*node);
}

void ReadFields::boolean(const char* name, bool& value, const char*) {
  if (const auto node = field(name)) value = node->as_bool();
}

void ReadFields::text(const char* name, std::string& value, const char*, const char*) {
  if (const auto node = field(name)) value = node->as_string();
}

void ReadFields::choice(const char* name, std::string& value,
                        const std::vector<std::string>& choices, const char*) {
  const auto node = field(name);
  if (!node) return;
  const std::string read = node->as_string();
  if (std::find(choices.begin(), choices.end(), read) == choices.end()) {
    node->fail("must be one of " + join(choices) + "; got " + node->describe());
  }
  value = read;
}

void ReadFields::vector3(const char* name, Eigen::Vector3d& value, const char* unit, Limits limits,
                         const char*) {
  if (const auto node = field(name)) value = read_vector3(*node, limits, unit);
}

void ReadFields::point(const char* name, Eigen::Vector3d& value, const char* unit, Limits limits,
                       const char*) {
  const auto node = field(name);
  if (!node) return;
  const Eigen::Vector3d read = node->as_vector3();
  for (int axis = 0; axis < 3; ++axis) check(node->element(axis), read[axis], limits, unit);
  value = read;
}

void ReadFields::range(const char* name, Range& value, const char* unit, Limits limits,
                       const char*) {
  const auto node = field(name);
  if (!node) return;
  const Range read = node->as_range();
  limits.unit = unit;
  node->check_limits(read.lo, limits, written(*node, read));
  node->check_limits(read.hi, limits, written(*node, read));
  value = read;
}

void ReadFields::vector_range(const char* name, Eigen::Vector3d& lo,
                              std::optional<Eigen::Vector3d>& hi, const char* unit, Limits limits,
                              const char*) {
  const auto node = field(name);
  if (!node) return;
  if (!node->is_map()) {
    lo = read_vector3(*node, limits, unit);
    hi.reset();
    return;
  }
  // Both looked up before finish(), so a misspelt key is reported as such, not as missing.
  const auto min = node->optional_child("min");
  const auto max = node->optional_child("max");
  node->finish();
  const Eigen::Vector3d low = read_vector3(min ? *min : node->child("min"), limits, unit);
  const ConfigNode max_node = max ? *max : node->child("max");
  const Eigen::Vector3d high = read_vector3(max_node, limits, unit);
  static const char* kAxes[] = {"x", "y", "z"};
  for (int axis = 0; axis < 3; ++axis) {
    if (!(low[axis] <= high[axis])) {
      max_node.fail("must be >= min on every axis; " + std::string(kAxes[axis]) + ": " +
                    format_number(high[axis]) + " < " + format_number(low[axis]));
    }
  }
  lo = low;
  hi = high;
}

void ReadFields::optional(const char* name, bool& given, const char* unset_word, const char*,
                          const DeclareFields& declare) {
  const auto node = section_.optional_child(name);
  if (unset_word != nullptr && node && node->is_scalar() && node->yaml().Scalar() == unset_word) {
    field(name);
    given = false;
    return;
  }
  if (unset_word != nullptr && node && node->is_scalar()) {
    node->fail(std::string("expected [x, y, z] or ") + unset_word + ", got " + node->describe());
  }
  if (node) given = true;
  declare(*this);
}

void ReadFields::read_nested(const ConfigNode& node, const DeclareFields& fields,
                             const std::string& what) {
  if (!node.is_map()) node.fail("expected " + what + ", got " + node.describe());
  ReadFields nested(node, locations_);
  fields(nested);
  node.finish(nested.finish_hint_);
}

void ReadFields::section(const char* name, const char*, const DeclareFields& fields) {
  if (!section_.has(name)) {
    YAML::Node parent = section_.yaml();  // shares the document's node
    parent[name] = YAML::Node(YAML::NodeType::Map);
  }
  read_nested(*field(name), fields, "a map");
}

void ReadFields::list(const char* name, const char*, ListFields& items) {
  const auto node = field(name);
  if (!node) return;
  if (!node->is_sequence()) node->fail("expected a list of maps, got " + node->describe());
  items.resize(node->size());
  for (std::size_t i = 0; i < node->size(); ++i) {
    read_nested(
        node->element(i), [&](FieldVisitor& v) { items.visit(v, i); }, "a map");
  }
}

void ReadFields::alternatives(const char* name, std::size_t& index,
                              const std::vector<std::string>& names,
                              const std::function<void(FieldVisitor&, std::size_t)>& fields,
                              const char* doc) {
  std::string chosen = names.at(index);
  choice(name, chosen, names, doc);
  index = std::find(names.begin(), names.end(), chosen) - names.begin();
  finish_hint_ = std::string(name) + ": " + chosen;
  fields(*this, index);
}

// ---- writing ----------------------------------------------------------------------------------

void WriteFields::number(const char* name, double& value, const char*, Limits, const char*) {
  map_[name] = format_number(value);
}

void WriteFields::integer(const char* name, std::int64_t& value, const char*, Limits, const char*) {
  map_[name] = std::to_string(value);
}

void WriteFields::seed(const char* name, std::uint64_t& value, const char*) {
  map_[name] = std::to_string(value);
}

void WriteFields::boolean(const char* name, bool& value, const char*) {
  map_[name] = value ? "true" : "false";
}

void WriteFields::text(const char* name, std::string& value, const char*, const char*) {
  map_[name] = value;
}

void WriteFields::choice(const char* name, std::string& value, const std::vector<std::string>&,
                         const char*) {
  map_[name] = value;
}

void WriteFields::vector3(const char* name, Eigen::Vector3d& value, const char*, Limits,
                          const char*) {
  map_[name] = flow_vector(value);
}

void WriteFields::point(const char* name, Eigen::Vector3d& value, const char*, Limits,
                        const char*) {
  map_[name] = flow_vector(value);
}

void WriteFields::range(const char* name, Range& value, const char*, Limits, const char*) {
  if (value.lo == value.hi) {
    map_[name] = format_number(value.lo);
    return;
  }
  YAML::Node node(YAML::NodeType::Sequence);
  node.push_back(format_number(value.lo));
  node.push_back(format_number(value.hi));
  node.SetStyle(YAML::EmitterStyle::Flow);
  map_[name] = node;
}

void WriteFields::vector_range(const char* name, Eigen::Vector3d& lo,
                               std::optional<Eigen::Vector3d>& hi, const char*, Limits,
                               const char*) {
  if (!hi) {
    map_[name] = flow_vector(lo);
    return;
  }
  YAML::Node node(YAML::NodeType::Map);
  node["min"] = flow_vector(lo);
  node["max"] = flow_vector(*hi);
  node.SetStyle(YAML::EmitterStyle::Flow);
  map_[name] = node;
}

void WriteFields::optional(const char* name, bool& given, const char* unset_word, const char*,
                           const DeclareFields& declare) {
  if (given) {
    declare(*this);
  } else if (unset_word != nullptr) {
    map_[name] = unset_word;
  }
}

void WriteFields::section(const char* name, const char*, const DeclareFields& fields) {
  YAML::Node node(YAML::NodeType::Map);
  WriteFields nested(node);
  fields(nested);
  map_[name] = node;
}

void WriteFields::list(const char* name, const char*, ListFields& items) {
  YAML::Node node(YAML::NodeType::Sequence);
  if (items.size() == 0) node.SetStyle(YAML::EmitterStyle::Flow);
  for (std::size_t i = 0; i < items.size(); ++i) {
    YAML::Node item(YAML::NodeType::Map);
    WriteFields nested(item);
    items.visit(nested, i);
    item.SetStyle(YAML::EmitterStyle::Flow);
    node.push_back(item);
  }
  map_[name] = node;
}

void WriteFields::alternatives(const char* name, std::size_t& index,
                               const std::vector<std::string>& names,
                               const std::function<void(FieldVisitor&, std::size_t)>& fields,
                               const char*) {
  map_[name] = names.at(index);
  fields(*this, index);
}

// ---- documenting ------------------------------------------------------------------------------

namespace {

// The range without its unit: the unit has a column of its own.
std::string range_of(Limits limits) {
  limits.unit = "";
  return limits_text(limits);
}

}  // namespace

void DocFields::add(const char* name, std::string default_text, std::string unit, std::string range,
                    const char* doc) {
  rows.push_back({section_, name, std::move(default_text), std::move(unit), std::move(range), doc});
}

void DocFields::number(const char* name, double& value, const char* unit, Limits limits,
                       const char* doc) {
  add(name, format_number(value), unit, range_of(limits), doc);
}

void DocFields::integer(const char* name, std::int64_t& value, const char* unit, Limits limits,
                        const char* doc) {
  add(name, std::to_string(value), unit, "integer " + range_of(limits), doc);
}

void DocFields::seed(const char* name, std::uint64_t& value, const char* doc) {
  add(name, std::to_string(value), "", "integer [0, 2^64 - 1]", doc);
}

void DocFields::boolean(const char* name, bool& value, const char* doc) {
  add(name, value ? "true" : "false", "", "true, false", doc);
}

void DocFields::text(const char* name, std::string&, const char* default_doc, const char* doc) {
  add(name, default_doc, "", "text", doc);
}

void DocFields::choice(const char* name, std::string& value,
                       const std::vector<std::string>& choices, const char* doc) {
  add(name, value, "", join(choices), doc);
}

void DocFields::vector3(const char* name, Eigen::Vector3d& value, const char* unit, Limits limits,
                        const char* doc) {
  add(name, vector_text(value), unit, range_of(limits) + " per axis", doc);
}

void DocFields::point(const char* name, Eigen::Vector3d& value, const char* unit, Limits limits,
                      const char* doc) {
  // Appended: GCC 12 warns falsely (-Wrestrict) on "[" + ...
  std::string shown = "[";
  shown += format_number(value.x()) + ", " + format_number(value.y()) + ", " +
           format_number(value.z()) + "]";
  add(name, shown, unit, "[x, y, z], each in " + range_of(limits), doc);
}

void DocFields::range(const char* name, Range& value, const char* unit, Limits limits,
                      const char* doc) {
  add(name, range_text(value), unit, "number or [min, max] within " + range_of(limits), doc);
}

void DocFields::vector_range(const char* name, Eigen::Vector3d& lo, std::optional<Eigen::Vector3d>&,
                             const char* unit, Limits limits, const char* doc) {
  add(name, vector_text(lo), unit,
      "number, [x, y, z] or {min, max} of them, each in " + range_of(limits), doc);
}

void DocFields::optional(const char*, bool&, const char* unset_word, const char* unset_doc,
                         const DeclareFields& declare) {
  const std::size_t field = rows.size();  // the field's own row: a list adds its items' after
  declare(*this);
  rows[field].default_text = unset_doc;
  if (unset_word != nullptr) rows[field].range += ", or " + std::string(unset_word);
}

void DocFields::section(const char* name, const char* doc, const DeclareFields& fields) {
  add(name, "", "", "map", doc);
  DocFields nested(field_path(section_, name));
  fields(nested);
  rows.insert(rows.end(), nested.rows.begin(), nested.rows.end());
}

void DocFields::list(const char* name, const char* doc, ListFields& items) {
  add(name, "[]", "", "list of maps", doc);
  items.resize(1);
  DocFields nested(field_path(section_, name));
  items.visit(nested, 0);
  items.resize(0);
  rows.insert(rows.end(), nested.rows.begin(), nested.rows.end());
}

void DocFields::alternatives(const char* name, std::size_t& index,
                             const std::vector<std::string>& names,
                             const std::function<void(FieldVisitor&, std::size_t)>& fields,
                             const char* doc) {
  add(name, names.at(index), "", join(names), doc);
  for (std::size_t k = 0; k < names.size(); ++k) {
    DocFields nested(section_ + " with " + name + ": " + names[k]);
    fields(nested, k);
    rows.insert(rows.end(), nested.rows.begin(), nested.rows.end());
  }
  DocFields scratch;
  fields(scratch, index);  // back to the default alternative
}

}  // namespace quadplan
