// A TorchScript actor-critic (contract 1 of docs/models.md): methods
//   value(obs: Tensor[B, obs_dim] float32) -> Tensor[B]
//   act(obs: Tensor[B, obs_dim] float32)   -> Tensor[B, act_dim]
// and optionally (methods without a value function: SAC, TD3, DDPG)
//   q(obs: Tensor[B, obs_dim], act: Tensor[B, act_dim]) -> Tensor[B]
// (the action in the task's units; the minimum of twin critics where there are two).
// Observation normalisation, if any, lives inside the module. LibTorch stays
// behind this header (pimpl) so that users of the class do not pay for its
// headers.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

namespace symx {

class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// kAuto: a model exported by symx's trainer runs without the TorchScript
// interpreter where that gives the same bits (docs/performance.md); the
// environment variable SYMX_MODEL_ENGINE=torchscript turns that off.
enum class ModelEngine { kAuto, kTorchScript };

// The tanh the native engine computes (a run config's `numerics`,
// docs/performance.md): kExact is LibTorch's own (Sleef's 1-ulp tanh), so the
// two engines give the same bits; kFast is Eigen 3.4's vectorised tanh, at most
// 5 ulp (2.9e-7 relative) off, which makes a critic row about twice as fast but
// other bits than LibTorch's. A model on TorchScript computes LibTorch's tanh
// whatever is asked.
enum class Numerics { kExact, kFast };
const char* NumericsName(Numerics numerics);  // "exact" or "fast"
// false for any text but "exact" and "fast"
bool ParseNumerics(const std::string& text, Numerics* numerics);

class ActorCriticModel {
 public:
  // Loads and checks the file once: it exists, is a well-formed TorchScript
  // archive (checked before LibTorch reads it), has value(obs) and act(obs),
  // takes `task`'s obs_dim inputs, and both give the right shapes and finite
  // numbers on a dummy batch (q too, where the module has one). Throws ModelError "path: what is wrong: the fix",
  // one line, without LibTorch's backtraces.
  static std::unique_ptr<ActorCriticModel> Load(const std::string& path, int obs_dim, int act_dim,
                                                const std::string& task = "widowx_reach",
                                                ModelEngine engine = ModelEngine::kAuto,
                                                Numerics numerics = Numerics::kExact);
  ~ActorCriticModel();

  // obs: rows x obs_dim row-major. Throws ModelError if the output is NaN/Inf.
  void Value(const float* obs, int64_t rows, float* values) const;
  void Act(const float* obs, int64_t rows, float* actions) const;
  // Q(obs, act) per row; act: rows x act_dim. Only where has_q().
  void Q(const float* obs, const float* act, int64_t rows, float* q) const;
  bool has_q() const;
  // "native" or "torchscript": which engine computes Value and Act
  const char* engine() const;
  // Why TorchScript computes them (one line, e.g. "SYMX_MODEL_ENGINE=torchscript"
  // or the buffer the native engine did not find); empty on "native".
  const std::string& engine_reason() const;
  // what Value and Act compute: kFast only on the native engine, and only where asked
  Numerics numerics() const;

  const std::string& path() const;
  int obs_dim() const;
  int act_dim() const;

 private:
  struct Impl;
  explicit ActorCriticModel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// LibTorch's own thread pools: symx parallelises across jobs instead, so each
// model call runs on the calling thread. Call once at start-up.
void UseSingleThreadedTorch();

}  // namespace symx
