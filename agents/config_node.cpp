#include "agents/config_node.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <utility>
#include <vector>

namespace quadplan {

struct ConfigNode::Shared {
  std::string file;
  std::map<std::string, std::string> overrides;  // key path -> "--set key.path=value"
  // Keys asked for, per map path, in the order they were first asked (the "known" keys).
  std::map<std::string, std::vector<std::string>> asked;
};

const std::string& ConfigNode::file() const {
  return shared_->file;
}

namespace {

std::string join_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

// `path` equals `prefix` or lies below it.
bool at_or_under(const std::string& path, const std::string& prefix) {
  return path == prefix ||
         (path.size() > prefix.size() && path.compare(0, prefix.size(), prefix) == 0 &&
          path[prefix.size()] == '.');
}

std::string one_line(std::string text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else {
      out += c;
    }
  }
  return out;
}

// Written without quotes or a tag ("?"; "" for a scalar made in code): only such a scalar is a
// number, an integer or a boolean. `!!str 5` is a string, as YAML means it.
bool plain_scalar(const YAML::Node& node) {
  return node.IsScalar() && (node.Tag() == "?" || node.Tag().empty());
}

// A tag as written: "tag:yaml.org,2002:str" is "!!str".
std::string tag_text(const std::string& tag) {
  const std::string core = "tag:yaml.org,2002:";
  return tag.rfind(core, 0) == 0 ? "!!" + tag.substr(core.size()) : tag;
}

// Parses a whole plain scalar as a double. Returns false when it is not a number at all;
// non-finite values (.nan, .inf, ...) parse and are left to the caller.
bool parse_double(const std::string& text, double& value) {
  static const std::vector<std::pair<std::string, double>> kSpecial = {
      {".nan", std::numeric_limits<double>::quiet_NaN()},
      {".NaN", std::numeric_limits<double>::quiet_NaN()},
      {".NAN", std::numeric_limits<double>::quiet_NaN()},
      {".inf", std::numeric_limits<double>::infinity()},
      {".Inf", std::numeric_limits<double>::infinity()},
      {".INF", std::numeric_limits<double>::infinity()},
      {"+.inf", std::numeric_limits<double>::infinity()},
      {"+.Inf", std::numeric_limits<double>::infinity()},
      {"+.INF", std::numeric_limits<double>::infinity()},
      {"-.inf", -std::numeric_limits<double>::infinity()},
      {"-.Inf", -std::numeric_limits<double>::infinity()},
      {"-.INF", -std::numeric_limits<double>::infinity()},
  };
  for (const auto& [name, special] : kSpecial) {
    if (text == name) {
      value = special;
      return true;
    }
  }
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') {
    ++begin;
    if (begin != end && (*begin == '+' || *begin == '-')) return false;
  }
  if (begin == end) return false;
  auto result = std::from_chars(begin, end, value);
  if (result.ec == std::errc::result_out_of_range && result.ptr == end) {
    // Overflow (1e999) or underflow (1e-999): strtod gives +-inf or the nearest tiny value.
    value = std::strtod(std::string(begin, end).c_str(), nullptr);
    return true;
  }
  return result.ec == std::errc() && result.ptr == end;
}

enum class IntParse { kOk, kNotInteger, kOutOfRange };

IntParse parse_int(const std::string& text, long long& value) {
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') {
    ++begin;
    if (begin != end && (*begin == '+' || *begin == '-')) return IntParse::kNotInteger;
  }
  if (begin == end) return IntParse::kNotInteger;
  auto result = std::from_chars(begin, end, value);
  if (result.ptr != end) return IntParse::kNotInteger;
  if (result.ec == std::errc::result_out_of_range) return IntParse::kOutOfRange;
  if (result.ec != std::errc()) return IntParse::kNotInteger;
  return IntParse::kOk;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

ConfigNode::ConfigNode(YAML::Node node, std::shared_ptr<Shared> shared, std::string path)
    : node_(std::move(node)), shared_(std::move(shared)), path_(std::move(path)) {}

