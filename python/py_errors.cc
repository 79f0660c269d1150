#include <stdexcept>

#include "py_common.h"
#include "symx/common/text_util.h"
#include "symx/common/yaml_reader.h"
#include "symx/envs/task.h"
#include "symx/runtime/evaluator.h"
#include "symx/runtime/model.h"
#include "symx/runtime/plugin_loader.h"

namespace symx::python {
namespace {

// kept for the life of the process (the module is never unloaded)
PyObject* g_error = nullptr;
PyObject* g_config_error = nullptr;
PyObject* g_plugin_error = nullptr;
PyObject* g_model_error = nullptr;
PyObject* g_interrupted = nullptr;

PyObject* NewError(py::module_& m, const char* name, PyObject* bases, const char* doc) {
  const std::string full = std::string("symx.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(full.c_str(), doc, bases, nullptr);
  if (type == nullptr) throw py::error_already_set();
  m.add_object(name, py::reinterpret_borrow<py::object>(type));
  return type;
}

PyObject* TypeOf(const char* kind) {
  const std::string k = kind;
  if (k == "ConfigError") return g_config_error;
  if (k == "PluginError") return g_plugin_error;
  if (k == "ModelError") return g_model_error;
  if (k == "Interrupted") return g_interrupted;
  return g_error;
}

}  // namespace

void RegisterErrors(py::module_& m) {
  g_error = NewError(m, "Error", PyExc_RuntimeError, "Every error symx raises; str() is the CLI's one line.");
  const py::tuple config_bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError));
  g_config_error = NewError(m, "ConfigError", config_bases.ptr(),
                            "A bad config, option, argument or array: names the file, key or argument.");
  const py::tuple error_base = py::make_tuple(py::handle(g_error));
  g_plugin_error = NewError(m, "PluginError", error_base.ptr(), "A plugin that cannot be found, checked or called.");
  g_model_error = NewError(m, "ModelError", error_base.ptr(), "A model file that cannot be loaded or called.");
  g_interrupted = NewError(m, "Interrupted", error_base.ptr(), "A run stopped by SIGINT or SIGTERM.");
  // tried before pybind11's own translators: every C++ error becomes a symx.Error
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const py::builtin_exception&) {
      throw;  // pybind11's own (casts): TypeError and friends
    } catch (const ConfigError& e) {
      PyErr_SetString(g_config_error, OneLine(e.what()).c_str());
    } catch (const TaskOptionError& e) {
      PyErr_SetString(g_config_error, OneLine(e.what()).c_str());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(g_config_error, OneLine(e.what()).c_str());
    } catch (const PluginError& e) {
      PyErr_SetString(g_plugin_error, OneLine(e.what()).c_str());
    } catch (const ModelError& e) {
      PyErr_SetString(g_model_error, OneLine(e.what()).c_str());
    } catch (const Interrupted& e) {
      PyErr_SetString(g_interrupted, OneLine(e.what()).c_str());
    } catch (const std::bad_alloc&) {
      throw;  // MemoryError
    } catch (const std::exception& e) {
      PyErr_SetString(g_error, OneLine(e.what()).c_str());
    }
  });
}

void Raise(const char* kind, const std::string& message) {
  PyErr_SetString(TypeOf(kind), message.c_str());
  throw py::error_already_set();
}

}  // namespace symx::python
