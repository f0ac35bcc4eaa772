// Values that cross between Python and the C++ core the same way in every binding.
#pragma once

#include <pybind11/pybind11.h>

#include <cstdint>
#include <string>

#include "agents/scenario.hpp"
#include "python/gym_env.hpp"

namespace quadplan::python {

namespace py = pybind11;

inline ObsType obs_type_of(const std::string& name) {
  if (name == "features") return ObsType::kFeatures;
  if (name == "state") return ObsType::kState;
  throw InputError("obs_type: must be 'features' or 'state', got '" + name + "'");
}

// Seeds are 64-bit unsigned: as numpy.uint64, since Gymnasium's vector envs gather an info
// value into an array of its type, and a Python int above 2**63 overflows their int64 arrays.
inline py::object seed_value(std::uint64_t seed) {
  // Looked up once; leaked on purpose, as a py::object destroyed after the interpreter is not safe.
  static const py::object* uint64 = new py::object(py::module_::import("numpy").attr("uint64"));
  return (*uint64)(seed);
}

}  // namespace quadplan::python
