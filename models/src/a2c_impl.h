// The state of an A2CEnsemble (its pimpl), shared by the files that make it:
//   a2c.cc          construction, the public accessors, divergence checks
//   a2c_rollout.cc  collecting a rollout (stepping, VecNormalize, time-limit bootstrapping)
//   a2c_update.cc   GAE, the loss gradients, clipping and RMSprop
//   a2c_evaluate.cc the deterministic evaluation
//   a2c_export.cc   the TorchScript export
// The rollout's activations are kept and reused for the update: the
// parameters do not change between collecting a rollout and training on it,
// so SB3's evaluate_actions() would recompute exactly these numbers.
#pragma once

#include <ATen/core/Tensor.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "batched_mlp.h"
#include "normal_stream.h"
#include "running_mean_std.h"
#include "symx/envs/task.h"
#include "symx/models/a2c.h"

namespace symx {

struct A2CEnsemble::Impl {
  std::vector<uint64_t> seeds;
  A2CHyperParams hp;
  std::shared_ptr<const Task> task;
  int obs_dim = 0, act_dim = 0;                 // the task's sizes
  std::vector<float> action_low, action_high;   // its action bounds (the env clips to them too)
  int M = 0;       // models
  int E = 0;       // envs per model
  int T = 0;       // steps per rollout
  int N = 0;       // samples per update per model (E * T)
  int P = 0;       // parameters per model
  MlpLayout actor, critic;
  int log_std = 0;  // offset of log_std (act_dim numbers)
  bool native = false;  // batched_mlp's native kernels (same bits as LibTorch's ops)
  bool fast_tanh = false;  // Eigen's tanh on them (numerics: fast)
  std::string why_not_native;  // NativeTrainingKernels' reason when native is false

  at::Tensor params, grads, square_avg;  // [M, P]
  MlpViews pa, pc, ga, gc;               // views of params / grads
  at::Tensor g_log_std;                  // [M, act_dim] view of grads

  // rollout buffers, rows ordered (step, env) per model
  at::Tensor X, H1a, H2a, MU, A, H1c, H2c, V;  // [M, N, *]
  at::Tensor dMU, dV;                          // [M, N, act_dim], [M, N, 1]

  std::unique_ptr<TaskBatch> env;  // M * E slots, model m owns [m*E, (m+1)*E)
  std::vector<NormalStream> noise;
  std::vector<RunningMeanStd> obs_rms, ret_rms;
  std::vector<double> ret;             // [M*E] discounted returns (VecNormalize.returns)
  std::vector<float> cur_obs;          // [M*E*obs_dim] normalised _last_obs
  std::vector<float> term_obs;         // [M*E*obs_dim] normalised terminal obs
  std::vector<uint8_t> last_starts;    // [M*E] _last_episode_starts
  std::vector<uint64_t> next_episode;  // per model
  std::vector<double> ep_return;       // [M*E] running episode
  std::vector<std::vector<EpisodeRecord>> records;

  // per-update scratch
  std::vector<float> env_actions, raw_rewards;
  std::vector<double> rewards, values, advantages, returns;  // [M][T][E]
  std::vector<uint8_t> starts;                                // [M][T][E]
  std::vector<uint8_t> dones;                                 // [M*E]
  std::vector<uint8_t> truncated;                             // [M*E] done by the time limit

  int64_t update_count = 0;
  std::vector<float> grad_norms;       // [M] each model's gradient norm (grad_norm.h), reused

  int Slot(int m, int e) const { return m * E + e; }
  // index of (model, step, env) in the [M][T][E] arrays
  size_t StepIndex(int m, int t, int e) const { return (static_cast<size_t>(m) * T + t) * E + e; }
  // row of (model, step, env) in the [M, N, *] rollout buffers
  size_t Row(int m, int t, int e) const { return static_cast<size_t>(m) * N + t * E + e; }

  // a2c.cc
  void Allocate();  // tensors and buffers for the sizes set
  void InitWeights();
  void NormalizeRows(int m, const float* raw, float* out, int rows) const;
  at::Tensor ModelRow(int m) const;
  [[noreturn]] void Diverged(int m, const char* what) const;
  void CheckFinite() const;  // else Diverged names the first model that is not
  void CheckModel(int m) const;

  // a2c_rollout.cc
  void ResetAllEnvs();  // VecNormalize.reset(): every env starts, obs_rms sees the reset batch
  void CollectRollout(const float* log_std_data);
  void ForwardStep(int t);
  void SampleActions(int t, const std::vector<float>& stddev);
  bool FinishEpisodes(std::vector<float>& terminal_raw);
  void NormalizeStep(int t, const std::vector<float>& terminal_raw);
  void BootstrapTruncated(int t);
  void StoreStep(int t);
  at::Tensor ObsTensor(std::vector<float>& buffer) const;

  // a2c_update.cc
  void CollectAndTrain();  // one A2C update
  void ComputeAdvantages();
  void OutputGradients(const float* log_std_data);
  void ApplyGradients();
};

}  // namespace symx
