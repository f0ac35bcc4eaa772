#include "agents/scenario_text.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "agents/config_node.hpp"
#include "agents/scenario_limits.hpp"

namespace quadplan {

std::string trim(const std::string& text) {
  const auto begin = text.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  const auto end = text.find_last_not_of(" \t");
  return text.substr(begin, end - begin + 1);
}

namespace {

// The 1-based line and column of byte `offset` of `text`.
std::pair<int, int> line_and_column(const std::string& text, std::size_t offset) {
  int line = 1;
  std::size_t line_begin = 0;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      line_begin = i + 1;
    }
  }
  return {line, static_cast<int>(offset - line_begin) + 1};
}

// Why `text` is not a scenario's text (not UTF-8, control characters, CR-only line breaks), with
// the offset of the first bad byte; empty when it is fine.
std::string text_problem(const std::string& text, std::size_t& offset) {
  offset = invalid_utf8_at(text);
  if (offset != std::string::npos) {
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02x", static_cast<unsigned char>(text[offset]));
    return std::string("byte ") + byte + " is not UTF-8; scenarios must be UTF-8 text";
  }
  for (offset = 0; offset < text.size(); ++offset) {
    const auto c = static_cast<unsigned char>(text[offset]);
    if (c == '\r' && (offset + 1 == text.size() || text[offset + 1] != '\n')) {
      return "a carriage return (\\r) without a line feed: save the file with LF or CRLF line "
             "endings (CR alone, as old Mac files have, is not read as a line break)";
    }
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f) {
      char byte[8];
      std::snprintf(byte, sizeof byte, "0x%02x", c);
      return std::string("control character ") + byte +
             " in the text (write it as an escape such as \"\\x00\" in a quoted string)";
    }
  }
  return "";
}

// yaml-cpp's reason in plainer words, with what it was looking at.
std::string syntax_message(const YAML::Exception& e, const std::string& text) {
  static const std::map<std::string, std::string> kPlain = {
      {"end of map flow not found", "a '{' map is not closed with '}' before this point"},
      {"end of sequence flow not found", "a '[' list is not closed with ']' before this point"},
      {"end of map not found",
       "expected another 'key: value' at the map's indentation or the end of the map"},
      {"end of sequence not found",
       "expected another '- item' at the list's indentation or the end of the list"},
      {"illegal map value",
       "a ':' where no value can start (a second ': ' on a line? quote text that holds ': ')"},
      {"illegal block entry", "a '- ' list item where no list can start (check the indentation)"},
      {"illegal flow end", "a ']' or '}' that closes nothing"},
      {"illegal map key", "a '? ' key where no key can start"},
      {"illegal EOF in scalar", "a quoted string is not closed before the end of the file"},
      {"unknown token", "a character that cannot start anything here"},
  };
  std::string message = e.msg;
  if (const auto plain = kPlain.find(e.msg); plain != kPlain.end()) {
    message += " (" + plain->second + ")";
  }
  if (!e.mark.is_null()) {
    message += " at column " + std::to_string(e.mark.column + 1);
    // The line as written, so the message shows what yaml-cpp found there.
    std::size_t begin = std::min<std::size_t>(e.mark.pos, text.size());
    while (begin > 0 && text[begin - 1] != '\n') --begin;
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(begin, end - begin);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.size() > 60) line = line.substr(0, 57) + "...";
    if (!line.empty()) message += ", in '" + printable(line) + "'";
  }
  return message;
}

}  // namespace

namespace {

// A map or list as the shape check saw it: how many levels it nests, the line of its deepest
// container, and its size with every alias written out.
struct Shape {
  int height = 0;
  int deepest_line = 1;
  std::uint64_t expanded = 0;
};

int line_of(const YAML::Node& node, int fallback) {
  return node.Mark().is_null() ? fallback : node.Mark().line + 1;
}

// Nodes already measured. yaml-cpp gives every alias of an anchor the anchor's own node, so a
// node met again is looked up (bucketed by where it was parsed, told apart by Node::is) instead
// of being walked again: the work is one visit per written node and per reference, not per
// expanded node.
class ShapeMemo {
 public:
  const Shape* find(const YAML::Node& node) const {
    const auto bucket = memo_.find(node.Mark().pos);
    if (bucket == memo_.end()) return nullptr;
    for (const auto& [seen, shape] : bucket->second) {
      if (seen.is(node)) return &shape;
    }
    return nullptr;
  }
  void add(const YAML::Node& node, const Shape& shape) {
    memo_[node.Mark().pos].emplace_back(node, shape);
  }

 private:
  std::unordered_map<int, std::vector<std::pair<YAML::Node, Shape>>> memo_;
};

}  // namespace

