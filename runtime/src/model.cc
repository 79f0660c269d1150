#include "symx/runtime/model.h"

#include "symx/runtime/model_file.h"
#include "symx/common/text_util.h"
#include "native_mlp.h"

#include <ATen/Parallel.h>
#include <dlfcn.h>
#include <torch/script.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <vector>

namespace symx {

struct ActorCriticModel::Impl {
  std::string path;
  int obs_dim = 0;
  int act_dim = 0;
  mutable torch::jit::Module module;
  std::optional<torch::jit::Method> value;  // looked up once, not per call
  std::optional<torch::jit::Method> act;
  std::optional<torch::jit::Method> q;  // optional: choose: q needs it
  // the same numbers without the interpreter, where they were checked equal (native_mlp.h)
  std::unique_ptr<NativeActorCritic> native;
  std::string why_torchscript;  // why native is null, for engine_reason()
};

namespace {

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw ModelError(path + ": " + what);
}

std::string ShapeString(const at::Tensor& t) {
  std::string s = "[";
  for (int64_t i = 0; i < t.dim(); ++i) s += (i ? ", " : "") + std::to_string(t.size(i));
  return s + "]";
}

// Runs one method on a row-major float buffer and checks what comes back.
// `act` (rows x act_dim), where given, is a second argument (q).
at::Tensor Call(const std::string& path, torch::jit::Method& method, const char* name,
                const float* obs, int64_t rows, int obs_dim, int64_t out_cols,
                const float* act = nullptr, int act_dim = 0) {
  // a copy: a model that writes into its input must not change the caller's buffer
  at::Tensor input = torch::from_blob(const_cast<float*>(obs), {rows, obs_dim}, torch::kFloat32).clone();
  std::vector<c10::IValue> inputs{input};
  if (act != nullptr) {
    inputs.emplace_back(torch::from_blob(const_cast<float*>(act), {rows, act_dim}, torch::kFloat32).clone());
  }
  c10::IValue result;
  try {
    result = method(inputs);
  } catch (const std::exception& e) {
    Fail(path, std::string(name) + "() failed on a batch of " + std::to_string(rows) + ": " + TorchMessage(e.what()));
  }
  if (!result.isTensor()) Fail(path, std::string(name) + "() must return a Tensor");
  at::Tensor out = result.toTensor();
  const bool shape_ok = out_cols == 0 ? (out.dim() == 1 && out.size(0) == rows)
                                      : (out.dim() == 2 && out.size(0) == rows && out.size(1) == out_cols);
  if (!shape_ok) {
    const std::string expected = out_cols == 0 ? "[" + std::to_string(rows) + "]"
                                               : "[" + std::to_string(rows) + ", " +
                                                     std::to_string(out_cols) + "]";
    Fail(path, std::string(name) + "() returned shape " + ShapeString(out) + ", expected " + expected);
  }
  return out.to(torch::kFloat32).contiguous();
}

// NaN or Inf in either engine's output is the model's error (a plain loop:
// far cheaper than a tensor reduction on these small outputs).
void CheckFinite(const std::string& path, const char* name, const float* values, int64_t n) {
  for (int64_t i = 0; i < n; ++i) {
    if (!std::isfinite(values[i])) Fail(path, std::string(name) + "() returned NaN or Inf");
  }
}

// Copies a checked TorchScript output to the caller.
void CopyFinite(const std::string& path, const char* name, const at::Tensor& out, float* dst) {
  const float* src = out.data_ptr<float>();
  CheckFinite(path, name, src, out.numel());
  std::memcpy(dst, src, out.numel() * sizeof(float));
}

// an empty batch computes nothing; a negative one is a caller's bug
void CheckRows(const std::string& path, const char* name, int64_t rows) {
  if (rows < 0) Fail(path, std::string(name) + "() called on a batch of " + std::to_string(rows) + " rows");
}

// The observation width the model was built for, if its first Linear layer
// says (nn.Linear keeps in_features), else 0.
int64_t FirstLinearInputs(const torch::jit::Module& module) {
  for (const auto& sub : module.named_modules()) {
    const auto type = sub.value.type()->name();
    if (type && type->name() == "Linear" && sub.value.hasattr("in_features")) {
      const c10::IValue in = sub.value.attr("in_features");
      if (in.isInt()) return in.toInt();
    }
  }
  return 0;
}

// The width a shape error says the model wanted: matmul "(2x15 and 14x64)",
// or a broadcast "tensor a (15) must match ... tensor b (14)".
int64_t InputsFromShapeError(const std::string& message, int obs_dim) {
  long long a = 0, b = 0, c = 0, d = 0;  // sscanf, not std::regex: GCC 12 warns inside <regex> under ASan
  const std::size_t mm = message.find("shapes cannot be multiplied (");
  if (mm != std::string::npos &&
      std::sscanf(message.c_str() + mm, "shapes cannot be multiplied (%lldx%lld and %lldx%lld)", &a, &b, &c, &d) == 4 &&
      b == obs_dim) {
    return c;
  }
  const std::size_t bc = message.find("size of tensor a (");
  if (bc != std::string::npos &&
      std::sscanf(message.c_str() + bc, "size of tensor a (%lld) must match the size of tensor b (%lld)", &a, &b) == 2 &&
      a == obs_dim) {
    return b;
  }
  return 0;
}

// q takes two, obs and act (more only with defaults)
void CheckQSignature(const std::string& path, const torch::jit::Method& method, int obs_dim, int act_dim) {
  const auto& args = method.function().getSchema().arguments();  // self first
  std::vector<std::string> names;
  int required = 0;
  for (std::size_t i = 1; i < args.size(); ++i) {
    names.push_back(args[i].name());
    required += !args[i].default_value().has_value();
  }
  if (names.size() < 2 || required > 2) {
    Fail(path, "q(" + JoinNames(names) + ") takes " + std::to_string(names.size()) +
                   " arguments; a model's q takes two, obs: Tensor[B, " + std::to_string(obs_dim) +
                   "] and act: Tensor[B, " + std::to_string(act_dim) + "] (see docs/models.md)");
  }
}

// value and act take one argument, obs (more only with defaults)
void CheckSignature(const std::string& path, const torch::jit::Method& method, int obs_dim) {
  const auto& args = method.function().getSchema().arguments();  // self first
  std::vector<std::string> names;
  int required = 0;
  for (std::size_t i = 1; i < args.size(); ++i) {
    names.push_back(args[i].name());
    required += !args[i].default_value().has_value();
  }
  if (names.empty() || required > 1) {
    Fail(path, method.name() + "(" + JoinNames(names) + ") takes " + std::to_string(names.size()) +
                   " arguments; a model's value and act take one, obs: Tensor[B, " + std::to_string(obs_dim) +
                   "] (see docs/models.md)");
  }
}

std::string ReadModelBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  if (!in || !(out << in.rdbuf()) || in.bad()) {
    if (in && in.peek() == std::char_traits<char>::eof()) return "";
    Fail(path, "cannot read the model file");
  }
  return out.str();
}