ConfigNode ConfigNode::root(YAML::Node node, std::string file,
                            std::map<std::string, std::string> overrides) {
  auto shared = std::make_shared<Shared>();
  shared->file = std::move(file);
  shared->overrides = std::move(overrides);
  ConfigNode result(node, shared, "");
  if (node.IsDefined() && !node.Mark().is_null()) result.line_ = node.Mark().line + 1;
  result.parent_line_ = result.line_ > 0 ? result.line_ : 1;
  return result;
}

ConfigNode ConfigNode::make_child(YAML::Node node, const YAML::Mark& key_mark,
                                  std::string path) const {
  ConfigNode child(std::move(node), shared_, std::move(path));
  if (!key_mark.is_null()) {
    child.line_ = key_mark.line + 1;
  } else if (child.node_.IsDefined() && !child.node_.Mark().is_null()) {
    child.line_ = child.node_.Mark().line + 1;
  }
  child.parent_line_ = line_ > 0 ? line_ : parent_line_;
  return child;
}

bool ConfigNode::from_command_line() const {
  for (const auto& [key, text] : shared_->overrides) {
    if (at_or_under(path_, key)) return true;
  }
  return false;
}

std::string ConfigNode::location() const {
  const auto& overrides = shared_->overrides;
  // The value itself, or a map or list it belongs to, came from the command line (the most
  // specific such override when several apply).
  const std::string* covering = nullptr;
  std::size_t covering_length = 0;
  for (const auto& [key, text] : overrides) {
    if (at_or_under(path_, key) && (covering == nullptr || key.size() > covering_length)) {
      covering = &text;
      covering_length = key.size();
    }
  }
  if (covering != nullptr) return *covering;
  // Part of it came from the command line: the likelier culprit than the file.
  if (!path_.empty()) {
    for (const auto& [key, text] : overrides) {
      if (at_or_under(key, path_)) return text;
    }
  }
  return shared_->file + ":" + std::to_string(line_ > 0 ? line_ : parent_line_);
}

std::string ConfigNode::describe() const {
  if (!node_.IsDefined() || node_.IsNull()) return "an empty value";
  if (node_.IsSequence()) {
    const std::size_t n = node_.size();
    return "a list of " + std::to_string(n) + (n == 1 ? " item" : " items");
  }
  if (node_.IsMap()) return "a map";
  std::string text = node_.Scalar();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  text = "'" + one_line(text) + "'";
  if (node_.Tag() == "!") {
    text += " (quoted, so a string)";
  } else if (!plain_scalar(node_)) {
    text += " (tagged " + one_line(tag_text(node_.Tag())) + ", so not a plain value)";
  }
  return text;
}

void ConfigNode::fail(const std::string& message) const {
  std::string text = location() + ": ";
  if (!path_.empty()) text += path_ + ": ";
  throw InputError(one_line(text + message));
}

bool ConfigNode::is_plain_scalar() const {
  return plain_scalar(node_);
}

bool ConfigNode::has(const std::string& key) const {
  if (!node_.IsMap()) return false;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == key) return true;
  }
  return false;
}

std::optional<ConfigNode> ConfigNode::optional_child(const std::string& key) const {
  if (!node_.IsMap()) fail("expected a map, got " + describe());
  auto& asked = shared_->asked[path_];
  if (std::find(asked.begin(), asked.end(), key) == asked.end()) asked.push_back(key);
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == key) {
      return make_child(it->second, it->first.Mark(), join_path(path_, key));
    }
  }
  return std::nullopt;
}

ConfigNode ConfigNode::child(const std::string& key) const {
  if (auto found = optional_child(key)) return *found;
  throw InputError(
      one_line(location() + ": " + join_path(path_, key) + ": required key is missing"));
}

