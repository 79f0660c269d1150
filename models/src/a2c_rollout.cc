// Collecting one A2C rollout: plain C++ over contiguous arrays for the
// environment side (stepping, VecNormalize, time-limit bootstrapping), in
// SB3's order of operations; one batched forward per step for the networks.
#include <ATen/ATen.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "a2c_impl.h"

namespace symx {

void A2CEnsemble::Impl::ResetAllEnvs() {
  for (int m = 0; m < M; ++m) {
    for (int e = 0; e < E; ++e) env->ResetTraining(Slot(m, e), seeds[m], next_episode[m]++);
  }
  const float* obs = env->observations();
  for (int m = 0; m < M; ++m) {
    const float* o = obs + Slot(m, 0) * obs_dim;
    if (hp.normalize_obs) obs_rms[m].Update(o, E, obs_dim);
    NormalizeRows(m, o, cur_obs.data() + Slot(m, 0) * obs_dim, E);
  }
  std::fill(ret.begin(), ret.end(), 0.0);
  std::fill(last_starts.begin(), last_starts.end(), 1);
  for (int s = 0; s < M * E; ++s) ep_return[s] = 0.0;
}

at::Tensor A2CEnsemble::Impl::ObsTensor(std::vector<float>& buffer) const {
  return at::from_blob(buffer.data(), {M, E, obs_dim}, at::kFloat);
}

void A2CEnsemble::Impl::CollectRollout(const float* log_std_data) {
  // std of the policy, fixed during the rollout
  std::vector<float> stddev(M * act_dim);
  for (int i = 0; i < M * act_dim; ++i) stddev[i] = std::exp(log_std_data[i]);
  for (int t = 0; t < T; ++t) {
    ForwardStep(t);
    SampleActions(t, stddev);
    env->Step(env_actions.data(), raw_rewards.data());
    std::vector<float> terminal_raw;
    const bool any_done = FinishEpisodes(terminal_raw);
    NormalizeStep(t, terminal_raw);
    if (any_done) BootstrapTruncated(t);
    StoreStep(t);
  }
}

// _last_obs into the buffer, then one forward of actor and critic
void A2CEnsemble::Impl::ForwardStep(int t) {
  float* Xd = X.data_ptr<float>();
  for (int m = 0; m < M; ++m) {
    std::memcpy(Xd + Row(m, t, 0) * obs_dim, cur_obs.data() + Slot(m, 0) * obs_dim,
                sizeof(float) * E * obs_dim);
  }
  at::Tensor xt = X.narrow(1, t * E, E);
  at::Tensor h1a = H1a.narrow(1, t * E, E), h2a = H2a.narrow(1, t * E, E), mu = MU.narrow(1, t * E, E);
  at::Tensor h1c = H1c.narrow(1, t * E, E), h2c = H2c.narrow(1, t * E, E), v = V.narrow(1, t * E, E);
  ForwardInto(pa, xt, h1a, h2a, mu);
  ForwardInto(pc, xt, h1c, h2c, v);
}

// sample (unclipped action stored), clip for the env
void A2CEnsemble::Impl::SampleActions(int t, const std::vector<float>& stddev) {
  float* Ad = A.data_ptr<float>();
  const float* MUd = MU.data_ptr<float>();
  for (int m = 0; m < M; ++m) {
    for (int e = 0; e < E; ++e) {
      const size_t row = Row(m, t, e);
      float* a = Ad + row * act_dim;
      const float* mean = MUd + row * act_dim;
      float* clipped = env_actions.data() + Slot(m, e) * act_dim;
      for (int j = 0; j < act_dim; ++j) {
        a[j] = mean[j] + stddev[m * act_dim + j] * static_cast<float>(noise[m].Next());
        if (!std::isfinite(a[j])) Diverged(m, "a sampled action is not finite");
        clipped[j] = std::clamp(a[j], action_low[j], action_high[j]);
      }
    }
  }
}

// Episode bookkeeping after a step; a finished env keeps its raw terminal obs
// in `terminal_raw` (sized on the first one), then resets. Whether any finished.
bool A2CEnsemble::Impl::FinishEpisodes(std::vector<float>& terminal_raw) {
  bool any_done = false;
  for (int m = 0; m < M; ++m) {
    for (int e = 0; e < E; ++e) {
      const int s = Slot(m, e);
      ep_return[s] += raw_rewards[s];
      dones[s] = env->done(s) ? 1 : 0;
      if (!dones[s]) continue;
      truncated[s] = env->truncated(s) ? 1 : 0;
      if (!any_done) terminal_raw.assign(static_cast<size_t>(M) * E * obs_dim, 0.0f);
      any_done = true;
      std::memcpy(terminal_raw.data() + s * obs_dim, env->observations() + s * obs_dim, sizeof(float) * obs_dim);
      records[m].push_back({static_cast<float>(ep_return[s]), env->Success(s)});
      ep_return[s] = 0.0;
      env->ResetTraining(s, seeds[m], next_episode[m]++);
    }
  }
  return any_done;
}

// VecNormalize.step_wait(), in its order
void A2CEnsemble::Impl::NormalizeStep(int t, const std::vector<float>& terminal_raw) {
  const float* obs = env->observations();
  for (int m = 0; m < M; ++m) {
    const int s0 = Slot(m, 0);
    if (hp.normalize_obs) obs_rms[m].Update(obs + s0 * obs_dim, E, obs_dim);
    NormalizeRows(m, obs + s0 * obs_dim, cur_obs.data() + s0 * obs_dim, E);
    double* r = &ret[s0];
    if (hp.normalize_reward) {
      for (int e = 0; e < E; ++e) r[e] = r[e] * hp.gamma + raw_rewards[s0 + e];
      ret_rms[m].Update(r, E, 1);
    }
    const double scale = std::sqrt(ret_rms[m].var[0] + hp.norm_epsilon);
    for (int e = 0; e < E; ++e) {
      double rn = raw_rewards[s0 + e];
      if (hp.normalize_reward) rn = std::clamp(rn / scale, -hp.clip_reward, hp.clip_reward);
      rewards[StepIndex(m, t, e)] = rn;
      if (dones[s0 + e]) {
        NormalizeRows(m, terminal_raw.data() + (s0 + e) * obs_dim, term_obs.data() + (s0 + e) * obs_dim, 1);
        r[e] = 0.0;
      }
    }
  }
}

// time-limit truncation: r += gamma * V(terminal obs); a terminal state (the
// task says the episode ended for good) bootstraps nothing
void A2CEnsemble::Impl::BootstrapTruncated(int t) {
  at::Tensor vt = Forward(pc, ObsTensor(term_obs)).contiguous();
  const float* vtd = vt.data_ptr<float>();
  for (int s = 0; s < M * E; ++s) {
    if (dones[s] && truncated[s]) {
      const int m = s / E, e = s % E;
      rewards[StepIndex(m, t, e)] += hp.gamma * vtd[s];
    }
  }
}

// the step's episode starts and values into the rollout
void A2CEnsemble::Impl::StoreStep(int t) {
  const float* Vd = V.data_ptr<float>();
  for (int m = 0; m < M; ++m) {
    for (int e = 0; e < E; ++e) {
      const size_t k = StepIndex(m, t, e);
      starts[k] = last_starts[Slot(m, e)];
      values[k] = Vd[Row(m, t, e)];
    }
  }
  for (int s = 0; s < M * E; ++s) last_starts[s] = dones[s];
}

}  // namespace symx
