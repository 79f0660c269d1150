// symx.Policy: a model under a symmetry policy (the runtime's SymmetryPolicy,
// its plugins opened by the runtime's host with the same checks).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "py_common.h"
#include "py_policy.h"
#include "py_yaml.h"
#include "symx/common/paths.h"
#include "symx/common/text_util.h"
#include "symx/common/yaml_reader.h"
#include "symx/runtime/model.h"
#include "symx/runtime/policy.h"
#include "symx/runtime/run_config.h"
#include "symx/runtime/symmetry_set.h"

namespace symx::python {
namespace fs = std::filesystem;
namespace {

constexpr const char* kArgsName = "symx.Policy";

// a config path, SET/NAME or NAME of the config's models, or a .pt file (as `symx render --model`)
std::string ResolveModel(const RunConfig& config, const std::string& name) {
  std::vector<std::string> matches, examples, all;
  for (const auto& set : config.model_sets) {
    for (const auto& file : set.files) {
      const std::string stem = fs::path(file).stem().string();
      if (examples.size() < 3) examples.push_back(set.name + "/" + stem);
      all.push_back(file);
      if (name.empty() || name == set.name + "/" + stem || name == stem) matches.push_back(file);
    }
  }
  if (name.empty()) {
    if (all.size() == 1) return all[0];
    throw ConfigError(config.file + ": model=: the config has " + std::to_string(all.size()) +
                      " models; name one as SET/NAME, e.g. " + JoinNames(examples));
  }
  if (matches.size() == 1) return matches[0];
  if (matches.size() > 1) {
    throw ConfigError(config.file + ": model=" + name + ": several model sets have it; name it as SET/" + name);
  }
  std::error_code ec;
  if (fs::is_regular_file(name, ec)) return name;
  throw ConfigError(config.file + ": model=" + name + ": no such model in the config's model sets (expected SET/NAME, e.g. " +
                    JoinNames(examples) + ", or a model file)");
}

std::string PathText(const py::object& path) {
  if (py::hasattr(path, "__fspath__")) return py::str(path.attr("__fspath__")()).cast<std::string>();
  return path.cast<std::string>();
}

}  // namespace

struct PyPolicy::Worker {
  SymmetrySet instances;
  std::unique_ptr<SymmetryPolicy> policy;
  std::vector<StepChoice> choices;
};

PyPolicy::PyPolicy(const RunConfig& config, const PolicyConfig& policy, const std::string& model_path)
    : config_(config), policy_(policy) {
  const TaskSpec& spec = config_.env.task->spec();
  symmetries_ = std::make_unique<SymmetrySet>(SymmetrySet::Load(config_, spec.obs_dim, spec.act_dim));
  Numerics numerics = Numerics::kExact;
  ParseNumerics(config_.numerics, &numerics);  // checked when read
  model_ = ActorCriticModel::Load(model_path, spec.obs_dim, spec.act_dim, spec.name, ModelEngine::kAuto, numerics);
  if (policy_.mode == ChooseMode::kQ && !model_->has_q()) {
    throw ConfigError(WithoutLine(config_.file + ": policies." + policy_.name + ": model " + model_path +
                                  " has no q(obs, act) method; choose: q needs one", kArgsName));
  }
  std::unique_ptr<Worker> first = Acquire();
  for (const auto& c : first->policy->candidates()) labels_.push_back(c.label);
  Release(std::move(first));
}

PyPolicy::~PyPolicy() = default;

std::unique_ptr<PyPolicy> PyPolicy::FromArgs(const py::object& model, const py::object& plugins,
                                             const py::object& candidates, const std::string& choose,
                                             const std::string& task, const py::object& task_options,
                                             const py::object& plugin_path, const std::string& numerics) {
  // the arguments as a run config, read by the config reader: the same checks and messages
  YAML::Emitter out;
  out.SetMapFormat(YAML::Flow);
  out.SetSeqFormat(YAML::Flow);
  out << YAML::BeginMap << YAML::Key << "env" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "task" << YAML::Value << YAML::DoubleQuoted << task;
  if (!task_options.is_none()) {
    for (const auto& kv : task_options.cast<py::dict>()) {
      const std::string key = py::str(kv.first).cast<std::string>();
      if (key == "task") Raise("ConfigError", std::string(kArgsName) + ": task_options: give the task as task=");
      if (key == "episodes" || key == "seed" || key == "batch") {
        Raise("ConfigError", std::string(kArgsName) + ": task_options: '" + key + "' is not a task option (the env's reset and batch decide it)");
      }
      out << YAML::Key << key << YAML::Value;
      Emit(out, kv.second, "task_options." + key);
    }
  }
  out << YAML::EndMap;
  if (!plugin_path.is_none()) {
    out << YAML::Key << "plugin_path" << YAML::Value;
    if (py::isinstance<py::str>(plugin_path) || py::hasattr(plugin_path, "__fspath__")) {
      out << YAML::BeginSeq;
      Emit(out, plugin_path, "plugin_path");
      out << YAML::EndSeq;
    } else {
      Emit(out, plugin_path, "plugin_path");
    }
  }
  if (!plugins.is_none()) {
    out << YAML::Key << "plugins" << YAML::Value;
    Emit(out, plugins, "plugins");
  }
  out << YAML::Key << "policies" << YAML::Value << YAML::BeginMap << YAML::Key << "python" << YAML::Value
      << YAML::BeginMap << YAML::Key << "candidates" << YAML::Value;
  if (candidates.is_none()) {
    out << YAML::BeginSeq << YAML::EndSeq;
  } else {
    Emit(out, candidates, "candidates");
  }
  out << YAML::Key << "choose" << YAML::Value << YAML::DoubleQuoted << choose;
  out << YAML::EndMap << YAML::EndMap;
  out << YAML::Key << "numerics" << YAML::Value << YAML::DoubleQuoted << numerics << YAML::EndMap;
  const std::string model_path = PathText(model);
  std::error_code ec;
  const std::string cwd = fs::current_path(ec).string();
  py::gil_scoped_release release;
  try {
    const YamlDocument doc = YamlDocument::Parse(out.c_str(), kArgsName);
    const RunConfig config = ReadRunConfig(doc, kArgsName, cwd, ConfigUse::kPluginsOnly);
    return std::unique_ptr<PyPolicy>(new PyPolicy(config, config.policies.at(0), ResolvePath(model_path, cwd)));
  } catch (const ConfigError& e) {
    throw ConfigError(WithoutLine(e.what(), kArgsName));
  } catch (const PluginError& e) {
    throw PluginError(WithoutLine(e.what(), kArgsName));
  }
}

std::unique_ptr<PyPolicy> PyPolicy::FromConfig(const py::object& path, const std::string& policy,
                                               const py::object& model) {
  const std::string file = PathText(path);
  const std::string model_name = model.is_none() ? std::string() : PathText(model);
  py::gil_scoped_release release;
  const RunConfig config = LoadRunConfig(file);
  std::vector<std::string> names;
  for (const auto& p : config.policies) {
    if (p.name == policy) return std::unique_ptr<PyPolicy>(new PyPolicy(config, p, ResolveModel(config, model_name)));
    names.push_back(p.name);
  }
  throw ConfigError(file + ": policy=" + policy + ": no such policy (have: " + JoinNames(names) + ")");
}

std::unique_ptr<PyPolicy::Worker> PyPolicy::Acquire() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!idle_.empty()) {
      std::unique_ptr<Worker> w = std::move(idle_.back());
      idle_.pop_back();
      return w;
    }
  }
  // a thread that finds none idle gets its own plugin instances and scratch buffers
  const TaskSpec& spec = config_.env.task->spec();
  auto w = std::make_unique<Worker>(Worker{symmetries_->Instantiate(), nullptr, {}});
  w->policy = std::make_unique<SymmetryPolicy>(w->instances.CandidatesOf(policy_), policy_.mode, spec.obs_dim,
                                               spec.act_dim, spec.action_low, spec.action_high);
  w->policy->set_name(policy_.name);
  return w;
}