ConfigNode ConfigNode::element(std::size_t index) const {
  if (!node_.IsSequence()) fail("expected a list, got " + describe());
  if (index >= node_.size()) {
    fail("has no item " + std::to_string(index) + " (it has " + std::to_string(node_.size()) + ")");
  }
  return make_child(node_[index], YAML::Mark::null_mark(), join_path(path_, std::to_string(index)));
}

double ConfigNode::as_number() const {
  double value = 0.0;
  if (!plain_scalar(node_) || !parse_double(node_.Scalar(), value)) {
    fail("expected a number, got " + describe());
  }
  if (!std::isfinite(value)) fail("must be finite, got " + describe());
  return value;
}

int ConfigNode::as_int() const {
  long long value = 0;
  const IntParse parsed =
      plain_scalar(node_) ? parse_int(node_.Scalar(), value) : IntParse::kNotInteger;
  if (parsed == IntParse::kNotInteger) fail("expected an integer, got " + describe());
  if (parsed == IntParse::kOutOfRange || value < std::numeric_limits<int>::min() ||
      value > std::numeric_limits<int>::max()) {
    fail("integer out of range, got " + describe());
  }
  return static_cast<int>(value);
}

bool ConfigNode::as_bool() const {
  bool value = false;
  if (!plain_scalar(node_) || !YAML::convert<bool>::decode(node_, value)) {
    fail("expected true or false, got " + describe());
  }
  return value;
}

std::string ConfigNode::as_string() const {
  if (!node_.IsScalar()) fail("expected a string, got " + describe());
  return node_.Scalar();
}

Eigen::Vector3d ConfigNode::as_vector3() const {
  if (!node_.IsSequence() || node_.size() != 3) fail("expected [x, y, z], got " + describe());
  return {element(0).as_number(), element(1).as_number(), element(2).as_number()};
}

Range ConfigNode::as_range() const {
  if (node_.IsScalar()) {
    const double value = as_number();
    return {value, value};
  }
  if (!node_.IsSequence() || node_.size() != 2) {
    fail("expected a number or [min, max], got " + describe());
  }
  const Range range{element(0).as_number(), element(1).as_number()};
  if (range.lo > range.hi) {
    fail("min must be <= max, got [" + format_number(range.lo) + ", " + format_number(range.hi) +
         "]");
  }
  return range;
}

double ConfigNode::positive(const std::string& key, double fallback) const {
  const auto found = optional_child(key);
  if (!found) return fallback;
  const double value = found->as_number();
  if (!(value > 0.0)) found->fail("must be > 0, got " + found->yaml().Scalar());
  return value;
}

double ConfigNode::non_negative(const std::string& key, double fallback) const {
  const auto found = optional_child(key);
  if (!found) return fallback;
  const double value = found->as_number();
  if (!(value >= 0.0)) found->fail("must be >= 0, got " + found->yaml().Scalar());
  return value;
}

int ConfigNode::positive_int(const std::string& key, int fallback) const {
  const auto found = optional_child(key);
  if (!found) return fallback;
  const int value = found->as_int();
  if (value <= 0) found->fail("must be > 0, got " + std::to_string(value));
  return value;
}

int ConfigNode::non_negative_int(const std::string& key, int fallback) const {
  const auto found = optional_child(key);
  if (!found) return fallback;
  const int value = found->as_int();
  if (value < 0) found->fail("must be >= 0, got " + std::to_string(value));
  return value;
}

void ConfigNode::check_limits(double value, const Limits& limits,
                              const std::string& written) const {
  if (within(value, limits)) return;
  if (limits.lo > 0.0 || (limits.lo == 0.0 && limits.lo_open)) {
    if (!(value > 0.0)) fail("must be > 0, got " + written);
  } else if (limits.lo == 0.0 && !(value >= 0.0)) {
    fail("must be >= 0, got " + written);
  }
  fail("must be in " + limits_text(limits) + ", got " + written);
}

bool ConfigNode::boolean(const std::string& key, bool fallback) const {
  const auto found = optional_child(key);
  return found ? found->as_bool() : fallback;
}

