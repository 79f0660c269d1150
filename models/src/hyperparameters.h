// The A2C hyperparameters' one schema (runtime/config_schema.h): it drives the
// training config's `hyperparameters:` reader, the sidecar's "hyperparameters"
// JSON (and through it the training run key) and the table in docs/models.md
// (`symx train --schema`). The constants are SB3 A2C settings symx does not
// let a config change; they are written so that a sidecar says everything.
#pragma once

#include <fmt/format.h>

#include "symx/models/a2c.h"
#include "symx/common/config_schema.h"

namespace symx {

// low, high: the task's action bounds (the sidecar's "action_clip")
template <typename Archive>
void VisitHyperParams(Archive& a, A2CHyperParams& p, float low = -1.0f, float high = 1.0f) {
  static const JsonAs<int> kNetArch{"net_arch", [](const int& h) {
                                      return fmt::format("{{\"pi\": [{}, {}], \"vf\": [{}, {}]}}", h, h, h, h);
                                    }};
  a.Constant("algorithm", "\"A2C\"", "");
  a.Field("n_envs", p.n_envs, Within<int>(1, 4096, "an env count from 1 to 4096"),
          "environments per model, stepped together");
  a.Field("n_steps", p.n_steps, Within<int>(1, 4096, "a rollout length from 1 to 4096"),
          "steps per environment between updates");
  a.Field("learning_rate", p.learning_rate, Within<double>(1e-12, 1.0, "a learning rate in (0, 1]"),
          "RMSprop step size (constant)");
  a.Constant("lr_schedule", "\"constant\"", "");
  a.Field("gamma", p.gamma, Within<double>(0.0, 1.0, "a discount in [0, 1]"), "discount");
  a.Field("gae_lambda", p.gae_lambda, Within<double>(0.0, 1.0, "a value in [0, 1]"),
          "GAE lambda (1: n-step returns)");
  a.Field("vf_coef", p.vf_coef, Within<double>(0.0, 1e6, "a coefficient >= 0"), "value loss weight");
  a.Field("ent_coef", p.ent_coef, Within<double>(-1e6, 1e6, "a finite coefficient"), "entropy bonus weight");
  a.Field("max_grad_norm", p.max_grad_norm, Within<double>(0.0, 1e12, "a norm in (0, 1e12]"),
          "gradient clipping norm (> 0)");
  a.Constant("optimizer", "\"RMSprop\"", "");
  a.Field("rms_alpha", p.rms_alpha, Within<double>(0.0, 1.0, "a value in [0, 1]"), "RMSprop smoothing");
  a.Field("rms_eps", p.rms_eps, Within<double>(1e-20, 1.0, "a value in (0, 1]"), "RMSprop epsilon");
  a.Constant("normalize_advantage", "false", "");
  a.Field("hidden", p.hidden, Within<int>(1, 4096, "a layer width from 1 to 4096"),
          "width of the two tanh layers of actor and critic", &kNetArch);
  a.Constant("activation", "\"tanh\"", "");
  a.Constant("ortho_init", "true", "");
  a.Field("log_std_init", p.log_std_init, Within<double>(-20.0, 20.0, "a value in [-20, 20]"),
          "initial log standard deviation of the actions");
  a.Field("normalize_obs", p.normalize_obs, AnyValue(), "running mean/std of the observations");
  a.Field("normalize_reward", p.normalize_reward, AnyValue(), "running std of the discounted return");
  a.Field("clip_obs", p.clip_obs, Within<double>(1e-6, 1e12, "a positive clip"), "normalised observation clip");
  a.Field("clip_reward", p.clip_reward, Within<double>(1e-6, 1e12, "a positive clip"), "normalised reward clip");
  a.Field("norm_epsilon", p.norm_epsilon, Within<double>(0.0, 1.0, "a value in [0, 1]"),
          "epsilon of the normalisations");
  a.Constant("action_clip", fmt::format("[{}, {}]", low, high), "");
}

}  // namespace symx
