// The `quadplan` command line. Exit status: 0 success, 2 bad input (one message naming the
// file, line and field), 1 anything else.
#pragma once

#include <CLI/CLI.hpp>

namespace quadplan {

int main_command(int argc, char** argv);

// For a --seed option read into a string and passed on as the override "seed=TEXT": refuses
// what the `seed` field refuses (agents/fields.hpp seed_problem), so both forms agree.
CLI::Validator seed_validator();

}  // namespace quadplan
