// Python arguments as YAML text, read back by the config reader (the same
// checks and messages as a config file).
#include "py_yaml.h"

#include <pybind11/numpy.h>

#include <initializer_list>
#include <utility>

#include "py_common.h"

namespace symx::python {

// A Python value as YAML, in flow style (the config reader checks it as it
// checks a file). Floats as repr(): the shortest text that reads back exactly.
void Emit(YAML::Emitter& out, const py::handle& v, const std::string& where) {
  if (v.is_none()) {
    out << YAML::Null;
  } else if (py::isinstance<py::bool_>(v)) {
    out << (v.cast<bool>() ? "true" : "false");
  } else if (py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v)) {
    out << py::repr(v).cast<std::string>();
  } else if (py::isinstance<py::str>(v)) {
    out << YAML::DoubleQuoted << v.cast<std::string>();
  } else if (py::hasattr(v, "__fspath__")) {
    out << YAML::DoubleQuoted << py::str(v.attr("__fspath__")()).cast<std::string>();
  } else if (py::isinstance<py::dict>(v)) {
    out << YAML::BeginMap;
    for (const auto& kv : v.cast<py::dict>()) {
      if (!py::isinstance<py::str>(kv.first)) Raise("ConfigError", where + ": keys must be str");
      out << YAML::Key << kv.first.cast<std::string>() << YAML::Value;
      Emit(out, kv.second, where + "." + kv.first.cast<std::string>());
    }
    out << YAML::EndMap;
  } else if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    out << YAML::BeginSeq;
    for (const auto& item : v) Emit(out, item, where);
    out << YAML::EndSeq;
  } else if (py::isinstance<py::array>(v)) {
    Emit(out, v.attr("tolist")(), where);
  } else if (py::hasattr(v, "item")) {  // a NumPy scalar
    Emit(out, v.attr("item")(), where);
  } else {
    Raise("ConfigError", where + ": expected str, number, bool, list or dict, got " +
                             py::str(py::type::of(v).attr("__name__")).cast<std::string>());
  }
}

// "symx.Policy:1: plugins[0].library: ..." -> "symx.Policy: plugins[0].library: ..."
std::string WithoutLine(std::string message, const std::string& name) {
  std::string rest;
  if (message.rfind(name + ":1: ", 0) == 0) {
    rest = message.substr(name.size() + 4);
  } else if (message.rfind(name + ": ", 0) == 0) {
    rest = message.substr(name.size() + 2);
  } else {
    return message;
  }
  // the arguments' names, not those of the config built from them
  for (const auto& [from, to] : std::initializer_list<std::pair<const char*, const char*>>{
           {"policies.python.", ""}, {"policies.python: ", ""}, {"env.task:", "task:"}, {"env.", "task_options."},
           {"env: ", "task_options: "}}) {
    if (rest.rfind(from, 0) == 0) {
      rest = to + rest.substr(std::string(from).size());
      break;
    }
  }
  return name + ": " + rest;
}

}  // namespace symx::python