// Both methods of both engines on probe batches of several sizes: the native
// form is kept only if every output is the same bit for bit. The inputs cover
// the observation scale, the normalisation clip and exact zeros.
bool SameAsTorchScript(torch::jit::Method& value, torch::jit::Method& act, const NativeActorCritic& native,
                       int obs_dim, int act_dim) {
  uint64_t state = 0x9E3779B97F4A7C15ull;
  auto next = [&state] {  // splitmix64 to [-1, 1)
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-52 - 1.0;
  };
  for (const int rows : {1, 2, 3, 17, 64, 203}) {
    std::vector<float> obs(static_cast<std::size_t>(rows) * obs_dim);
    for (std::size_t i = 0; i < obs.size(); ++i) {
      const double u = next();
      obs[i] = i % 7 == 3 ? 0.0f : static_cast<float>(i % 5 == 1 ? 40.0 * u : u * (1.0 + std::abs(next())));
    }
    std::vector<float> a(static_cast<std::size_t>(rows) * act_dim), b(a.size());
    const at::Tensor input = torch::from_blob(obs.data(), {rows, obs_dim}, torch::kFloat32);
    const at::Tensor tv = value({input}).toTensor().to(torch::kFloat32).contiguous();
    const at::Tensor ta = act({input}).toTensor().to(torch::kFloat32).contiguous();
    native.Value(obs.data(), rows, b.data());
    if (tv.numel() != rows || std::memcmp(tv.data_ptr<float>(), b.data(), rows * sizeof(float)) != 0) return false;
    native.Act(obs.data(), rows, b.data());
    if (ta.numel() != static_cast<int64_t>(b.size()) ||
        std::memcmp(ta.data_ptr<float>(), b.data(), b.size() * sizeof(float)) != 0) {
      return false;
    }
  }
  return true;
}

}  // namespace

