// A2C for any task of the registry (envs/task.h), with Stable-Baselines3's A2C semantics
// (see docs/models.md), trained as a batched ensemble: M models, each with
// its own weights, RMSprop state, environments, VecNormalize statistics and
// random streams, stepped in lockstep so that every network operation is one
// LibTorch call for all M models. A seed trained inside an ensemble gives the
// same model (to float tolerance) as the same seed trained alone.
//
// LibTorch stays behind this header (pimpl). An A2CEnsemble is not
// thread-safe; to use several cores, train one ensemble per thread.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "symx/envs/task.h"
#include "symx/envs/widowx_reach.h"

namespace symx {

// Stable-Baselines3 A2C defaults (rl_reach's A2C settings), VecNormalize on.
struct A2CHyperParams {
  int n_envs = 8;
  int n_steps = 5;
  double learning_rate = 7e-4;  // constant
  double gamma = 0.99;
  double gae_lambda = 1.0;
  double vf_coef = 0.5;
  double ent_coef = 0.0;
  double max_grad_norm = 0.5;
  double rms_alpha = 0.99;
  double rms_eps = 1e-5;
  int hidden = 64;  // two tanh layers of this width, actor and critic apart
  double log_std_init = 0.0;
  bool normalize_obs = true;
  bool normalize_reward = true;
  double clip_obs = 10.0;
  double clip_reward = 10.0;
  double norm_epsilon = 1e-8;
};

// One finished training episode.
struct EpisodeRecord {
  float raw_return = 0.0f;  // sum of the environment's (unnormalised) rewards
  bool success = false;     // by the task's definition (TaskBatch::Success)
};

class A2CEnsemble {
 public:
  // One model per seed. The seed drives the initial weights, the action
  // noise and the training episodes (ResetTraining(env, seed, episode): never
  // the episodes that symx run evaluates on). Throws std::invalid_argument
  // for sizes < 1 or max_grad_norm <= 0.
  // fast_tanh: the networks' tanh is Eigen's (a training config's `numerics:
  // fast`, docs/performance.md): other bits than LibTorch's, and only on the
  // native engine (std::invalid_argument naming why it cannot run).
  A2CEnsemble(std::vector<uint64_t> seeds, const A2CHyperParams& hp, std::shared_ptr<const Task> task,
              bool fast_tanh = false);
  // widowx_reach with these options
  A2CEnsemble(std::vector<uint64_t> seeds, const A2CHyperParams& hp,
              const WidowXReachOptions& env_options);
  ~A2CEnsemble();
  A2CEnsemble(const A2CEnsemble&) = delete;
  A2CEnsemble& operator=(const A2CEnsemble&) = delete;

  // Runs `updates` A2C updates; each is n_envs * n_steps environment steps per
  // model. `progress`, if set, is called after every update with the number of
  // updates done so far in this call. Throws std::runtime_error naming the
  // seed and update if a model diverges (a non-finite action or parameter).
  void Train(int64_t updates, const std::function<void(int64_t)>& progress = {});

  int num_models() const;
  uint64_t seed(int model) const;
  const A2CHyperParams& hyperparams() const;
  const Task& task() const;
  int64_t steps_per_model() const;  // environment steps done so far, per model
  int64_t updates() const;
  int num_parameters() const;  // per model
  // "native" (LibTorch's own BLAS and Sleef kernels called directly: the same
  // bits, faster) or "libtorch" (its ops; SYMX_TRAIN_ENGINE=libtorch, or the
  // kernels are not in this process), chosen at construction.
  const char* engine() const;
  // Why the "libtorch" engine runs (e.g. "SYMX_TRAIN_ENGINE=libtorch"); empty on "native".
  const std::string& engine_reason() const;
  bool fast_tanh() const;  // as constructed

  // Finished training episodes of a model, in order.
  const std::vector<EpisodeRecord>& episodes(int model) const;

  // The in-memory networks on raw observations (rows x obs_dim), normalised
  // with the model's current statistics: V(o) (rows) and the policy mean
  // (rows x act_dim, unclipped).
  std::vector<float> Value(int model, const float* raw_obs, int rows) const;
  std::vector<float> ActMean(int model, const float* raw_obs, int rows) const;
  // The same networks on observations that are already normalised.
  std::vector<float> ValueNormalized(int model, const float* obs, int rows) const;
  std::vector<float> ActMeanNormalized(int model, const float* obs, int rows) const;
  // Normalises raw observations with the model's current statistics.
  std::vector<float> NormalizeObs(int model, const float* raw_obs, int rows) const;

  // All of a model's trainable numbers, flat (actor then critic, log_std
  // included), and its observation statistics (mean then var, obs_dim each).
  std::vector<float> Parameters(int model) const;
  std::vector<double> ObsStatistics(int model) const;

  // Deterministic evaluation (policy mean, clipped to the action bounds),
  // frozen statistics, on `episodes` fresh episodes per model (training-stream
  // episode indices from kEvalEpisodeBase on, never trained on). Returns, per
  // model, the fraction of successful episodes by the task's definition (the
  // one symx run counts; widowx_reach: EE within 50 mm of the goal after some
  // step), and (if mean_return is set) the mean raw return.
  std::vector<double> Evaluate(int episodes, std::vector<double>* mean_return = nullptr) const;
  static constexpr uint64_t kEvalEpisodeBase = 1ULL << 40;

  // Writes model `model` as a TorchScript file (contract 1: value(obs) -> [B],
  // act(obs) -> [B, act_dim] on raw observations; normalisation inside). Atomic.
  void Export(int model, const std::string& path) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace symx
