// Reading user configuration (scenario files and --set overrides) with errors that name the
// place: every bad value throws InputError("FILE:LINE: key.path: what is wrong").
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "agents/message_text.hpp"
#include "world/world_config.hpp"

namespace quadplan {

// Bad user input: a scenario file, a command-line value, a model file. Exit status 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One YAML node together with where it came from. Reading a key marks it as used; finish()
// rejects the keys of a map that nobody read, so a typo never passes silently.
class ConfigNode {
 public:
  // `file` names the document in messages; `overrides` maps a key path to the --set text
  // that replaced it, so errors about it point at the command line instead of a file line.
  static ConfigNode root(YAML::Node node, std::string file,
                         std::map<std::string, std::string> overrides = {});

  const std::string& path() const { return path_; }
  // The document this node was read from (the scenario file), for paths relative to it.
  const std::string& file() const;
  // Whether the value (or a map or list holding it) came from --set, not from the file.
  bool from_command_line() const;
  const YAML::Node& yaml() const { return node_; }
  bool has(const std::string& key) const;
  bool is_map() const { return node_.IsMap(); }
  bool is_sequence() const { return node_.IsSequence(); }
  bool is_scalar() const { return node_.IsScalar(); }
  // A scalar written without quotes or a tag: the only kind read as a number or a boolean.
  bool is_plain_scalar() const;
  std::size_t size() const { return node_.size(); }

  ConfigNode child(const std::string& key) const;  // required key
  std::optional<ConfigNode> optional_child(const std::string& key) const;
  ConfigNode element(std::size_t index) const;  // of a sequence

  // Scalars of this node.
  double as_number() const;  // finite
  int as_int() const;
  bool as_bool() const;
  std::string as_string() const;
  Eigen::Vector3d as_vector3() const;  // [x, y, z], finite
  Range as_range() const;              // a number or [min, max] with min <= max

  // Keyed getters with defaults (the training options; declared fields use ReadFields).
  double positive(const std::string& key, double fallback) const;      // > 0
  double non_negative(const std::string& key, double fallback) const;  // >= 0
  int positive_int(const std::string& key, int fallback) const;        // > 0
  int non_negative_int(const std::string& key, int fallback) const;    // >= 0
  // Fails at this node for a value read from it (or from its items, as for [min, max]) outside
  // `limits`, quoting `written` as what was given: "must be in [1, 10000] Hz, got 1e9", or the
  // shorter "must be > 0, got -5" (">= 0") for a value not even of the right sign.
  void check_limits(double value, const Limits& limits, const std::string& written) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  // One of `choices`, or a message listing them.
  std::string choice(const std::string& key, const std::string& fallback,
                     const std::set<std::string>& choices) const;

  // Throws InputError for any key of this map that was not read; `context` ("motion: orbit")
  // says whose keys were known.
  void finish(const std::string& context = "") const;
  [[noreturn]] void fail(const std::string& message) const;
  // "FILE:LINE" (or "--set a.b=c") of this node, for messages built elsewhere.
  std::string location() const;
  // What the node holds, for messages: "'fast'", "a list of 2 items", "a map", "an empty value".
  std::string describe() const;

 private:
  struct Shared;
  ConfigNode(YAML::Node node, std::shared_ptr<Shared> shared, std::string path);

  // A child of this node at `path`; `key_mark` is where its key is (null for list items).
  ConfigNode make_child(YAML::Node node, const YAML::Mark& key_mark, std::string path) const;

  YAML::Node node_;
  std::shared_ptr<Shared> shared_;
  std::string path_;
  int line_ = 0;         // 1-based line of the key (or of the node); 0 when it has none
  int parent_line_ = 1;  // the nearest enclosing line, for nodes that --set created
};

// "key=value" texts given with `option` (--param) as one map section, each value read as YAML;
// messages about a value name its `option key=value`. Throws InputError for a text without `=`
// or a value that is not YAML.
ConfigNode key_value_section(const std::vector<std::string>& texts, const std::string& option);

// What is wrong with `text` as a seed (digits, 0 to 2^64 - 1, as the `seed` fields and --seed
// read it): empty when nothing, `value` then set. "must be >= 0, got -1".
std::string seed_problem(const std::string& text, std::uint64_t& value);

}  // namespace quadplan
