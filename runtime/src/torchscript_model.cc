#include "torchscript_model.h"

#include <torch/script.h>

#include <cstdio>
#include <cstring>
#include <mutex>
#include <optional>
#include <sstream>
#include <vector>

#include "symx/common/text_util.h"
#include "symx/runtime/model.h"
#include "model_errors.h"
#include "symx/runtime/model_file.h"

namespace symx {
namespace {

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
    FailModel(path, std::string(name) + "() failed on a batch of " + std::to_string(rows) + ": " + TorchMessage(e.what()));
  }
  if (!result.isTensor()) FailModel(path, std::string(name) + "() must return a Tensor");
  at::Tensor out = result.toTensor();
  const bool shape_ok = out_cols == 0 ? (out.dim() == 1 && out.size(0) == rows)
                                      : (out.dim() == 2 && out.size(0) == rows && out.size(1) == out_cols);
  if (!shape_ok) {
    const std::string expected = out_cols == 0 ? "[" + std::to_string(rows) + "]"
                                               : "[" + std::to_string(rows) + ", " +
                                                     std::to_string(out_cols) + "]";
    FailModel(path, std::string(name) + "() returned shape " + ShapeString(out) + ", expected " + expected);
  }
  return out.to(torch::kFloat32).contiguous();
}

// Copies a checked TorchScript output to the caller.
void CopyFinite(const std::string& path, const char* name, const at::Tensor& out, float* dst) {
  const float* src = out.data_ptr<float>();
  CheckFiniteOutputs(path, name, src, out.numel());
  std::memcpy(dst, src, out.numel() * sizeof(float));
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

// A method's argument names after self, and how many have no default.
std::vector<std::string> ArgumentNames(const torch::jit::Method& method, int* required) {
  const auto& args = method.function().getSchema().arguments();  // self first
  std::vector<std::string> names;
  *required = 0;
  for (std::size_t i = 1; i < args.size(); ++i) {
    names.push_back(args[i].name());
    *required += !args[i].default_value().has_value();
  }
  return names;
}

// q takes two, obs and act (more only with defaults)
void CheckQSignature(const std::string& path, const torch::jit::Method& method, int obs_dim, int act_dim) {
  int required = 0;
  const std::vector<std::string> names = ArgumentNames(method, &required);
  if (names.size() < 2 || required > 2) {
    FailModel(path, "q(" + JoinNames(names) + ") takes " + std::to_string(names.size()) +
                   " arguments; a model's q takes two, obs: Tensor[B, " + std::to_string(obs_dim) +
                   "] and act: Tensor[B, " + std::to_string(act_dim) + "] (see docs/models.md)");
  }
}

// value and act take one argument, obs (more only with defaults)
void CheckSignature(const std::string& path, const torch::jit::Method& method, int obs_dim) {
  int required = 0;
  const std::vector<std::string> names = ArgumentNames(method, &required);
  if (names.empty() || required > 1) {
    FailModel(path, method.name() + "(" + JoinNames(names) + ") takes " + std::to_string(names.size()) +
                   " arguments; a model's value and act take one, obs: Tensor[B, " + std::to_string(obs_dim) +
                   "] (see docs/models.md)");
  }
}

class Interpreted final : public TorchScriptModel {
 public:
  Interpreted(std::string path, int obs_dim, int act_dim) : path_(std::move(path)), obs_dim_(obs_dim), act_dim_(act_dim) {}

  void Value(const float* obs, int64_t rows, float* values) override {
    c10::InferenceMode guard;
    CopyFinite(path_, "value", Call(path_, *value_, "value", obs, rows, obs_dim_, 0), values);
  }
  void Act(const float* obs, int64_t rows, float* actions) override {
    c10::InferenceMode guard;
    CopyFinite(path_, "act", Call(path_, *act_, "act", obs, rows, obs_dim_, act_dim_), actions);
  }
  void Q(const float* obs, const float* act, int64_t rows, float* q) override {
    if (!q_) FailModel(path_, "model has no q(obs, act) method");
    c10::InferenceMode guard;
    CopyFinite(path_, "q", Call(path_, *q_, "q", obs, rows, obs_dim_, 0, act, act_dim_), q);
  }
  bool has_q() const override { return q_.has_value(); }

  std::string path_;
  int obs_dim_, act_dim_;
  torch::jit::Module module_;
  std::optional<torch::jit::Method> value_, act_, q_;  // looked up once, not per call
};

std::unique_ptr<TorchScriptModel> Load(const std::string& path, const std::string& bytes, int obs_dim, int act_dim,
                                       const std::string& task) {
  // The interpreter without its optimising passes: a model's first calls cost
  // ~0.3 ms instead of ~2 ms each (the profiling executor specialises them),
  // and addmm stays one BLAS call, as the native engine makes it.
  static std::once_flag plain_executor;
  std::call_once(plain_executor, [] { torch::jit::setGraphExecutorOptimize(false); });
  auto model = std::make_unique<Interpreted>(path, obs_dim, act_dim);
  try {
    std::istringstream in(bytes);
    model->module_ = torch::jit::load(in);
  } catch (const std::exception& e) {
    FailModel(path, "not a TorchScript file (torch::jit::load: " + TorchMessage(e.what()) +
                   "): export it with torch.jit.save (see models/export_example.py)");
  }
  torch::jit::Module& module = model->module_;
  module.eval();
  for (const char* name : {"value", "act"}) {
    if (!module.find_method(name)) {
      FailModel(path, std::string("TorchScript module has no method '") + name +
                     "' (a model needs value(obs) -> [B] and act(obs) -> [B, act_dim]; export them "
                     "with @torch.jit.export)");
    }
  }
  model->value_.emplace(module.get_method("value"));
  model->act_.emplace(module.get_method("act"));
  CheckSignature(path, *model->value_, obs_dim);
  CheckSignature(path, *model->act_, obs_dim);
  if (module.find_method("q")) {
    model->q_.emplace(module.get_method("q"));
    CheckQSignature(path, *model->q_, obs_dim, act_dim);
  }
  const std::string wrong_width = "model expects %d inputs, task " + task + " gives " + std::to_string(obs_dim) +
                                  ": use a model trained on " + task;
  auto width_error = [&](int64_t inputs) {
    std::string m = wrong_width;
    m.replace(m.find("%d"), 2, std::to_string(inputs));
    FailModel(path, m);
  };
  if (const int64_t inputs = FirstLinearInputs(module); inputs > 0 && inputs != obs_dim) width_error(inputs);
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
  return model;
}

}  // namespace
}  // namespace symx

extern "C" __attribute__((visibility("default"))) symx::TorchScriptModel* symx_load_torchscript_model(
    const std::string* path, const std::string* bytes, int obs_dim, int act_dim, const std::string* task) {
  return symx::Load(*path, *bytes, obs_dim, act_dim, *task).release();
}