void PyPolicy::Release(std::unique_ptr<Worker> w) {
  std::lock_guard<std::mutex> lock(mutex_);
  idle_.push_back(std::move(w));
}

py::object PyPolicy::Act(const py::object& given, bool info) {
  const TaskSpec& spec = config_.env.task->spec();
  // C-contiguous float32 as given (no copy); anything else converted once
  const auto obs = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(given);
  if (!obs) PyErr_Clear();
  if (!obs) Raise("ConfigError", "act: obs: expected a float32 array [B, " + std::to_string(spec.obs_dim) + "]");
  const bool single = obs.ndim() == 1;
  if ((obs.ndim() != 1 && obs.ndim() != 2) || obs.shape(obs.ndim() - 1) != spec.obs_dim) {
    std::string shape;
    for (py::ssize_t i = 0; i < obs.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(obs.shape(i));
    Raise("ConfigError", "act: obs: expected shape [B, " + std::to_string(spec.obs_dim) + "] (task " + spec.name +
                             "), got [" + shape + "]");
  }
  const py::ssize_t rows = single ? 1 : obs.shape(0);
  if (rows > kMaxBatch) {
    Raise("ConfigError", "act: obs: " + std::to_string(rows) + " rows; at most " + std::to_string(kMaxBatch) + " at once");
  }
  py::array_t<float> actions = single ? py::array_t<float>({static_cast<py::ssize_t>(spec.act_dim)})
                                      : py::array_t<float>({rows, static_cast<py::ssize_t>(spec.act_dim)});
  py::array_t<int32_t> views(rows);
  py::array_t<float> gaps(rows);
  const float* in = obs.data();
  float* out = actions.mutable_data();
  int32_t* view = views.mutable_data();
  float* gap = gaps.mutable_data();
  std::string bad;
  if (rows > 0) {
    py::gil_scoped_release release;
    std::unique_ptr<Worker> w = Acquire();
    w->choices.resize(rows);
    try {
      w->policy->Act(*model_, in, static_cast<int>(rows), out, w->choices.data());
    } catch (...) {
      Release(std::move(w));
      throw;
    }
    for (py::ssize_t i = 0; i < rows; ++i) {
      view[i] = w->choices[i].winner;
      gap[i] = w->choices[i].value_gap;
    }
    Release(std::move(w));
    // the model and plugins check theirs; this is the last guard, as in symx run
    for (py::ssize_t i = 0; i < rows * spec.act_dim && bad.empty(); ++i) {
      if (!std::isfinite(out[i])) {
        bad = "policy '" + policy_.name + "', row " + std::to_string(i / spec.act_dim) + ": model " + model_->path() +
              ": the action is NaN or Inf at index " + std::to_string(i % spec.act_dim);
      }
    }
  }
  if (!bad.empty()) Raise("Error", bad);
  if (!info) return std::move(actions);
  py::dict d;
  py::list names;
  for (py::ssize_t i = 0; i < rows; ++i) names.append(view[i] >= 0 ? labels_[view[i]] : std::string("all views"));
  d["view"] = views;
  d["view_name"] = names;
  d["value_gap"] = gaps;
  return py::make_tuple(actions, d);
}

std::vector<std::string> PyPolicy::plugin_files() const {
  std::vector<std::string> out;
  for (const auto& t : symmetries_->transforms()) out.push_back(t->library().path());
  return out;
}

const TaskSpec& PyPolicy::spec() const { return config_.env.task->spec(); }
const std::string& PyPolicy::model_path() const { return model_->path(); }
const char* PyPolicy::model_engine() const { return model_->engine(); }
const std::string& PyPolicy::model_engine_reason() const { return model_->engine_reason(); }
const char* PyPolicy::model_numerics() const { return NumericsName(model_->numerics()); }
const char* PyPolicy::choose() const { return ChooseModeName(policy_.mode); }

void RegisterPolicy(py::module_& m) {
  py::class_<PyPolicy>(m, "Policy", R"doc(
A TorchScript actor-critic under a symmetry policy (docs/python.md).

Policy(model, plugins=None, candidates=None, choose="value", task="widowx_reach",
       task_options=None, plugin_path=None, numerics="exact")
  plugins: the YAML config's `plugins:` list as dicts, e.g.
           [{"name": "reflect_y", "preset": "reflection"}]
  candidates: the policy's candidates, e.g. ["reflect_y"] or [["rotate", "reflect_y"]]
Policy.from_config(path, policy="reflection", model=None)
)doc")
      .def(py::init(&PyPolicy::FromArgs), py::arg("model"), py::arg("plugins") = py::none(),
           py::arg("candidates") = py::none(), py::arg("choose") = "value", py::arg("task") = "widowx_reach",
           py::arg("task_options") = py::none(), py::arg("plugin_path") = py::none(), py::arg("numerics") = "exact")
      .def_static("from_config", &PyPolicy::FromConfig, py::arg("path"), py::arg("policy") = "reflection",
                  py::arg("model") = py::none(),
                  "The policy `policy` of a run config, with one of its models (SET/NAME, NAME or a file; "
                  "None: the config's only model).")
      .def("act", &PyPolicy::Act, py::arg("obs"), py::arg("info") = false,
           "obs float32 [B, obs_dim] -> actions float32 [B, act_dim]; info=True: (actions, {'view', "
           "'view_name', 'value_gap'}). Thread-safe; the GIL is released while it computes.")
      .def("__call__", &PyPolicy::Act, py::arg("obs"), py::arg("info") = false)
      .def_property_readonly("candidates", [](const PyPolicy& p) { return p.labels(); },
                             "the views, identity first; info['view'] indexes them")
      .def_property_readonly("plugin_files", [](const PyPolicy& p) { return p.plugin_files(); },
                             "the plugin library of each declared plugin, as opened")
      .def_property_readonly("choose", &PyPolicy::choose)
      .def_property_readonly("name", [](const PyPolicy& p) { return p.name(); })
      .def_property_readonly("task", [](const PyPolicy& p) { return p.spec().name; })
      .def_property_readonly("model", &PyPolicy::model_path)
      .def_property_readonly("engine", &PyPolicy::model_engine,
                             "'native' or 'torchscript': which engine runs the model (docs/performance.md)")
      .def_property_readonly("engine_reason", &PyPolicy::model_engine_reason,
                             "why the model runs on TorchScript; '' on the native engine")
      .def_property_readonly("numerics", &PyPolicy::model_numerics,
                             "'exact' (LibTorch's tanh) or 'fast' (Eigen's, numerics='fast' on the native engine)")
      .def_property_readonly("obs_dim", [](const PyPolicy& p) { return p.spec().obs_dim; })
      .def_property_readonly("act_dim", [](const PyPolicy& p) { return p.spec().act_dim; })
      .def("__repr__", [](const PyPolicy& p) {
        return "<symx.Policy " + p.name() + " (" + JoinNames(p.labels()) + ", choose " + p.choose() + ") of " +
               p.model_path() + ">";
      });
}

}  // namespace symx::python
