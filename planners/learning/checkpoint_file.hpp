// Files `train --resume` reads back, checked as input: sizes capped, checkpoint.json's counters
// whole numbers within the run's bounds. No libtorch here, so the fuzzers reach it
// (tests/fuzz/checkpoint.cpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace quadplan::learning {

// The size of a file quadplan wrote and reads back; InputError when missing or larger than
// `max_bytes` (`what` names it in the message: "a checkpoint.json").
std::uintmax_t input_size(const std::filesystem::path& file, std::uintmax_t max_bytes,
                          const std::string& what);
// Its bytes, after the same checks.
std::string read_input(const std::filesystem::path& file, std::uintmax_t max_bytes,
                       const std::string& what);

struct CheckpointCounters {
  long long steps = 0;     // environment steps done, in [0, total_steps]
  long long episodes = 0;  // episodes finished, in [0, max_episodes]
};

// checkpoint.json: a JSON object of at most 64 KiB with whole-number `steps` and `episodes`.
// Throws InputError("FILE:LINE: steps: ...").
CheckpointCounters read_checkpoint_counters(const std::filesystem::path& file,
                                            long long total_steps, long long max_episodes);

}  // namespace quadplan::learning
