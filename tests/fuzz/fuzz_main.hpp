// What every harness's LLVMFuzzerTestOneInput does with its target's outcome: InputError is an
// expected end; any other exception is reported with its message, then aborts (a finding).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <typeinfo>

namespace quadplan::fuzz {

template <typename Target>
int run_or_abort(Target&& target) {
  try {
    target();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: uncaught %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "fuzz: uncaught exception of unknown type\n");
    std::abort();
  }
  return 0;
}

}  // namespace quadplan::fuzz