void UseSingleThreadedTorch() {
  static std::once_flag once;
  std::call_once(once, [] {
    at::set_num_threads(1);
    at::set_num_interop_threads(1);
    // Debian's LibTorch calls BLAS through libblas.so.3; when that is
    // OpenBLAS, its own thread pool would oversubscribe our worker threads
    // (measured: 1.5x slower engine). Looked up at run time, so that any
    // other BLAS behind the alternative still works.
    using SetThreads = void (*)(int);
    for (const char* name : {"openblas_set_num_threads", "goto_set_num_threads"}) {
      if (auto set = reinterpret_cast<SetThreads>(::dlsym(RTLD_DEFAULT, name))) {
        set(1);
        break;
      }
    }
  });
}

ActorCriticModel::ActorCriticModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ActorCriticModel::~ActorCriticModel() = default;

std::unique_ptr<ActorCriticModel> ActorCriticModel::Load(const std::string& path, int obs_dim,
                                                         int act_dim, const std::string& task, ModelEngine engine) {
  // The interpreter without its optimising passes: a model's first calls cost
  // ~0.3 ms instead of ~2 ms each (the profiling executor specialises them),
  // and addmm stays one BLAS call, which the native form repeats exactly.
  static std::once_flag plain_executor;
  std::call_once(plain_executor, [] { torch::jit::setGraphExecutorOptimize(false); });
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) Fail(path, "model file not found");
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->obs_dim = obs_dim;
  impl->act_dim = act_dim;
  // LibTorch reads only bytes that were checked first (its zip reader trusts offsets)
  const std::string bytes = ReadModelBytes(path);
  const std::string problem = TorchScriptFileProblem(path, bytes);
  if (!problem.empty()) Fail(path, problem);
  try {
    std::istringstream in(bytes);
    impl->module = torch::jit::load(in);
  } catch (const std::exception& e) {
    Fail(path, "not a TorchScript file (torch::jit::load: " + TorchMessage(e.what()) +
                   "): export it with torch.jit.save (see models/export_example.py)");
  }
  impl->module.eval();
  for (const char* name : {"value", "act"}) {
    if (!impl->module.find_method(name)) {
      Fail(path, std::string("TorchScript module has no method '") + name +
                     "' (a model needs value(obs) -> [B] and act(obs) -> [B, act_dim]; export them "
                     "with @torch.jit.export)");
    }
  }
  impl->value.emplace(impl->module.get_method("value"));
  impl->act.emplace(impl->module.get_method("act"));
  CheckSignature(path, *impl->value, obs_dim);
  CheckSignature(path, *impl->act, obs_dim);
  if (impl->module.find_method("q")) {
    impl->q.emplace(impl->module.get_method("q"));
    CheckQSignature(path, *impl->q, obs_dim, act_dim);
  }
  const std::string wrong_width = "model expects %d inputs, task " + task + " gives " + std::to_string(obs_dim) +
                                  ": use a model trained on " + task;
  auto width_error = [&](int64_t inputs) {
    std::string m = wrong_width;
    m.replace(m.find("%d"), 2, std::to_string(inputs));
    Fail(path, m);
  };
  if (const int64_t inputs = FirstLinearInputs(impl->module); inputs > 0 && inputs != obs_dim) width_error(inputs);
  std::unique_ptr<ActorCriticModel> model(new ActorCriticModel(std::move(impl)));
  // check shapes once, and warm up, on a dummy batch of two
  std::vector<float> dummy(2 * obs_dim, 0.0f);
  std::vector<float> values(2), actions(2 * act_dim);
  try {
    model->Value(dummy.data(), 2, values.data());
    model->Act(dummy.data(), 2, actions.data());
    if (model->has_q()) model->Q(dummy.data(), actions.data(), 2, values.data());
  } catch (const ModelError& e) {
    if (const int64_t inputs = InputsFromShapeError(e.what(), obs_dim); inputs > 0 && inputs != obs_dim) {
      width_error(inputs);
    }
    throw;
  }
  Impl& state = *model->impl_;
  const char* forced = std::getenv("SYMX_MODEL_ENGINE");
  if (forced != nullptr && std::string(forced) == "torchscript") {
    state.why_torchscript = "SYMX_MODEL_ENGINE=torchscript";
  } else if (engine == ModelEngine::kTorchScript) {
    state.why_torchscript = "the caller asked for TorchScript";
  } else {
    std::string why;
    try {
      state.native = NativeActorCritic::FromModule(state.module, obs_dim, act_dim, &why);
      c10::InferenceMode guard;
      if (state.native && !SameAsTorchScript(*state.value, *state.act, *state.native, obs_dim, act_dim)) {
        state.native.reset();
        why = "the native engine's numbers differ from the TorchScript methods' on the probe batches";
      }
    } catch (const std::exception& e) {
      // an odd buffer (sparse, quantized, ...) or a probe call that throws: the TorchScript
      // methods already passed their checks, so the model stays on them
      state.native.reset();
      why = std::string("the native engine failed on it: ") + TorchMessage(e.what());
    }
    if (!state.native) state.why_torchscript = why.empty() ? "not a network the native engine computes" : why;
    if (state.native && !state.q) {
      // nothing calls the interpreter any more: its module, code and graphs go (a few
      // hundred kB a model), so that a run's memory hardly grows with its number of models
      state.value.reset();
      state.act.reset();
      state.module = torch::jit::Module();
    }
  }
  return model;
}