// Depth first over the containers, children before parents, each container measured once. The
// path held is at most limits::kNesting + 1 deep (deeper is refused at once), so neither a
// deep document nor an alias cycle (`&a [*a]`) can overflow the stack or loop.
std::string shape_problem(const YAML::Node& root, int& line) {
  line = 1;
  if (!root.IsMap() && !root.IsSequence()) return "";
  struct Frame {
    YAML::Node node;
    std::vector<YAML::Node> children;
    std::size_t next = 0;
    Shape shape;
  };
  const auto too_deep = [&](int at) {
    line = at;
    return nesting_message(limits::kNesting + 1);
  };
  const auto too_big = [&](const YAML::Node& node, int fallback) {
    line = line_of(node, fallback);
    return "with its aliases (*name) written out the document would hold more than " +
           std::to_string(limits::kExpandedSize) +
           " nodes and characters (limit; a file without aliases holds at most about twice its "
           "bytes): alias less, or write the repeated part out";
  };
  const auto open = [](const YAML::Node& node, int fallback) {
    Frame frame{node, {}, 0, {1, line_of(node, fallback), 1}};
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (node.IsMap()) {
        frame.children.push_back(it->first);
        frame.children.push_back(it->second);
      } else {
        frame.children.push_back(*it);
      }
    }
    return frame;
  };
  ShapeMemo memo;
  std::vector<Frame> path;
  path.push_back(open(root, 1));
  while (true) {
    Frame& top = path.back();
    const int depth = static_cast<int>(path.size());
    if (top.next == top.children.size()) {
      const Shape done = top.shape;
      memo.add(top.node, done);
      const YAML::Node node = top.node;
      path.pop_back();
      if (path.empty()) return "";
      Shape& parent = path.back().shape;
      parent.expanded += done.expanded;
      if (parent.expanded > limits::kExpandedSize) return too_big(path.back().node, 1);
      if (done.height + 1 > parent.height) {
        parent.height = done.height + 1;
        parent.deepest_line = done.deepest_line;
      }
      continue;
    }
    const YAML::Node child = top.children[top.next++];
    if (!child.IsMap() && !child.IsSequence()) {
      top.shape.expanded += 1 + (child.IsScalar() ? child.Scalar().size() : 0);
      if (top.shape.expanded > limits::kExpandedSize) return too_big(top.node, 1);
      continue;
    }
    if (const Shape* seen = memo.find(child)) {
      if (depth + seen->height > limits::kNesting) return too_deep(seen->deepest_line);
      top.shape.expanded += seen->expanded;
      if (top.shape.expanded > limits::kExpandedSize) return too_big(top.node, 1);
      if (seen->height + 1 > top.shape.height) {
        top.shape.height = seen->height + 1;
        top.shape.deepest_line = seen->deepest_line;
      }
      continue;
    }
    const int parent_line = line_of(top.node, 1);
    if (depth + 1 > limits::kNesting) return too_deep(line_of(child, parent_line));
    path.push_back(open(child, parent_line));
  }
}

std::string nesting_message(int depth) {
  return "nested " +
         (depth > limits::kNesting ? "more than " + std::to_string(limits::kNesting)
                                   : std::to_string(depth)) +
         " levels deep (limit " + std::to_string(limits::kNesting) +
         "; scenarios nest a few levels)";
}

namespace {

// The file's text: a regular file (or pipe) of at most limits::kFileBytes of UTF-8.
std::string read_text(const std::string& file) {
  std::error_code error;
  const auto status = std::filesystem::status(file, error);
  if (std::filesystem::is_directory(status)) {
    throw InputError(printable(file) + ": cannot open file (it is a directory)");
  }
  if (!error && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status) &&
      !std::filesystem::is_fifo(status)) {
    throw InputError(printable(file) +
                     ": cannot read it as a scenario (it is a device or socket, not a file)");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(printable(file) + ": cannot open file");
  // Reads at most one byte past the cap: enough to know it is too big.
  std::string text(limits::kFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw InputError(printable(file) + ": cannot read file");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > limits::kFileBytes) {
    throw InputError(printable(file) + ": the file is larger than " +
                     std::to_string(limits::kFileBytes / (1 << 20)) +
                     " MiB; scenarios are small YAML files (the shipped ones are a few KiB)");
  }
  std::size_t offset = 0;
  const std::string problem = text_problem(text, offset);
  if (!problem.empty()) {
    const auto [line, column] = line_and_column(text, offset);
    throw InputError(printable(file) + ":" + std::to_string(line) + ": " + problem + " (column " +
                     std::to_string(column) + ")");
  }
  return text;
}

// Where each document of `text` starts. Not YAML::LoadAll: in yaml-cpp 0.7 it
// never returns on a document the parser cannot start (one beginning with ','; yaml-cpp issue
// #1040, fixed after 0.7), since each try yields an empty document at the same place.
class DocumentStarts final : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}

  std::vector<YAML::Mark> starts;
};

}  // namespace

