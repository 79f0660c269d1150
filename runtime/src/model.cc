#include "symx/runtime/model.h"

#include <dlfcn.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <vector>

#include "native_mlp.h"
#include "symx/common/native_kernels.h"
#include "symx/common/paths.h"
#include "symx/common/text_util.h"
#include "model_errors.h"
#include "symx/runtime/model_file.h"
#include "torchscript_model.h"
#include "trainer_export.h"

namespace symx {

// Exactly one of the two engines computes a model's outputs.
struct ActorCriticModel::Impl {
  std::string path;
  int obs_dim = 0;
  int act_dim = 0;
  std::unique_ptr<NativeActorCritic> native;       // a trainer's export (native_mlp.h)
  std::unique_ptr<TorchScriptModel> interpreted;   // anything else (torchscript_model.h)
  std::string why_torchscript;                     // why native is null, for engine_reason()
};

namespace {

// an empty batch computes nothing; a negative one is a caller's bug
void CheckRows(const std::string& path, const char* name, int64_t rows) {
  if (rows < 0) FailModel(path, std::string(name) + "() called on a batch of " + std::to_string(rows) + " rows");
}

std::string ReadModelBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  if (!in || !(out << in.rdbuf()) || in.bad()) {
    if (in && in.peek() == std::char_traits<char>::eof()) return "";
    FailModel(path, "cannot read the model file");
  }
  return out.str();
}

}  // namespace

namespace {

// UseSingleThreadedTorch was called: LibTorch's pools go to one thread as
// soon as LibTorch is in the process.
std::atomic<bool> single_threaded{false};

// at::set_num_threads(1) and at::set_num_interop_threads(1), looked up in
// `scope` (the global one, or the TorchScript engine's library and what it
// loaded): LibTorch may be linked into the program (the trainer, tests) or
// loaded with the engine. Once per process; nothing where LibTorch is absent.
void OneTorchThread(void* scope) {
  using SetThreads = void (*)(int);
  const auto intra = reinterpret_cast<SetThreads>(::dlsym(scope, "_ZN2at15set_num_threadsEi"));
  const auto inter = reinterpret_cast<SetThreads>(::dlsym(scope, "_ZN2at23set_num_interop_threadsEi"));
  if (intra == nullptr || inter == nullptr) return;
  static std::once_flag once;
  std::call_once(once, [&] {
    try {
      intra(1);
      inter(1);  // throws once LibTorch's inter-op pool has started: then it stays as it is
    } catch (...) {
    }
  });
}

// The TorchScript engine is a library of its own (runtime/CMakeLists.txt:
// <bin>/../lib/symx/libsymx_torchscript.so), loaded on the first model that
// needs it, so that a process whose models all run natively never loads
// LibTorch (~0.75 s of start-up and ~150 MB, docs/performance.md).
using LoadTorchScript = TorchScriptModel* (*)(const std::string*, const std::string*, int, int, const std::string*);

struct TorchScriptEngine {
  LoadTorchScript load = nullptr;
  std::string error;  // why it could not be loaded
};

std::string TorchScriptEnginePath() {
  const std::string bin = ExecutableDir();
  return (std::filesystem::path(bin.empty() ? "." : bin) / ".." / "lib" / "symx" / "libsymx_torchscript.so")
      .lexically_normal()
      .string();
}

const TorchScriptEngine& Engine() {
  static const TorchScriptEngine engine = [] {
    TorchScriptEngine e;
    const std::string path = TorchScriptEnginePath();
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* error = ::dlerror();
      e.error = "cannot load LibTorch's TorchScript engine (" + OneLine(error ? error : path) + "): reinstall symx";
      return e;
    }
    e.load = reinterpret_cast<LoadTorchScript>(::dlsym(handle, "symx_load_torchscript_model"));
    if (e.load == nullptr) e.error = path + " has no symx_load_torchscript_model: reinstall symx";
    if (single_threaded) OneTorchThread(handle);
    return e;
  }();
  return engine;
}

std::unique_ptr<TorchScriptModel> LoadInterpreted(const std::string& path, const std::string& bytes, int obs_dim,
                                                  int act_dim, const std::string& task) {
  const TorchScriptEngine& engine = Engine();
  if (engine.load == nullptr) FailModel(path, engine.error);
  return std::unique_ptr<TorchScriptModel>(engine.load(&path, &bytes, obs_dim, act_dim, &task));
}

}  // namespace

void UseSingleThreadedTorch() {
  single_threaded = true;
  // the BLAS LibTorch and the native engine share (libblas.so.3)
  native_kernels::UseOneBlasThread();
  OneTorchThread(RTLD_DEFAULT);
}

ActorCriticModel::ActorCriticModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ActorCriticModel::~ActorCriticModel() = default;

