// libFuzzer harness: the run folder `quadplan render --from` reads.
// Input format: tests/fuzz/fuzz_targets.hpp (run_run_folder_input).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tests/fuzz/fuzz_main.hpp"
#include "tests/fuzz/fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const quadplan::fuzz::ScratchDir scratch("run_folder");
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  return quadplan::fuzz::run_or_abort(
      [&] { quadplan::fuzz::run_run_folder_input(input, scratch); });
}
