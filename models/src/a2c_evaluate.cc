// A2CEnsemble::Evaluate: the deterministic policy (its mean, clipped to the
// action bounds) of every model on fresh episodes, all models' envs in one batch.
#include <ATen/ATen.h>
#include <c10/core/InferenceMode.h>

#include <algorithm>

#include "a2c_impl.h"
#include "symx/envs/episode_runner.h"

namespace symx {

std::vector<double> A2CEnsemble::Evaluate(int episodes, std::vector<double>* mean_return) const {
  const Impl& s = *impl_;
  std::vector<double> success(s.M, 0.0);
  if (mean_return) mean_return->assign(s.M, 0.0);
  if (episodes <= 0) return success;
  c10::InferenceMode guard;
  const int B = episodes, obs_dim = s.obs_dim, act_dim = s.act_dim;
  const std::unique_ptr<TaskBatch> env = s.task->MakeBatch(s.M * B);
  s.CheckFinite();
  for (int m = 0; m < s.M; ++m) {
    for (int k = 0; k < B; ++k) env->ResetTraining(m * B + k, s.seeds[m], kEvalEpisodeBase + k);
  }
  std::vector<float> x(static_cast<size_t>(s.M) * B * obs_dim);
  at::Tensor xt = at::from_blob(x.data(), {s.M, B, obs_dim}, at::kFloat);
  auto act = [&](int, const LiveSlots&, float* actions) {
    for (int m = 0; m < s.M; ++m) {
      s.NormalizeRows(m, env->observations() + m * B * obs_dim, x.data() + m * B * obs_dim, B);
    }
    at::Tensor mu = Forward(s.pa, xt).contiguous();
    const float* mud = mu.data_ptr<float>();
    const size_t count = static_cast<size_t>(s.M) * B * act_dim;
    for (size_t i = 0; i < count; ++i) {
      actions[i] = std::clamp(mud[i], s.action_low[i % act_dim], s.action_high[i % act_dim]);
    }
  };
  // the episode loop and the success of symx run (envs/episode_runner.h)
  const std::vector<EpisodeTally> tallies = PlayEpisodes(*env, s.task->spec(), act);
  for (int m = 0; m < s.M; ++m) {
    int hits = 0;
    double total = 0.0;
    for (int k = 0; k < B; ++k) {
      hits += tallies[m * B + k].success ? 1 : 0;
      total += tallies[m * B + k].episode_return;
    }
    success[m] = static_cast<double>(hits) / B;
    if (mean_return) (*mean_return)[m] = total / B;
  }
  return success;
}

}  // namespace symx
