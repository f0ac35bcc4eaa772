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

// The nesting depth of `root` (maps and lists), and the line where it is deepest.
int nesting_depth(const YAML::Node& root, int& deepest_line);
// The message for a document nested deeper than the limit.
std::string nesting_message(int depth);

}  // namespace quadplan