void ActorCriticModel::Value(const float* obs, int64_t rows, float* values) const {
  if (impl_->native) {
    if (rows <= 0) return CheckRows(impl_->path, "value", rows);
    impl_->native->Value(obs, rows, values);
    return CheckFinite(impl_->path, "value", values, rows);
  }
  c10::InferenceMode guard;
  CopyFinite(impl_->path, "value", Call(impl_->path, *impl_->value, "value", obs, rows, impl_->obs_dim, 0),
             values);
}

void ActorCriticModel::Act(const float* obs, int64_t rows, float* actions) const {
  if (impl_->native) {
    if (rows <= 0) return CheckRows(impl_->path, "act", rows);
    impl_->native->Act(obs, rows, actions);
    return CheckFinite(impl_->path, "act", actions, rows * impl_->act_dim);
  }
  c10::InferenceMode guard;
  CopyFinite(impl_->path, "act", Call(impl_->path, *impl_->act, "act", obs, rows, impl_->obs_dim, impl_->act_dim),
             actions);
}

void ActorCriticModel::Q(const float* obs, const float* act, int64_t rows, float* q) const {
  if (!impl_->q) Fail(impl_->path, "model has no q(obs, act) method");
  c10::InferenceMode guard;
  CopyFinite(impl_->path, "q",
             Call(impl_->path, *impl_->q, "q", obs, rows, impl_->obs_dim, 0, act, impl_->act_dim), q);
}

bool ActorCriticModel::has_q() const { return impl_->q.has_value(); }
const char* ActorCriticModel::engine() const { return impl_->native ? "native" : "torchscript"; }
const std::string& ActorCriticModel::engine_reason() const { return impl_->why_torchscript; }

const std::string& ActorCriticModel::path() const { return impl_->path; }
int ActorCriticModel::obs_dim() const { return impl_->obs_dim; }
int ActorCriticModel::act_dim() const { return impl_->act_dim; }

}  // namespace symx
