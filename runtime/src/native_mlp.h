// The models symx's trainer exports (models/src/a2c_export.cc: observation
// normalisation in double, then two tanh layers and a linear head for the
// actor and for the critic), evaluated without the TorchScript interpreter:
// the same BLAS sgemm calls with the same arguments that LibTorch makes, the
// same Sleef tanh (its AVX-512 build where the CPU has it: bit for bit the
// AVX2 one LibTorch calls, over all 2^32 floats) and the same double
// arithmetic. ActorCriticModel uses it for files whose TorchScript code is the
// trainer's own (trainer_export.h), read without LibTorch; anything else (an
// unknown module, no BLAS or Sleef, a CPU without AVX2) stays on TorchScript.
// tests/native_model_test.cc checks it against the TorchScript methods bit for
// bit. The speed-up is the tanh: LibTorch's per-call overhead is small beside
// Sleef's AVX2 tanh on batches of 100-300 rows (docs/performance.md).
// Internal to runtime/; no LibTorch here.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace symx {

struct TrainerExport;

// One tanh-tanh-linear network, weights [in, out] row-major as exported.
struct NativeLayerStack {
  int in = 0, hidden = 0, out = 0;
  std::vector<float> w1, b1, w2, b2, w3, b3;
};

class NativeActorCritic {
 public:
  // The native form of a trainer's export, or null (with the reason in *why)
  // when its shapes do not fit obs_dim inputs and act_dim actions, or the
  // BLAS or Sleef entry points LibTorch uses cannot be found. fast_tanh:
  // Eigen's tanh instead of LibTorch's (native_kernels::FastTanh; other bits).
  static std::unique_ptr<NativeActorCritic> FromExport(const TrainerExport& model, int obs_dim, int act_dim,
                                                       bool fast_tanh, std::string* why);

  // rows x obs_dim in; values[rows] or actions[rows x act_dim] out. Thread-safe
  // (scratch memory is per thread). No NaN check: the caller makes it.
  void Value(const float* obs, int64_t rows, float* values) const;
  void Act(const float* obs, int64_t rows, float* actions) const;
  bool fast_tanh() const { return fast_tanh_; }

 private:
  NativeActorCritic() = default;
  void Forward(const NativeLayerStack& net, const float* obs, int64_t rows, float* out) const;

  int obs_dim_ = 0;
  bool normalize_ = false;
  bool fast_tanh_ = false;
  double clip_ = 0;
  std::vector<double> mean_, scale_;  // scale = sqrt(var + epsilon), as the module computes it
  NativeLayerStack actor_, critic_;
};

}  // namespace symx
