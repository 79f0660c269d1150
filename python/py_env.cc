// symx.make_env / symx.Env: a registered task as a batched environment in
// Gymnasium's vector-env conventions (docs/python.md), over the task's own
// TaskBatch: the same physics, resets and episode streams as symx run.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "py_common.h"
#include "py_yaml.h"
#include "symx/common/text_util.h"
#include "symx/common/yaml_reader.h"
#include "symx/envs/task.h"
#include "symx/envs/task_registry.h"
#include "symx/runtime/run_config.h"
#include "symx/runtime/task_config.h"

namespace symx::python {
namespace {

constexpr const char* kArgsName = "symx.make_env";

class PyEnv {
 public:
  PyEnv(std::shared_ptr<const Task> task, int n, bool autoreset)
      : task_(std::move(task)), spec_(task_->spec()), n_(n), autoreset_(autoreset),
        batch_(task_->MakeBatch(n)), episode_(n, 0), pending_(n, 0), fresh_(n, 0), reported_(n, 0), returns_(n, 0.0),
        actions_(static_cast<std::size_t>(n) * spec_.act_dim, 0.f), rewards_(n, 0.f) {}

  py::tuple Reset(const std::optional<uint64_t>& seed, std::optional<int64_t> episode, const py::object& options) {
    Guard guard(this);
    // Gymnasium's reset(seed, options): options may carry the episode
    if (!options.is_none()) {
      for (const auto& kv : options.cast<py::dict>()) {
        const std::string key = py::str(kv.first).cast<std::string>();
        if (key != "episode") Raise("ConfigError", "reset: options: unknown key '" + key + "' (accepted: episode)");
        if (!kv.second.is_none()) episode = kv.second.cast<int64_t>();
      }
    }
    if (seed) seed_ = *seed;
    if (episode) {
      if (*episode < 0) Raise("ConfigError", "reset: episode: expected an index >= 0, got " + std::to_string(*episode));
      next_ = static_cast<uint64_t>(*episode);
    } else if (seed) {
      next_ = 0;  // a new seed: its episodes from 0
    }
    for (int i = 0; i < n_; ++i) StartNext(i);
    return py::make_tuple(Observations(), Infos({}));
  }

