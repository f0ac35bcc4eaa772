// libFuzzer harness: checkpoint.json, the counters `quadplan train --resume` reads.
// Input format and its limits: tests/fuzz/fuzz_targets.hpp (run_checkpoint_input).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tests/fuzz/fuzz_main.hpp"
#include "tests/fuzz/fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const quadplan::fuzz::ScratchDir scratch("checkpoint");
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  return quadplan::fuzz::run_or_abort(
      [&] { quadplan::fuzz::run_checkpoint_input(input, scratch); });
}
