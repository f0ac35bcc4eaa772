// Declaring a configuration field once. A parameter struct lists its fields in one function,
// `void visit(FieldVisitor& v)` (the pattern of Drake's Serialize(Archive*)), each with its name,
// unit, range and one-line doc; the member's initial value is the default. From that one list:
// ReadFields reads a section (range checked, unknown keys refused), WriteFields writes every
// field with its value (the resolved record), DocFields lists them for the reference tables.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "agents/config_node.hpp"

namespace quadplan {

// Limits (agents/config_node.hpp) without a unit: fields give theirs apart, for the docs.
inline Limits closed(double lo, double hi) {  // [lo, hi]
  return {lo, hi, "", false, false};
}
inline Limits above(double lo, double hi) {  // (lo, hi]
  return {lo, hi, "", true, false};
}
inline Limits open(double lo, double hi) {  // (lo, hi)
  return {lo, hi, "", true, true};
}

class FieldVisitor {
 public:
  virtual ~FieldVisitor() = default;
  virtual void number(const char* name, double& value, const char* unit, Limits limits,
                      const char* doc) = 0;
  virtual void integer(const char* name, std::int64_t& value, const char* unit, Limits limits,
                       const char* doc) = 0;
  virtual void boolean(const char* name, bool& value, const char* doc) = 0;
  virtual void choice(const char* name, std::string& value, const std::vector<std::string>& choices,
                      const char* doc) = 0;
  // [x, y, z] each within `limits`; a single number means the same on every axis.
  virtual void vector3(const char* name, Eigen::Vector3d& value, const char* unit, Limits limits,
                       const char* doc) = 0;

  void integer(const char* name, int& value, const char* unit, Limits limits, const char* doc);
  // A choice stored as an enum: `names` pairs each name with its value.
  template <class Enum>
  void choice(const char* name, Enum& value, const std::vector<std::pair<std::string, Enum>>& names,
              const char* doc);
};

// Reads the declared fields of `section` over the values already in the struct (its defaults).
// Messages: "FILE:LINE: key.path: must be in [1, 8], got 9". finish() is the caller's.
class ReadFields final : public FieldVisitor {
 public:
  explicit ReadFields(const ConfigNode& section) : section_(section) {}
  void number(const char* name, double& value, const char* unit, Limits limits,
              const char* doc) override;
  void integer(const char* name, std::int64_t& value, const char* unit, Limits limits,
               const char* doc) override;
  void boolean(const char* name, bool& value, const char* doc) override;
  void choice(const char* name, std::string& value, const std::vector<std::string>& choices,
              const char* doc) override;
  void vector3(const char* name, Eigen::Vector3d& value, const char* unit, Limits limits,
               const char* doc) override;
  using FieldVisitor::choice;
  using FieldVisitor::integer;

 private:
  ConfigNode section_;
};

// Every declared field with its value, into a YAML map.
class WriteFields final : public FieldVisitor {
 public:
  explicit WriteFields(YAML::Node& map) : map_(map) {}
  void number(const char* name, double& value, const char*, Limits, const char*) override;
  void integer(const char* name, std::int64_t& value, const char*, Limits, const char*) override;
  void boolean(const char* name, bool& value, const char*) override;
  void choice(const char* name, std::string& value, const std::vector<std::string>&,
              const char*) override;
  void vector3(const char* name, Eigen::Vector3d& value, const char*, Limits, const char*) override;
  using FieldVisitor::choice;
  using FieldVisitor::integer;

 private:
  YAML::Node& map_;
};

// One row of a reference table.
struct FieldDoc {
  std::string name;
  std::string default_text;
  std::string unit;
  std::string range;  // "[1, 8]", "spheres, map", "true, false"
  std::string doc;
};

class DocFields final : public FieldVisitor {
 public:
  void number(const char* name, double& value, const char* unit, Limits limits,
              const char* doc) override;
  void integer(const char* name, std::int64_t& value, const char* unit, Limits limits,
               const char* doc) override;
  void boolean(const char* name, bool& value, const char* doc) override;
  void choice(const char* name, std::string& value, const std::vector<std::string>& choices,
              const char* doc) override;
  void vector3(const char* name, Eigen::Vector3d& value, const char* unit, Limits limits,
               const char* doc) override;
  using FieldVisitor::choice;
  using FieldVisitor::integer;

  std::vector<FieldDoc> rows;
};

template <class Enum>
void FieldVisitor::choice(const char* name, Enum& value,
                          const std::vector<std::pair<std::string, Enum>>& names, const char* doc) {
  std::vector<std::string> choices;
  std::string text;
  for (const auto& [n, v] : names) {
    choices.push_back(n);
    if (v == value) text = n;
  }
  choice(name, text, choices, doc);
  for (const auto& [n, v] : names) {
    if (n == text) value = v;
  }
}

}  // namespace quadplan