std::string ConfigNode::string(const std::string& key, const std::string& fallback) const {
  const auto found = optional_child(key);
  return found ? found->as_string() : fallback;
}

std::string ConfigNode::choice(const std::string& key, const std::string& fallback,
                               const std::set<std::string>& choices) const {
  const auto found = optional_child(key);
  if (!found) return fallback;
  const std::string value = found->as_string();
  if (choices.count(value) == 0) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
    found->fail("must be one of " + list + "; got " + found->describe());
  }
  return value;
}

void ConfigNode::finish(const std::string& context) const {
  if (!node_.IsMap()) return;
  const auto asked_it = shared_->asked.find(path_);
  static const std::vector<std::string> kNone;
  const std::vector<std::string>& known =
      asked_it == shared_->asked.end() ? kNone : asked_it->second;
  std::map<std::string, int> seen;  // key -> its first line
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    // Copies: the iterator hands out a temporary pair.
    const YAML::Node key_node = it->first;
    const YAML::Node value = it->second;
    if (!key_node.IsScalar()) {
      make_child(value, key_node.Mark(), path_)
          .fail("a key is " + make_child(key_node, key_node.Mark(), path_).describe() +
                "; keys must be names");
    }
    const std::string key = key_node.Scalar();
    const ConfigNode entry = make_child(value, key_node.Mark(), join_path(path_, key));
    if (auto first = seen.find(key); first != seen.end()) {
      entry.fail("duplicate key (first given on line " + std::to_string(first->second) + ")");
    }
    seen.emplace(key, entry.line_ > 0 ? entry.line_ : entry.parent_line_);
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    std::string message = "unknown key";
    std::string suggestion;
    std::size_t best = 3;  // suggest only near misses
    for (const auto& candidate : known) {
      const std::size_t distance = edit_distance(key, candidate);
      if (distance < best && distance < std::max(key.size(), candidate.size())) {
        best = distance;
        suggestion = candidate;
      }
    }
    if (!suggestion.empty()) message += ", did you mean '" + suggestion + "'?";
    if (!known.empty()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      message += " (known" + (context.empty() ? "" : " for " + context) + ": " + list + ")";
    }
    entry.fail(message);
  }
}

std::string seed_problem(const std::string& written, std::uint64_t& value) {
  const std::string expected = "expected a non-negative integer, got '" + written + "'";
  std::string text = written;
  if (!text.empty() && text[0] == '+') {
    text.erase(0, 1);
    if (text.empty() || text[0] == '-' || text[0] == '+') return expected;
  }
  const char* end = text.data() + text.size();
  const auto parsed = std::from_chars(text.data(), end, value);
  if (!text.empty() && parsed.ptr == end && parsed.ec == std::errc()) return "";
  if (!text.empty() && parsed.ptr == end && parsed.ec == std::errc::result_out_of_range) {
    return "must be at most " + std::to_string(std::numeric_limits<std::uint64_t>::max()) +
           ", got " + written;
  }
  long long negative = 0;
  if (!text.empty() && text[0] == '-' && std::from_chars(text.data(), end, negative).ptr == end) {
    return "must be >= 0, got " + written;
  }
  return expected;
}

ConfigNode key_value_section(const std::vector<std::string>& texts, const std::string& option) {
  YAML::Node map(YAML::NodeType::Map);
  std::map<std::string, std::string> where;
  for (const std::string& text : texts) {
    const std::size_t eq = text.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InputError(option + " " + printable(text) + ": expected key=value");
    }
    const std::string key = text.substr(0, eq);
    try {
      map[key] = YAML::Load(text.substr(eq + 1));
    } catch (const YAML::Exception&) {
      throw InputError(option + " " + printable(text) + ": the value is not valid YAML");
    }
    where[key] = option + " " + text;
  }
  return ConfigNode::root(map, option, where);
}

}  // namespace quadplan
