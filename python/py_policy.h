// symx.Policy (py_policy.cc): one model, one policy, shared by any number of
// Python threads. Each concurrent call gets its own plugin instances and
// policy scratch (a pool), as each job of symx run does.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "symx/runtime/run_config.h"

namespace symx {
class ActorCriticModel;
class SymmetrySet;
}  // namespace symx

namespace symx::python {

namespace py = pybind11;

class PyPolicy {
 public:
  static std::unique_ptr<PyPolicy> FromArgs(const py::object& model, const py::object& plugins,
                                            const py::object& candidates, const std::string& choose,
                                            const std::string& task, const py::object& task_options,
                                            const py::object& plugin_path, const std::string& numerics);
  static std::unique_ptr<PyPolicy> FromConfig(const py::object& path, const std::string& policy,
                                              const py::object& model);
  ~PyPolicy();

  py::object Act(const py::object& obs, bool info);
  const TaskSpec& spec() const;
  const std::vector<std::string>& labels() const { return labels_; }
  const std::string& name() const { return policy_.name; }
  const std::string& model_path() const;
  const char* model_engine() const;
  const std::string& model_engine_reason() const;
  const char* model_numerics() const;  // "exact" or "fast": what the model computes
  const char* choose() const;
  std::vector<std::string> plugin_files() const;

 private:
  struct Worker;
  PyPolicy(const RunConfig& config, const PolicyConfig& policy, const std::string& model_path);
  std::unique_ptr<Worker> Acquire();
  void Release(std::unique_ptr<Worker> w);

  RunConfig config_;
  PolicyConfig policy_;
  std::unique_ptr<SymmetrySet> symmetries_;  // the libraries, opened once
  std::unique_ptr<ActorCriticModel> model_;  // const calls: shared by every thread, as in symx run
  std::vector<std::string> labels_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<Worker>> idle_;
};

}  // namespace symx::python
