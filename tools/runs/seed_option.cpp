#include "tools/runs/seed_option.hpp"

#include <cstdint>
#include <string>

#include "agents/config_node.hpp"

namespace quadplan {

CLI::Validator seed_validator() {
  return CLI::Validator(
      [](std::string& text) {
        std::uint64_t value = 0;
        return seed_problem(text, value);
      },
      "SEED");
}

}  // namespace quadplan
