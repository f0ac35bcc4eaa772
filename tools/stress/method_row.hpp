// A stress method's row (tools/stress/stress.hpp) from its parameter struct and class: the
// struct's visit() declares the parameters once; reading, the resolved record and the docs
// follow from it.
#pragma once

#include <memory>
#include <string>

#include "tools/stress/stress.hpp"

namespace quadplan {

template <class Params, class Method>
StressMethodKind declared_method(std::string name, std::string doc) {
  const auto read = [](const ConfigNode& section) {
    Params params = read_params<Params>(section);
    section.finish("method " + std::string(Method::kName));
    return params;
  };
  StressMethodKind row;
  row.name = std::move(name);
  row.doc = std::move(doc);
  row.make = [read](const ConfigNode& section) -> std::unique_ptr<StressMethod> {
    return std::make_unique<Method>(read(section));
  };
  row.resolve = [read](const ConfigNode& section) { return written_params(read(section)); };
  row.parameters = documented_params<Params>;
  return row;
}

// The rows defined in files of their own.
StressMethodKind subset_method();  // tools/stress/subset.cpp
StressMethodKind ast_method();     // tools/stress/ast.cpp

}  // namespace quadplan
