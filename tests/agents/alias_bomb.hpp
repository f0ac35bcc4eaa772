// A scenario text of `levels` levels of 10 aliases each: 10^levels nodes written out from about
// 50 bytes a level. Shared by the scenario reader's tests and the CLI's hostile-input tests.
#pragma once

#include <string>

namespace quadplan::testing {

inline std::string alias_bomb(int levels, const std::string& first = "a0: &a0 [x]\n",
                              const std::string& separator = "\n") {
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "a" + std::to_string(...).
  std::string text = first;
  for (int level = 1; level <= levels; ++level) {
    text += 'a';
    text += std::to_string(level) + ": &a" + std::to_string(level) + " [";
    for (int i = 0; i < 10; ++i) {
      text += i ? ",*a" : "*a";
      text += std::to_string(level - 1);
    }
    text += ']';
    text += separator;
  }
  return text;
}

}  // namespace quadplan::testing
