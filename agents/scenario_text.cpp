#include "agents/scenario_text.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>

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

// How deep `node` nests (a scalar is 0), and the line of its deepest node. Iterative, so that a
// deep document cannot overflow the stack here.
int nesting_depth(const YAML::Node& root, int& deepest_line) {
  int deepest = 0;
  deepest_line = 1;
  std::vector<std::pair<YAML::Node, int>> stack{{root, 0}};
  while (!stack.empty()) {
    auto [node, depth] = stack.back();
    stack.pop_back();
    if (!node.IsMap() && !node.IsSequence()) continue;
    if (depth + 1 > deepest) {
      deepest = depth + 1;
      deepest_line = node.Mark().is_null() ? deepest_line : node.Mark().line + 1;
    }
    if (deepest > limits::kNesting) break;
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (node.IsMap()) {
        stack.emplace_back(it->first, depth + 1);
        stack.emplace_back(it->second, depth + 1);
      } else {
        stack.emplace_back(*it, depth + 1);
      }
    }
  }
  return deepest;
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

YAML::Node read_document(const std::string& file) {
  const std::string text = read_text(file);
  YAML::Node document;
  DocumentStarts counter;
  try {
    std::istringstream stream(text);
    YAML::Parser parser(stream);
    const auto& starts = counter.starts;
    while (parser.HandleNextDocument(counter)) {
      const std::size_t n = starts.size();
      if (n >= 2 && starts[n - 1].pos == starts[n - 2].pos) {  // no progress: it would loop
        const std::size_t at = static_cast<std::size_t>(std::max(starts[n - 1].pos, 0));
        throw InputError(file + ":" + std::to_string(starts[n - 1].line + 1) +
                         ": syntax error: a document cannot start with '" +
                         printable(text.substr(at, 1)) + "'");
      }
    }
    if (starts.size() < 2) document = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    const int line = e.mark.is_null() ? 1 : e.mark.line + 1;
    throw InputError(file + ":" + std::to_string(line) + ": " + nesting_message(e.depth()));
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() ? 1 : e.mark.line + 1;
    throw InputError(file + ":" + std::to_string(line) +
                     ": syntax error: " + syntax_message(e, text));
  }
  if (counter.starts.size() > 1) {
    throw InputError(file + ":" + std::to_string(counter.starts[1].line + 1) +
                     ": expected one YAML document, found " +
                     std::to_string(counter.starts.size()));
  }
  if (!document.IsDefined() || document.IsNull()) {
    throw InputError(file +
                     ":1: the file is empty; expected a map of sections (world, vehicle, "
                     "task, sensor, planner, ...)");
  }
  return document;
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

  YAML::Node value;
  try {
    value = YAML::Load(value_text);
  } catch (const YAML::DeepRecursion& e) {
    bad(nesting_message(e.depth()));
  } catch (const YAML::Exception& e) {
    bad("cannot parse the value: " + e.msg);
  }
  if (int line = 0; nesting_depth(value, line) > limits::kNesting) {
    bad(nesting_message(limits::kNesting + 1));
  }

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
