// Declaring a configuration field once. A parameter struct lists its fields in one function (the
// pattern of Drake's Serialize(Archive*)), each with its name, unit, range and one-line doc; the
// member's initial value is the default. From that one list: ReadFields reads a section (range
// checked, unknown keys refused), WriteFields writes every field with its value (the resolved
// record), DocFields lists them for the reference tables.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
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

class FieldVisitor;

// The items of a list field, each a struct with declared fields.
class ListFields {
 public:
  virtual ~ListFields() = default;
  virtual std::size_t size() const = 0;
  virtual void resize(std::size_t size) = 0;
  virtual void visit(FieldVisitor& v, std::size_t index) = 0;
};

using DeclareFields = std::function<void(FieldVisitor&)>;

class FieldVisitor {
 public:
  virtual ~FieldVisitor() = default;
  virtual void number(const char* name, double& value, const char* unit, Limits limits,
                      const char* doc) = 0;
  virtual void integer(const char* name, std::int64_t& value, const char* unit, Limits limits,
                       const char* doc) = 0;
  // 0 to 2^64 - 1, written in full.
  virtual void seed(const char* name, std::uint64_t& value, const char* doc) = 0;
  virtual void boolean(const char* name, bool& value, const char* doc) = 0;
  // `default_doc` is what the docs show as the default.
  virtual void text(const char* name, std::string& value, const char* default_doc,
                    const char* doc) = 0;
  virtual void choice(const char* name, std::string& value, const std::vector<std::string>& choices,
                      const char* doc) = 0;
  // [x, y, z] each within `limits`; a single number means the same on every axis.
  virtual void vector3(const char* name, Eigen::Vector3d& value, const char* unit, Limits limits,
                       const char* doc) = 0;
  // [x, y, z] each within `limits`, all three given (a position).
  virtual void point(const char* name, Eigen::Vector3d& value, const char* unit, Limits limits,
                     const char* doc) = 0;
  // A number (a fixed value) or [min, max], both ends within `limits`.
  virtual void range(const char* name, Range& value, const char* unit, Limits limits,
                     const char* doc) = 0;
  // A vector3, or {min: vector3, max: vector3} with min <= max on every axis (`hi` set).
  virtual void vector_range(const char* name, Eigen::Vector3d& lo,
                            std::optional<Eigen::Vector3d>& hi, const char* unit, Limits limits,
                            const char* doc) = 0;
  // A field that may be left out: `given` says whether it is; `declare` declares it (one field
  // named `name`). `unset_word`, when not null, is what the file says for "left out" (random);
  // `unset_doc` is what the docs show as its default.
  virtual void optional(const char* name, bool& given, const char* unset_word,
                        const char* unset_doc, const DeclareFields& declare) = 0;
  // A map of fields under `name`.
  virtual void section(const char* name, const char* doc, const DeclareFields& fields) = 0;
  // A list of maps under `name`.
  virtual void list(const char* name, const char* doc, ListFields& items) = 0;
  // One of `names` (`index` into them), whose own fields (declared by `fields` for an index)
  // sit beside it in the same map.
  virtual void alternatives(const char* name, std::size_t& index,
                            const std::vector<std::string>& names,
                            const std::function<void(FieldVisitor&, std::size_t)>& fields,
                            const char* doc) = 0;
  // The section being read, for checks among its fields; null when not reading.
  virtual const ConfigNode* reading() const { return nullptr; }

  // The same with the unit of `limits`.
  void number(const char* name, double& value, Limits limits, const char* doc) {
    number(name, value, limits.unit, limits, doc);
  }
  void point(const char* name, Eigen::Vector3d& value, Limits limits, const char* doc) {
    point(name, value, limits.unit, limits, doc);
  }
  void integer(const char* name, int& value, const char* unit, Limits limits, const char* doc);
  void integer(const char* name, int& value, Limits limits, const char* doc) {
    integer(name, value, limits.unit, limits, doc);
  }
  // A choice stored as an enum: `names` pairs each name with its value.
  template <class Enum>
  void choice(const char* name, Enum& value, const std::vector<std::pair<std::string, Enum>>& names,
              const char* doc);
  // An optional value: `declare(visitor, value)` declares it.
  template <class T, class Declare>
  void optional_field(const char* name, std::optional<T>& value, const char* unset_word,
                      const char* unset_doc, Declare declare);
  // A list of structs, each declared by visit_fields(FieldVisitor&, T&).
  template <class T>
  void list_of(const char* name, const char* doc, std::vector<T>& items);
  // A variant whose alternatives are named by `names` (in order), each declared by
  // visit_fields(FieldVisitor&, Alternative&).
  template <class... T>
  void variant_of(const char* name, std::variant<T...>& value,
                  const std::vector<std::string>& names, const char* doc);
};

