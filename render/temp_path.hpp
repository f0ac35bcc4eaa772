// Hidden sibling files for writing before an atomic rename.
#pragma once

#include <filesystem>
#include <string>

namespace quadplan::render {

// DIR/.NAME<suffix> for DIR/NAME. Built by appending: `"." + string` trips GCC 12's
// -Wrestrict false positive.
inline std::filesystem::path hidden_sibling(const std::filesystem::path& path, const char* suffix) {
  std::string name = ".";
  name += path.filename().string();
  name += suffix;
  return path.parent_path() / name;
}

}  // namespace quadplan::render
