// One A2C update: a rollout, SB3's compute_returns_and_advantage (GAE), the
// loss gradients at the networks' outputs, backpropagation by hand, per-model
// gradient clipping and RMSprop (fused into one pass on the native engine:
// fused_rmsprop.h, after the gradient norms without their squares' tensor:
// grad_norm.h; else whole-tensor operations).
#include <ATen/ATen.h>
#include <ATen/Parallel.h>

#include <cmath>

#include "a2c_impl.h"
#include "fused_rmsprop.h"
#include "grad_norm.h"

namespace symx {

void A2CEnsemble::Impl::CollectAndTrain() {
  // log_std as the rollout samples with it (the parameters do not change until the update)
  at::Tensor ls = params.narrow(1, log_std, act_dim).contiguous();
  const float* ls_data = ls.data_ptr<float>();
  CollectRollout(ls_data);
  ComputeAdvantages();
  OutputGradients(ls_data);
  ApplyGradients();
}

// compute_returns_and_advantage(last_values = V(new_obs), dones)
void A2CEnsemble::Impl::ComputeAdvantages() {
  at::Tensor last_v = Forward(pc, ObsTensor(cur_obs)).contiguous();
  const float* lvd = last_v.data_ptr<float>();
  for (int m = 0; m < M; ++m) {
    for (int e = 0; e < E; ++e) {
      double last_gae = 0.0;
      for (int t = T - 1; t >= 0; --t) {
        double next_non_terminal, next_value;
        if (t == T - 1) {
          next_non_terminal = 1.0 - last_starts[Slot(m, e)];
          next_value = lvd[Slot(m, e)];
        } else {
          const size_t kn = StepIndex(m, t + 1, e);
          next_non_terminal = 1.0 - starts[kn];
          next_value = values[kn];
        }
        const size_t k = StepIndex(m, t, e);
        const double delta = rewards[k] + hp.gamma * next_value * next_non_terminal - values[k];
        last_gae = delta + hp.gamma * hp.gae_lambda * next_non_terminal * last_gae;
        advantages[k] = last_gae;
        returns[k] = last_gae + values[k];
      }
    }
  }
}

// loss gradients at the outputs into dMU, dV and the log_std gradient:
//   policy: -(1/N) sum adv * logp;  value: vf_coef * (1/N) sum (ret - v)^2;
//   entropy: ent_coef * -(mean entropy)
void A2CEnsemble::Impl::OutputGradients(const float* log_std_data) {
  const float* Ad = A.data_ptr<float>();
  const float* MUd = MU.data_ptr<float>();
  const float* Vd = V.data_ptr<float>();
  float* dmu = dMU.data_ptr<float>();
  float* dv = dV.data_ptr<float>();
  std::vector<float> dls(static_cast<size_t>(M) * act_dim, 0.0f);
  const double inv_n = 1.0 / N;
  for (int m = 0; m < M; ++m) {
    std::vector<double> inv_var(act_dim), acc(act_dim);
    for (int j = 0; j < act_dim; ++j) {
      inv_var[j] = std::exp(-2.0 * static_cast<double>(log_std_data[m * act_dim + j]));
      acc[j] = 0.0;
    }
    for (int t = 0; t < T; ++t) {
      for (int e = 0; e < E; ++e) {
        const size_t row = Row(m, t, e);
        const size_t k = StepIndex(m, t, e);
        const double adv = advantages[k];
        for (int j = 0; j < act_dim; ++j) {
          const double diff = static_cast<double>(Ad[row * act_dim + j]) - MUd[row * act_dim + j];
          dmu[row * act_dim + j] = static_cast<float>(-adv * inv_n * diff * inv_var[j]);
          acc[j] += adv * (diff * diff * inv_var[j] - 1.0);
        }
        dv[row] = static_cast<float>(hp.vf_coef * 2.0 * inv_n * (Vd[row] - returns[k]));
      }
    }
    for (int j = 0; j < act_dim; ++j) {
      dls[m * act_dim + j] = static_cast<float>(-inv_n * acc[j] - hp.ent_coef);
    }
  }
  g_log_std.copy_(at::from_blob(dls.data(), {M, act_dim}, at::kFloat));
}

// backpropagation, clip_grad_norm_(max_grad_norm) per model, then RMSprop
void A2CEnsemble::Impl::ApplyGradients() {
  BackwardInto(pa, ga, X, H1a, H2a, dMU);
  BackwardInto(pc, gc, X, H1c, H2c, dV);
  const RmspropStep step{hp.max_grad_norm, hp.rms_alpha, hp.rms_eps, hp.learning_rate};
  const bool one_thread = at::get_num_threads() == 1;  // ATen's loops and reductions split on more
  const FusedRmsprop* fused = native && one_thread ? FusedRmsprop::ForThisLibTorch() : nullptr;
  at::Tensor norm;  // LibTorch's grads.mul(grads).sum(1, true).sqrt_(), where grad_norm.h cannot give its bits
  const float* norms = nullptr;
  if (fused != nullptr && P >= 8 && GradNormsAgreeWithLibTorch()) {
    grad_norms.resize(static_cast<std::size_t>(M));
    GradNorms(grads.data_ptr<float>(), M, P, grad_norms.data());
    norms = grad_norms.data();
  } else {
    norm = grads.mul(grads).sum(1, true).sqrt_().contiguous();
    norms = norm.data_ptr<float>();
  }
  if (fused != nullptr) {
    fused->Apply(norms, grads.data_ptr<float>(), square_avg.data_ptr<float>(), params.data_ptr<float>(), M, P, step);
  } else {
    ClipAndRmspropOps(grads, square_avg, params, norm, step);
  }
  ++update_count;
}

}  // namespace symx