// Reads the declared fields of `section` over the values already in the struct (its defaults).
// Messages: "FILE:LINE: key.path: must be in [1, 8], got 9". finish() is the caller's for the
// outermost section; nested sections and list items are finished here. `locations`, when given,
// gets "FILE:LINE" of every declared field (its parent's where the file leaves it out).
class ReadFields final : public FieldVisitor {
 public:
  explicit ReadFields(const ConfigNode& section,
                      std::map<std::string, std::string>* locations = nullptr);
  void number(const char* name, double& value, const char* unit, Limits limits,
              const char* doc) override;
  void integer(const char* name, std::int64_t& value, const char* unit, Limits limits,
               const char* doc) override;
  void seed(const char* name, std::uint64_t& value, const char* doc) override;
  void boolean(const char* name, bool& value, const char* doc) override;
  void text(const char* name, std::string& value, const char*, const char* doc) override;
  void choice(const char* name, std::string& value, const std::vector<std::string>& choices,
              const char* doc) override;
  void vector3(const char* name, Eigen::Vector3d& value, const char* unit, Limits limits,
               const char* doc) override;
  void point(const char* name, Eigen::Vector3d& value, const char* unit, Limits limits,
             const char* doc) override;
  void range(const char* name, Range& value, const char* unit, Limits limits,
             const char* doc) override;
  void vector_range(const char* name, Eigen::Vector3d& lo, std::optional<Eigen::Vector3d>& hi,
                    const char* unit, Limits limits, const char* doc) override;
  void optional(const char* name, bool& given, const char* unset_word, const char*,
                const DeclareFields& declare) override;
  void section(const char* name, const char* doc, const DeclareFields& fields) override;
  void list(const char* name, const char* doc, ListFields& items) override;
  void alternatives(const char* name, std::size_t& index, const std::vector<std::string>& names,
                    const std::function<void(FieldVisitor&, std::size_t)>& fields,
                    const char* doc) override;
  const ConfigNode* reading() const override { return &section_; }
  using FieldVisitor::choice;
  using FieldVisitor::integer;
  using FieldVisitor::number;
  using FieldVisitor::point;

 private:
  std::optional<ConfigNode> field(const char* name);
  void read_nested(const ConfigNode& node, const DeclareFields& fields, const std::string& what);

  ConfigNode section_;
  std::map<std::string, std::string>* locations_;
  std::string finish_hint_;  // names the alternative chosen, for unknown keys
};

// Every declared field with its value, into a YAML map.
class WriteFields final : public FieldVisitor {
 public:
  explicit WriteFields(YAML::Node& map) : map_(map) {}
  void number(const char* name, double& value, const char*, Limits, const char*) override;
  void integer(const char* name, std::int64_t& value, const char*, Limits, const char*) override;
  void seed(const char* name, std::uint64_t& value, const char*) override;
  void boolean(const char* name, bool& value, const char*) override;
  void text(const char* name, std::string& value, const char*, const char*) override;
  void choice(const char* name, std::string& value, const std::vector<std::string>&,
              const char*) override;
  void vector3(const char* name, Eigen::Vector3d& value, const char*, Limits, const char*) override;
  void point(const char* name, Eigen::Vector3d& value, const char*, Limits, const char*) override;
  void range(const char* name, Range& value, const char*, Limits, const char*) override;
  void vector_range(const char* name, Eigen::Vector3d& lo, std::optional<Eigen::Vector3d>& hi,
                    const char*, Limits, const char*) override;
  void optional(const char* name, bool& given, const char* unset_word, const char*,
                const DeclareFields& declare) override;
  void section(const char* name, const char*, const DeclareFields& fields) override;
  void list(const char* name, const char*, ListFields& items) override;
  void alternatives(const char* name, std::size_t& index, const std::vector<std::string>& names,
                    const std::function<void(FieldVisitor&, std::size_t)>& fields,
                    const char*) override;
  using FieldVisitor::choice;
  using FieldVisitor::integer;
  using FieldVisitor::number;
  using FieldVisitor::point;

 private:
  YAML::Node& map_;
};

// One row of a reference table.
struct FieldDoc {
  std::string section;  // "world.obstacles"; empty for a planner's parameters
  std::string name;
  std::string default_text;
  std::string unit;
  std::string range;  // "[1, 8]", "spheres, map", "true, false"
  std::string doc;
};

