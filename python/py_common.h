// What the parts of the symx Python module share (docs/python.md): the
// exception types and the calls that turn C++ errors into them.
#pragma once

#include <pybind11/pybind11.h>

#include <string>

namespace symx::python {

namespace py = pybind11;

// symx.Error and its subclasses, created at import (py_errors.cc)
void RegisterErrors(py::module_& m);
// Raises symx.<kind> ("Error", "ConfigError", "PluginError", "ModelError",
// "Interrupted") with this message.
[[noreturn]] void Raise(const char* kind, const std::string& message);

// The bin folder of the tree the module sits in (build/python -> build/bin,
// <prefix>/lib/python3/dist-packages -> <prefix>/bin): the runtime finds its
// plugin probe, isolation server, plugins and scripts relative to it.
std::string ModuleBinDir();

void RegisterPolicy(py::module_& m);  // symx.Policy (py_policy.cc)
void RegisterEnv(py::module_& m);     // symx.make_env, symx.Env (py_env.cc)
void RegisterRun(py::module_& m);     // symx.run, symx.verify (py_run.cc)

}  // namespace symx::python
