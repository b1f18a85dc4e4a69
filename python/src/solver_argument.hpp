// The synthesis solver a Python call names ("nlopt" or "codex", as the programs'
// --synthesis-solver): parse_synthesis_solver's choice, or a ValueError that names the argument.
#pragma once

#include <codex/synthesis/synthesizer.hpp>

#include <pybind11/pybind11.h>

#include <string>

namespace codex::python {

inline SynthesisSolver synthesis_solver_argument(const std::string& value, const char* argument) {
  try {
    return parse_synthesis_solver(value);
  } catch (const Error& e) {
    throw pybind11::value_error(std::string(argument) + ": " + e.what());
  }
}

}  // namespace codex::python