  py::tuple Step(const py::object& given) {
    Guard guard(this);
    const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(given);
    if (!a) PyErr_Clear();
    if (!a || a.ndim() != 2 || a.shape(0) != n_ || a.shape(1) != spec_.act_dim) {
      std::string shape;
      for (py::ssize_t i = 0; a && i < a.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(a.shape(i));
      Raise("ConfigError", "step: actions: expected float32 [" + std::to_string(n_) + ", " +
                               std::to_string(spec_.act_dim) + "] (task " + spec_.name + "), got [" + shape + "]");
    }
    if (!started_) Raise("Error", "step: call reset() first");
    std::memcpy(actions_.data(), a.data(), actions_.size() * sizeof(float));
    std::vector<int> ended;
    std::fill(fresh_.begin(), fresh_.end(), 0);
    {
      py::gil_scoped_release release;
      bool all_live = true;
      for (int i = 0; i < n_; ++i) all_live = all_live && !batch_->done(i) && !pending_[i];
      if (all_live) {
        batch_->Step(actions_.data(), rewards_.data());  // the batched step, as symx run while all are live
      } else {
        // as Step: every slot checked before any moves; the first slot with a NaN action
        // goes first, so the task's own message is raised and nothing has moved
        for (int i = 0; i < n_; ++i) {
          if (pending_[i] || batch_->done(i)) continue;
          const float* a_i = actions_.data() + static_cast<std::size_t>(i) * spec_.act_dim;
          if (std::any_of(a_i, a_i + spec_.act_dim, [](float x) { return std::isnan(x); })) {
            rewards_[i] = batch_->StepOne(i, a_i);  // throws
          }
        }
        for (int i = 0; i < n_; ++i) {
          rewards_[i] = 0.f;
          if (pending_[i]) {
            StartNext(i);  // next-step autoreset: this step starts its next episode; the action is ignored
          } else if (!batch_->done(i)) {
            rewards_[i] = batch_->StepOne(i, actions_.data() + static_cast<std::size_t>(i) * spec_.act_dim);
          }  // else: disabled autoreset, the finished slot stays as it ended
        }
      }
      for (int i = 0; i < n_; ++i) {
        if (!fresh_[i]) returns_[i] += rewards_[i];
        if (!fresh_[i] && batch_->done(i) && !reported_[i]) {
          ended.push_back(i);
          reported_[i] = 1;
          if (autoreset_) pending_[i] = 1;
        }
      }
    }
    py::array_t<float> rewards(n_);
    std::memcpy(rewards.mutable_data(), rewards_.data(), n_ * sizeof(float));
    py::array_t<bool> terminated(n_), truncated(n_);
    for (int i = 0; i < n_; ++i) {
      const bool over = !fresh_[i] && batch_->done(i);
      truncated.mutable_data()[i] = over && batch_->truncated(i);
      terminated.mutable_data()[i] = over && !batch_->truncated(i);
    }
    py::object infos = Infos(ended);
    return py::make_tuple(Observations(), rewards, terminated, truncated, infos);
  }

  const TaskSpec& spec() const { return spec_; }
  int num_envs() const { return n_; }
  bool autoreset() const { return autoreset_; }
  // read under the guard: a step running in another thread (GIL released) moves them
  uint64_t seed() {
    Guard guard(this);
    return seed_;
  }
  py::array_t<int64_t> episodes() {
    Guard guard(this);
    return EpisodesArray();
  }
  TaskParams options() const { return task_->Options(); }

 private:
  py::array_t<int64_t> EpisodesArray() const {  // the caller holds the guard
    py::array_t<int64_t> out(n_);
    for (int i = 0; i < n_; ++i) out.mutable_data()[i] = static_cast<int64_t>(episode_[i]);
    return out;
  }

  // one call at a time: a TaskBatch is not thread-safe
  struct Guard {
    explicit Guard(PyEnv* env) : lock(env->mutex_, std::try_to_lock) {
      if (!lock.owns_lock()) Raise("Error", "symx.Env is not thread-safe: use one env per thread");
    }
    std::unique_lock<std::mutex> lock;
  };

  void StartNext(int i) {
    batch_->Reset(i, seed_, next_);
    episode_[i] = next_++;
    pending_[i] = 0;
    returns_[i] = 0.0;
    reported_[i] = 0;
    fresh_[i] = 1;  // reset this call: no reward, not over (a task may start done: reported at the next step)
    started_ = true;
  }

  py::array_t<float> Observations() const {
    py::array_t<float> obs({static_cast<py::ssize_t>(n_), static_cast<py::ssize_t>(spec_.obs_dim)});
    std::memcpy(obs.mutable_data(), batch_->observations(), static_cast<std::size_t>(n_) * spec_.obs_dim * sizeof(float));
    return obs;
  }

  // Gymnasium's vector infos: arrays per key, "_key" masks where they hold
  py::dict Infos(const std::vector<int>& ended) const {
    py::dict d;
    d["episode_index"] = EpisodesArray();
    py::array_t<int32_t> steps(n_);
    for (int i = 0; i < n_; ++i) steps.mutable_data()[i] = batch_->step_count(i);
    d["step"] = steps;
    if (ended.empty()) return d;
    py::array_t<bool> mask(n_);
    std::fill(mask.mutable_data(), mask.mutable_data() + n_, false);
    for (int i : ended) mask.mutable_data()[i] = true;
    py::array_t<double> ret(n_);
    py::array_t<bool> success(n_);
    std::fill(ret.mutable_data(), ret.mutable_data() + n_, 0.0);
    std::fill(success.mutable_data(), success.mutable_data() + n_, false);
    std::vector<py::array_t<double>> metrics;
    for (std::size_t k = 0; k < spec_.metrics.size(); ++k) {
      metrics.emplace_back(n_);
      std::fill(metrics.back().mutable_data(), metrics.back().mutable_data() + n_, 0.0);
    }
    std::vector<double> m(spec_.metrics.size());
    for (int i : ended) {
      ret.mutable_data()[i] = returns_[i];
      success.mutable_data()[i] = batch_->Success(i);
      batch_->Metrics(i, m.data());
      for (std::size_t k = 0; k < m.size(); ++k) metrics[k].mutable_data()[i] = m[k];
    }
    d["episode_return"] = ret;
    d["_episode_return"] = mask;
    d["success"] = success;
    d["_success"] = mask;
    for (std::size_t k = 0; k < spec_.metrics.size(); ++k) {
      d[py::str(spec_.metrics[k])] = metrics[k];
      d[py::str("_" + spec_.metrics[k])] = mask;
    }
    return d;
  }

  std::shared_ptr<const Task> task_;
  const TaskSpec& spec_;
  int n_;
  bool autoreset_;
  std::unique_ptr<TaskBatch> batch_;
  uint64_t seed_ = 0, next_ = 0;
  std::vector<uint64_t> episode_;
  std::vector<char> pending_;
  std::vector<char> fresh_, reported_;  // reset in this call; its end already reported
  std::vector<double> returns_;
  std::vector<float> actions_, rewards_;
  bool started_ = false;
  std::mutex mutex_;
};

std::unique_ptr<PyEnv> MakeEnv(const std::string& task, int n, const py::object& autoreset, const py::kwargs& options) {
  if (n < 1 || n > kMaxBatch) {
    Raise("ConfigError", std::string(kArgsName) + ": n: expected 1 to " + std::to_string(kMaxBatch) +
                             " environments, got " + std::to_string(n));
  }
  bool reset = true;
  if (py::isinstance<py::bool_>(autoreset)) {
    reset = autoreset.cast<bool>();
  } else {
    const std::string mode = py::str(autoreset).cast<std::string>();
    if (mode != "next_step" && mode != "disabled") {
      Raise("ConfigError", std::string(kArgsName) + ": autoreset: expected 'next_step' or 'disabled', got '" + mode + "'");
    }
    reset = mode == "next_step";
  }
  // the options as a config's task section, read by the config reader
  YAML::Emitter out;
  out.SetMapFormat(YAML::Flow);
  out.SetSeqFormat(YAML::Flow);
  out << YAML::BeginMap << YAML::Key << "task" << YAML::Value << YAML::DoubleQuoted << task;
  for (const auto& kv : options) {
    const std::string key = py::str(kv.first).cast<std::string>();
    out << YAML::Key << key << YAML::Value;
    Emit(out, kv.second, key);
  }
  out << YAML::EndMap;
  try {
    const YamlDocument doc = YamlDocument::Parse(out.c_str(), kArgsName);
    const YamlMap section(doc.root(), TaskSectionKeys(doc.root(), {}));
    return std::make_unique<PyEnv>(ReadTaskSection(section), n, reset);
  } catch (const ConfigError& e) {
    throw ConfigError(WithoutLine(e.what(), kArgsName));
  }
}

py::dict SpecDict(const TaskSpec& s) {
  py::dict d;
  d["name"] = s.name;
  d["obs_dim"] = s.obs_dim;
  d["act_dim"] = s.act_dim;
  d["action_low"] = s.action_low;
  d["action_high"] = s.action_high;
  d["episode_steps"] = s.episode_steps;
  d["obs_names"] = s.obs_names;
  d["action_names"] = s.action_names;
  d["metrics"] = s.metrics;
  d["success"] = s.success;
  return d;
}

}  // namespace

void RegisterEnv(py::module_& m) {
  py::class_<PyEnv>(m, "Env", R"doc(
n environments of one task stepped together (docs/python.md), made by symx.make_env.

reset(seed=None, episode=None, options=None) -> (obs [n, obs_dim] float32, infos)
  slot i starts episode `episode + i` of run seed `seed` (the starts symx run uses);
  seed None keeps the seed (0 at first); episode None: from 0 after a new seed, else the
  next episodes not yet started. options={"episode": k} is the same as episode=k.
step(actions [n, act_dim]) -> (obs, rewards, terminated, truncated, infos)
  autoreset "next_step" (Gymnasium's default): a slot that ended is reset by the next step
  call (its action ignored, reward 0) and starts the next episode index; "disabled": it stays
  as it ended (not stepped, reward 0, its flags stay set) until reset(), as in symx run.
  infos: episode_index and step per slot; where an episode ended this step, episode_return,
  success and the task's metrics, each with its "_key" mask.
)doc")
      .def("reset", &PyEnv::Reset, py::arg("seed") = py::none(), py::arg("episode") = py::none(),
           py::arg("options") = py::none())
      .def("step", &PyEnv::Step, py::arg("actions"))
      .def("close", [](PyEnv&) {}, "nothing to release early (Gymnasium's API)")
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](PyEnv&, py::args) { return false; })
      .def_property_readonly("num_envs", &PyEnv::num_envs)
      .def_property_readonly("task", [](const PyEnv& e) { return e.spec().name; })
      .def_property_readonly("obs_dim", [](const PyEnv& e) { return e.spec().obs_dim; })
      .def_property_readonly("act_dim", [](const PyEnv& e) { return e.spec().act_dim; })
      .def_property_readonly("episode_steps", [](const PyEnv& e) { return e.spec().episode_steps; })
      .def_property_readonly("action_low", [](const PyEnv& e) { return py::array_t<float>(py::cast(e.spec().action_low)); })
      .def_property_readonly("action_high", [](const PyEnv& e) { return py::array_t<float>(py::cast(e.spec().action_high)); })
      .def_property_readonly("spec", [](const PyEnv& e) { return SpecDict(e.spec()); })
      .def_property_readonly("options", [](const PyEnv& e) {
        py::dict d;
        for (const auto& [k, v] : e.options()) d[py::str(k)] = v;
        return d;
      }, "the task's options in effect (text, defaults included)")
      .def_property_readonly("seed", &PyEnv::seed)
      .def_property_readonly("episode_index", &PyEnv::episodes, "the episode each slot is in")
      .def_property_readonly("autoreset_mode", [](const PyEnv& e) { return e.autoreset() ? "next_step" : "disabled"; })
      .def("__repr__", [](const PyEnv& e) {
        return "<symx.Env " + e.spec().name + " x" + std::to_string(e.num_envs()) + ">";
      });
  m.def("make_env", &MakeEnv, py::arg("task"), py::arg("n") = 1, py::kw_only(), py::arg("autoreset") = "next_step",
        "A registered task (symx tasks) as n environments stepped together; **options are the task's own "
        "config keys (e.g. start='random_base').");
  m.def("tasks", [] {
    py::dict d;
    for (const auto& t : Tasks()) {
      py::dict o;
      for (const auto& opt : t.options) o[py::str(opt.key)] = opt.help;
      d[py::str(t.name)] = py::dict(py::arg("summary") = t.summary, py::arg("options") = o);
    }
    return d;
  }, "The registered tasks: {name: {summary, options: {key: help}}}.");
}

}  // namespace symx::python
