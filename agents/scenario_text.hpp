// A scenario file's text as YAML: checked before parsing (size, UTF-8, line endings, nesting),
// parsed with yaml-cpp's errors said plainly, and the command line's --set overrides applied.
#pragma once

#include <yaml-cpp/yaml.h>

#include <map>
#include <string>

namespace quadplan {

// The one YAML document of `file`. Throws InputError("FILE:LINE: ...").
YAML::Node read_document(const std::string& file);

// Sets "key.path=value" into `document`; records key.path -> "--set key.path=value" in `paths`.
void apply_override(YAML::Node& document, const std::string& text,
                    std::map<std::string, std::string>& paths);

// `text` without its leading and trailing spaces and tabs.
std::string trim(const std::string& text);

// What is wrong with the shape of `root`, empty when nothing: nested deeper than
// limits::kNesting (maps and lists; an alias cycle is infinitely deep), or larger than
// limits::kExpandedSize with every alias written out. `line` gets the line to name. Visits each
// parsed node once, however often it is aliased.
std::string shape_problem(const YAML::Node& root, int& line);
// Throws InputError("FILE:LINE: ...") for a shape_problem of `document`, read from `file`;
// `note` ends the message.
void check_shape(const YAML::Node& document, const std::string& file, const std::string& note = "");
// The message for a document nested deeper than the limit.
std::string nesting_message(int depth);

}  // namespace quadplan
