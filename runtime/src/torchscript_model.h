// The TorchScript engine of ActorCriticModel: LibTorch's interpreter on a
// module, for every model that is not a trainer's export (or when asked for).
// torchscript_model.cc, the only runtime file with LibTorch behind it, is a
// library of its own (libsymx_torchscript.so), which model.cc loads with
// dlopen when a model first needs it. Internal to runtime/; no LibTorch here.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace symx {

class TorchScriptModel {
 public:
  virtual ~TorchScriptModel() = default;
  // Output shapes and finite numbers are checked (ModelError otherwise).
  virtual void Value(const float* obs, int64_t rows, float* values) = 0;
  virtual void Act(const float* obs, int64_t rows, float* actions) = 0;
  virtual void Q(const float* obs, const float* act, int64_t rows, float* q) = 0;
  virtual bool has_q() const = 0;
};

}  // namespace symx

// The library's one entry point. `bytes`: the file's contents, already
// accepted by TorchScriptFileProblem. Loads the module and checks its methods,
// their signatures, its input width and a dummy batch; throws ModelError
// "path: what is wrong: the fix". The caller owns the result.
extern "C" symx::TorchScriptModel* symx_load_torchscript_model(const std::string* path, const std::string* bytes,
                                                                int obs_dim, int act_dim, const std::string* task);
