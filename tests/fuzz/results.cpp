// libFuzzer harness: the bench and run folders `quadplan db`, `export` and `plot` read.
// Input format: tests/fuzz/fuzz_targets.hpp (run_results_input).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tests/fuzz/fuzz_main.hpp"
#include "tests/fuzz/fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const quadplan::fuzz::ScratchDir scratch("results");
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  return quadplan::fuzz::run_or_abort([&] { quadplan::fuzz::run_results_input(input, scratch); });
}
