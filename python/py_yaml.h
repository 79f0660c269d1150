// Python values as YAML (py_yaml.cc): arguments go through the config reader.
#pragma once

#include <pybind11/pybind11.h>
#include <yaml-cpp/yaml.h>

#include <string>

namespace symx::python {

namespace py = pybind11;

// A Python value (None, bool, int, float, str, path, list, tuple, dict, NumPy
// array or scalar) into an open emitter; `where` names it in a ConfigError.
void Emit(YAML::Emitter& out, const py::handle& v, const std::string& where);
// "NAME:1: key: ..." -> "NAME: key: ..." (the text was one flow-style line)
std::string WithoutLine(std::string message, const std::string& name);

}  // namespace symx::python