namespace {

// The one document of `text` (null when it is empty) and how many documents it holds; parse
// errors go to `fail(line, message)`, which throws.
struct Parsed {
  YAML::Node node;
  std::size_t documents = 0;
  int second_line = 1;  // where the second document starts
};

Parsed parse_text(const std::string& text,
                  const std::function<void(int line, const std::string& message)>& fail) {
  Parsed parsed;
  DocumentStarts counter;
  try {
    std::istringstream stream(text);
    YAML::Parser parser(stream);
    const auto& starts = counter.starts;
    while (parser.HandleNextDocument(counter)) {
      const std::size_t n = starts.size();
      if (n >= 2 && starts[n - 1].pos == starts[n - 2].pos) {  // no progress: it would loop
        const std::size_t at = static_cast<std::size_t>(std::max(starts[n - 1].pos, 0));
        fail(starts[n - 1].line + 1,
             "syntax error: a document cannot start with '" + printable(text.substr(at, 1)) + "'");
      }
    }
    if (starts.size() < 2) parsed.node = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    fail(e.mark.is_null() ? 1 : e.mark.line + 1, nesting_message(e.depth()));
  } catch (const YAML::Exception& e) {
    fail(e.mark.is_null() ? 1 : e.mark.line + 1, "syntax error: " + syntax_message(e, text));
  }
  parsed.documents = counter.starts.size();
  if (parsed.documents > 1) parsed.second_line = counter.starts[1].line + 1;
  return parsed;
}

}  // namespace

YAML::Node read_document(const std::string& file) {
  const std::string text = read_text(file);
  const auto fail = [&](int line, const std::string& message) {
    throw InputError(file + ":" + std::to_string(line) + ": " + message);
  };
  const Parsed parsed = parse_text(text, fail);
  if (parsed.documents > 1) {
    fail(parsed.second_line,
         "expected one YAML document, found " + std::to_string(parsed.documents));
  }
  const YAML::Node& document = parsed.node;
  if (!document.IsDefined() || document.IsNull()) {
    throw InputError(file +
                     ":1: the file is empty; expected a map of sections (world, vehicle, "
                     "task, sensor, planner, ...)");
  }
  // Before anything reads it: every later walk (the unknown-key checks, the YAML written for the
  // run record) is then bounded by the limits.
  check_shape(document, file);
  return document;
}

void check_shape(const YAML::Node& document, const std::string& file, const std::string& note) {
  int line = 1;
  if (const std::string problem = shape_problem(document, line); !problem.empty()) {
    throw InputError(file + ":" + std::to_string(line) + ": " + problem + note);
  }
}

// Sets "key.path=value" into `document`; records key.path -> text in `paths`.
void apply_override(YAML::Node& document, const std::string& text,
                    std::map<std::string, std::string>& paths) {
  const auto bad = [&](const std::string& message) {
    throw InputError("--set " + printable(text) + ": " + message);
  };
  if (text.size() > limits::kFileBytes) {
    bad("longer than " + std::to_string(limits::kFileBytes / (1 << 20)) +
        " MiB; a --set value is a short YAML value");
  }
  std::size_t offset = 0;
  if (const std::string problem = text_problem(text, offset); !problem.empty()) {
    bad(problem + " (at byte " + std::to_string(offset + 1) + ")");
  }
  const auto equals = text.find('=');
  if (equals == std::string::npos) bad("expected key.path=value");
  const std::string key = trim(text.substr(0, equals));
  const std::string value_text = trim(text.substr(equals + 1));
  if (key.empty()) bad("empty key; expected key.path=value");

  std::vector<std::string> segments;
  std::size_t begin = 0;
  while (true) {
    const auto dot = key.find('.', begin);
    segments.push_back(
        key.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin));
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }
  for (const auto& segment : segments) {
    if (segment.empty()) bad("empty segment in key '" + key + "'");
  }

  const Parsed parsed = parse_text(value_text, [&](int, const std::string& message) {
    const std::string syntax = "syntax error: ";
    bad(message.rfind(syntax, 0) == 0 ? "cannot parse the value: " + message.substr(syntax.size())
                                      : message);
  });
  if (parsed.documents > 1) {
    // YAML::Load would keep the first and drop the rest without a word.
    bad("the value holds " + std::to_string(parsed.documents) +
        " YAML documents (a line '---' or '...' starts another); give one value");
  }
  const YAML::Node value = parsed.node;
  int line = 1;
  if (const std::string problem = shape_problem(value, line); !problem.empty()) bad(problem);

  YAML::Node current = document;  // shares the document's node
  std::string walked;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const std::string& segment = segments[i];
    const bool last = i + 1 == segments.size();
    if (current.IsSequence()) {
      std::size_t index = 0;
      const auto parsed = std::from_chars(segment.data(), segment.data() + segment.size(), index);
      if (parsed.ec != std::errc() || parsed.ptr != segment.data() + segment.size()) {
        bad(walked + " is a list; index it with a number, not '" + segment + "'");
      }
      if (index >= current.size()) {
        bad(walked + ": no item " + segment + " (the list has " + std::to_string(current.size()) +
            ")");
      }
      if (last) {
        current[index] = value;
      } else {
        YAML::Node next = current[index];
        current.reset(next);
      }
    } else if (current.IsMap() || current.IsNull()) {
      if (last) {
        current[segment] = value;
      } else {
        YAML::Node next = current[segment];
        if (!next.IsDefined() || next.IsNull()) next = YAML::Node(YAML::NodeType::Map);
        current.reset(next);
      }
    } else {
      bad(walked + " is a single value ('" + current.Scalar() + "'), so it has no key '" + segment +
          "'");
    }
    walked = walked.empty() ? segment : walked + "." + segment;
  }
  paths[key] = "--set " + text;
}

}  // namespace quadplan