class DocFields final : public FieldVisitor {
 public:
  explicit DocFields(std::string section = "") : section_(std::move(section)) {}
  void number(const char* name, double& value, const char* unit, Limits limits,
              const char* doc) override;
  void integer(const char* name, std::int64_t& value, const char* unit, Limits limits,
               const char* doc) override;
  void seed(const char* name, std::uint64_t& value, const char* doc) override;
  void boolean(const char* name, bool& value, const char* doc) override;
  void text(const char* name, std::string& value, const char* default_doc,
            const char* doc) override;
  void choice(const char* name, std::string& value, const std::vector<std::string>& choices,
              const char* doc) override;
  void vector3(const char* name, Eigen::Vector3d& value, const char* unit, Limits limits,
               const char* doc) override;
  void point(const char* name, Eigen::Vector3d& value, const char* unit, Limits limits,
             const char* doc) override;
  void range(const char* name, Range& value, const char* unit, Limits limits,
             const char* doc) override;
  void vector_range(const char* name, Eigen::Vector3d& lo, std::optional<Eigen::Vector3d>& hi,
                    const char* unit, Limits limits, const char* doc) override;
  void optional(const char* name, bool& given, const char* unset_word, const char* unset_doc,
                const DeclareFields& declare) override;
  void section(const char* name, const char* doc, const DeclareFields& fields) override;
  void list(const char* name, const char* doc, ListFields& items) override;
  void alternatives(const char* name, std::size_t& index, const std::vector<std::string>& names,
                    const std::function<void(FieldVisitor&, std::size_t)>& fields,
                    const char* doc) override;
  using FieldVisitor::choice;
  using FieldVisitor::integer;
  using FieldVisitor::number;
  using FieldVisitor::point;

  std::vector<FieldDoc> rows;

 private:
  void add(const char* name, std::string default_text, std::string unit, std::string range,
           const char* doc);
  std::string section_;
};

// ---- templates --------------------------------------------------------------------------------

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

template <class T, class Declare>
void FieldVisitor::optional_field(const char* name, std::optional<T>& value, const char* unset_word,
                                  const char* unset_doc, Declare declare) {
  bool given = value.has_value();
  T held;  // Eigen leaves a default-made vector unset: zero it, for the docs' visit
  if constexpr (std::is_arithmetic_v<T>) {
    held = value.value_or(T{});
  } else {
    held = value.value_or(T::Zero());
  }
  optional(name, given, unset_word, unset_doc, [&](FieldVisitor& v) { declare(v, held); });
  if (given) {
    value = held;
  } else {
    value.reset();
  }
}

template <class T>
void FieldVisitor::list_of(const char* name, const char* doc, std::vector<T>& items) {
  class Items final : public ListFields {
   public:
    explicit Items(std::vector<T>& items) : items_(items) {}
    std::size_t size() const override { return items_.size(); }
    void resize(std::size_t size) override { items_.resize(size); }
    void visit(FieldVisitor& v, std::size_t index) override { visit_fields(v, items_[index]); }

   private:
    std::vector<T>& items_;
  };
  Items access(items);
  list(name, doc, access);
}

template <class... T>
void FieldVisitor::variant_of(const char* name, std::variant<T...>& value,
                              const std::vector<std::string>& names, const char* doc) {
  std::size_t index = value.index();
  alternatives(
      name, index, names,
      [&](FieldVisitor& v, std::size_t chosen) {
        if (value.index() != chosen) {
          [&]<std::size_t... I>(std::index_sequence<I...>) {
            ((chosen == I ? (void)value.template emplace<I>() : void()), ...);
          }
          (std::index_sequence_for<T...>{});
        }
        std::visit([&](auto& alternative) { visit_fields(v, alternative); }, value);
      },
      doc);
}

// The three uses of a parameter struct with `void visit(FieldVisitor&)` (a planner's, a stress
// method's): read from a section over its defaults, and, where fields depend on each other,
// checked by its `void check(const ConfigNode& section) const`; written with every value (the
// resolved record); listed for the reference tables. The caller finishes the section.
template <class Params>
Params read_params(const ConfigNode& section) {
  Params params;
  ReadFields reader(section);
  params.visit(reader);
  if constexpr (requires { params.check(section); }) params.check(section);
  return params;
}

template <class Params>
YAML::Node written_params(Params params) {
  YAML::Node map(YAML::NodeType::Map);
  WriteFields writer(map);
  params.visit(writer);
  return map;
}

template <class Params>
std::vector<FieldDoc> documented_params() {
  Params params;
  DocFields docs;
  params.visit(docs);
  return docs.rows;
}

}  // namespace quadplan
