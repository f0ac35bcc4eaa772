// The --seed option's check, shared by every command that takes a seed.
#pragma once

#include <CLI/CLI.hpp>

namespace quadplan {

// For a --seed option read into a string and passed on as the override "seed=TEXT": refuses
// what the `seed` field refuses (agents/fields.hpp seed_problem), so both forms agree.
CLI::Validator seed_validator();

}  // namespace quadplan