std::unique_ptr<ActorCriticModel> ActorCriticModel::Load(const std::string& path, int obs_dim,
                                                         int act_dim, const std::string& task, ModelEngine engine,
                                                         Numerics numerics) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) FailModel(path, "model file not found");
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->obs_dim = obs_dim;
  impl->act_dim = act_dim;
  // every byte checked first: LibTorch's zip reader trusts offsets, and the
  // native engine reads the same entries
  const std::string bytes = ReadModelBytes(path);
  std::map<std::string, std::string> entries;
  const std::string problem = TorchScriptFileProblem(path, bytes, &entries);
  if (!problem.empty()) FailModel(path, problem);
  const char* forced = std::getenv("SYMX_MODEL_ENGINE");
  // LibTorch told to use its kernels for another instruction set (default: a scalar tanh) gives
  // other bits than the native engine, which repeats its AVX2 / AVX-512 kernels
  const char* capability = std::getenv("ATEN_CPU_CAPABILITY");
  const bool other_kernels = capability != nullptr && *capability != '\0' && std::string(capability) != "avx2" &&
                             std::string(capability) != "avx512";
  if (forced != nullptr && std::string(forced) == "torchscript") {
    impl->why_torchscript = "SYMX_MODEL_ENGINE=torchscript";
  } else if (other_kernels) {
    impl->why_torchscript = std::string("ATEN_CPU_CAPABILITY=") + capability +
                            ": LibTorch's kernels then differ from the native engine's";
  } else if (engine == ModelEngine::kTorchScript) {
    impl->why_torchscript = "the caller asked for TorchScript";
  } else {
    // a trainer's export runs on the native engine without LibTorch; anything
    // that does not fit it (another program, other shapes: the width error
    // comes from the TorchScript checks) goes on to LibTorch
    std::string why;
    try {
      if (const auto model = ReadTrainerExport(entries, &why)) {
        impl->native =
            NativeActorCritic::FromExport(*model, obs_dim, act_dim, numerics == Numerics::kFast, &why);
      }
    } catch (const std::exception& e) {  // (out of memory, say): LibTorch's checks decide instead
      impl->native.reset();
      why = std::string("the native engine's reader failed: ") + e.what();
    }
    impl->why_torchscript = impl->native ? "" : why;
  }
  entries.clear();
  if (!impl->native) impl->interpreted = LoadInterpreted(path, bytes, obs_dim, act_dim, task);
  std::unique_ptr<ActorCriticModel> model(new ActorCriticModel(std::move(impl)));
  if (model->impl_->native) {
    // the dummy batch the TorchScript checks run: finite numbers on zeros
    std::vector<float> dummy(2 * obs_dim, 0.0f), values(2), actions(2 * act_dim);
    model->Value(dummy.data(), 2, values.data());
    model->Act(dummy.data(), 2, actions.data());
  }
  return model;
}

void ActorCriticModel::Value(const float* obs, int64_t rows, float* values) const {
  if (!impl_->native) return impl_->interpreted->Value(obs, rows, values);
  if (rows <= 0) return CheckRows(impl_->path, "value", rows);
  impl_->native->Value(obs, rows, values);
  CheckFiniteOutputs(impl_->path, "value", values, rows);
}

void ActorCriticModel::Act(const float* obs, int64_t rows, float* actions) const {
  if (!impl_->native) return impl_->interpreted->Act(obs, rows, actions);
  if (rows <= 0) return CheckRows(impl_->path, "act", rows);
  impl_->native->Act(obs, rows, actions);
  CheckFiniteOutputs(impl_->path, "act", actions, rows * impl_->act_dim);
}

void ActorCriticModel::Q(const float* obs, const float* act, int64_t rows, float* q) const {
  if (!impl_->interpreted) FailModel(impl_->path, "model has no q(obs, act) method");
  impl_->interpreted->Q(obs, act, rows, q);
}

bool ActorCriticModel::has_q() const { return impl_->interpreted && impl_->interpreted->has_q(); }
const char* ActorCriticModel::engine() const { return impl_->native ? "native" : "torchscript"; }
const std::string& ActorCriticModel::engine_reason() const { return impl_->why_torchscript; }
Numerics ActorCriticModel::numerics() const {
  return impl_->native && impl_->native->fast_tanh() ? Numerics::kFast : Numerics::kExact;
}

const char* NumericsName(Numerics numerics) { return numerics == Numerics::kFast ? "fast" : "exact"; }

bool ParseNumerics(const std::string& text, Numerics* numerics) {
  if (text != "exact" && text != "fast") return false;
  *numerics = text == "fast" ? Numerics::kFast : Numerics::kExact;
  return true;
}

const std::string& ActorCriticModel::path() const { return impl_->path; }
int ActorCriticModel::obs_dim() const { return impl_->obs_dim; }
int ActorCriticModel::act_dim() const { return impl_->act_dim; }

}  // namespace symx
