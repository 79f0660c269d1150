// A2C (Stable-Baselines3 semantics) as a batched ensemble in LibTorch.
//
// Layout: every model's trainable numbers are one row of a flat [M, P]
// tensor; the layers are strided views of it, so a layer of all M models is
// one bmm/baddbmm. Gradients are computed by hand (the networks are two tanh
// layers and a linear head, so backpropagation is a handful of bmm calls) into
// a flat [M, P] gradient tensor of the same layout; per-model clipping and
// RMSprop are then a few whole-tensor operations. The rollout's activations
// are kept and reused for the update: the parameters do not change between
// collecting a rollout and training on it, so SB3's evaluate_actions() would
// recompute exactly these numbers.
//
// The environment side (stepping, VecNormalize, time-limit bootstrapping,
// GAE) is plain C++ over contiguous arrays, in SB3's order of operations.
#include "symx/models/a2c.h"

#include <ATen/ATen.h>
#include <c10/core/InferenceMode.h>
#include <torch/script.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "symx/envs/seeding.h"
#include "symx/envs/widowx_task.h"
#include "symx/runtime/atomic_file.h"

namespace symx {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Independent streams of one model seed: 1 = initial weights, 2 = action noise.
uint64_t StreamSeed(uint64_t seed, uint64_t stream) {
  SplitMix64 mix(seed * 0x9E3779B97F4A7C15ULL + stream * 0xC2B2AE3D27D4EB4FULL + 0x165667B19E3779F9ULL);
  mix.Next();
  return mix.Next();
}

// Standard normal numbers from SplitMix64 by Box-Muller (pairs, cached).
class NormalStream {
 public:
  explicit NormalStream(uint64_t seed) : rng_(seed) {}
  double Next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - rng_.Uniform();  // (0, 1]
    const double u2 = rng_.Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * kPi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * kPi * u2);
  }

 private:
  SplitMix64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// SB3's RunningMeanStd (float64, count starts at 1e-4), `dim` numbers.
struct RunningMeanStd {
  std::vector<double> mean, var;
  double count = 1e-4;
  explicit RunningMeanStd(int dim = 1) : mean(dim, 0.0), var(dim, 1.0) {}

  // rows x dim values, row-major, with row stride `stride` (in elements)
  template <typename T>
  void Update(const T* data, int rows, int stride) {
    const int dim = static_cast<int>(mean.size());
    const double n = rows;
    for (int k = 0; k < dim; ++k) {
      double s = 0.0;
      for (int r = 0; r < rows; ++r) s += data[r * stride + k];
      const double batch_mean = s / n;
      double v = 0.0;
      for (int r = 0; r < rows; ++r) {
        const double d = data[r * stride + k] - batch_mean;
        v += d * d;
      }
      const double batch_var = v / n;
      const double delta = batch_mean - mean[k];
      const double tot = count + n;
      mean[k] += delta * n / tot;
      const double m2 = var[k] * count + batch_var * n + delta * delta * count * n / tot;
      var[k] = m2 / tot;
    }
    count += n;
  }
};

// Offsets of one network (in -> h -> h -> out) inside a model's flat row.
struct MlpLayout {
  int in = 0, hidden = 0, out = 0;
  int w1 = 0, b1 = 0, w2 = 0, b2 = 0, w3 = 0, b3 = 0, end = 0;
  MlpLayout() = default;
  MlpLayout(int in_, int hidden_, int out_, int start) : in(in_), hidden(hidden_), out(out_) {
    w1 = start;
    b1 = w1 + in * hidden;
    w2 = b1 + hidden;
    b2 = w2 + hidden * hidden;
    w3 = b2 + hidden;
    b3 = w3 + hidden * out;
    end = b3 + out;
  }
};

// Views of one network's layers in a [K, P] tensor: w [K, in, out], b [K, 1, out].
struct MlpViews {
  at::Tensor w1, b1, w2, b2, w3, b3;
};

at::Tensor MatrixView(const at::Tensor& flat, int offset, int rows, int cols) {
  return flat.narrow(1, offset, static_cast<int64_t>(rows) * cols).view({flat.size(0), rows, cols});
}

MlpViews MakeViews(const at::Tensor& flat, const MlpLayout& l) {
  MlpViews v;
  v.w1 = MatrixView(flat, l.w1, l.in, l.hidden);
  v.b1 = MatrixView(flat, l.b1, 1, l.hidden);
  v.w2 = MatrixView(flat, l.w2, l.hidden, l.hidden);
  v.b2 = MatrixView(flat, l.b2, 1, l.hidden);
  v.w3 = MatrixView(flat, l.w3, l.hidden, l.out);
  v.b3 = MatrixView(flat, l.b3, 1, l.out);
  return v;
}

// Forward of x [K, B, in] into h1, h2 [K, B, hidden] and y [K, B, out]
// (all may be views of larger buffers).
void ForwardInto(const MlpViews& n, const at::Tensor& x, at::Tensor& h1, at::Tensor& h2,
                 at::Tensor& y) {
  at::baddbmm_out(h1, n.b1, x, n.w1);
  h1.tanh_();
  at::baddbmm_out(h2, n.b2, h1, n.w2);
  h2.tanh_();
  at::baddbmm_out(y, n.b3, h2, n.w3);
}

at::Tensor Forward(const MlpViews& n, const at::Tensor& x) {
  at::Tensor h1 = at::baddbmm(n.b1, x, n.w1).tanh_();
  at::Tensor h2 = at::baddbmm(n.b2, h1, n.w2).tanh_();
  return at::baddbmm(n.b3, h2, n.w3);
}

// Backward of a network given dy [K, N, out], its input x and activations
// h1, h2; writes dW and db into the gradient views g.
void BackwardInto(const MlpViews& n, MlpViews& g, const at::Tensor& x, const at::Tensor& h1,
                  const at::Tensor& h2, const at::Tensor& dy) {
  at::bmm_out(g.w3, h2.transpose(1, 2), dy);
  at::sum_out(g.b3, dy, {1}, true);
  at::Tensor dz2 = at::tanh_backward(at::bmm(dy, n.w3.transpose(1, 2)), h2);
  at::bmm_out(g.w2, h1.transpose(1, 2), dz2);
  at::sum_out(g.b2, dz2, {1}, true);
  at::Tensor dz1 = at::tanh_backward(at::bmm(dz2, n.w2.transpose(1, 2)), h1);
  at::bmm_out(g.w1, x.transpose(1, 2), dz1);
  at::sum_out(g.b1, dz1, {1}, true);
}

}  // namespace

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

  int Slot(int m, int e) const { return m * E + e; }

  void NormalizeRows(int m, const float* raw, float* out, int rows) const {
    const RunningMeanStd& rms = obs_rms[m];
    for (int r = 0; r < rows; ++r) {
      for (int k = 0; k < obs_dim; ++k) {
        const double x = raw[r * obs_dim + k];
        if (!hp.normalize_obs) {
          out[r * obs_dim + k] = static_cast<float>(x);
          continue;
        }
        double z = (x - rms.mean[k]) / std::sqrt(rms.var[k] + hp.norm_epsilon);
        z = std::clamp(z, -hp.clip_obs, hp.clip_obs);
        out[r * obs_dim + k] = static_cast<float>(z);
      }
    }
  }

  void InitWeights() {
    const double hidden_gain = std::sqrt(2.0);
    std::vector<float> row(P, 0.0f);
    for (int m = 0; m < M; ++m) {
      NormalStream rng(StreamSeed(seeds[m], 1));
      std::fill(row.begin(), row.end(), 0.0f);  // zero biases
      auto orthogonal = [&](int offset, int rows, int cols, double gain) {
        // my weight is [in = rows, out = cols]; torch's is its transpose
        const int tall = std::max(rows, cols), wide = std::min(rows, cols);
        std::vector<double> g(static_cast<size_t>(tall) * wide);
        for (double& v : g) v = rng.Next();
        at::Tensor G = at::from_blob(g.data(), {tall, wide}, at::kDouble).clone();
        auto [Q, R] = at::linalg_qr(G, "reduced");
        Q = Q * R.diagonal().sign().unsqueeze(0);
        at::Tensor W = (rows >= cols ? Q : Q.t()).contiguous().mul(gain).to(at::kFloat).contiguous();
        std::memcpy(row.data() + offset, W.data_ptr<float>(), sizeof(float) * rows * cols);
      };
      orthogonal(actor.w1, actor.in, actor.hidden, hidden_gain);
      orthogonal(actor.w2, actor.hidden, actor.hidden, hidden_gain);
      orthogonal(actor.w3, actor.hidden, actor.out, 0.01);
      for (int j = 0; j < act_dim; ++j) row[log_std + j] = static_cast<float>(hp.log_std_init);
      orthogonal(critic.w1, critic.in, critic.hidden, hidden_gain);
      orthogonal(critic.w2, critic.hidden, critic.hidden, hidden_gain);
      orthogonal(critic.w3, critic.hidden, critic.out, 1.0);
      std::memcpy(params[m].data_ptr<float>(), row.data(), sizeof(float) * P);
    }
  }

  // VecNormalize.reset(): every env starts, obs_rms sees the reset batch.
  void ResetAllEnvs() {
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

  at::Tensor ObsTensor(std::vector<float>& buffer) const {
    return at::from_blob(buffer.data(), {M, E, obs_dim}, at::kFloat);
  }

  void CollectAndTrain() {
    // std of the policy, fixed during the rollout
    at::Tensor ls = params.narrow(1, log_std, act_dim).contiguous();
    const float* ls_data = ls.data_ptr<float>();
    std::vector<float> stddev(M * act_dim);
    for (int i = 0; i < M * act_dim; ++i) stddev[i] = std::exp(ls_data[i]);

    float* Xd = X.data_ptr<float>();
    float* Ad = A.data_ptr<float>();
    const float* MUd = MU.data_ptr<float>();
    const float* Vd = V.data_ptr<float>();
    for (int t = 0; t < T; ++t) {
      // _last_obs into the buffer, then one forward of actor and critic
      for (int m = 0; m < M; ++m) {
        std::memcpy(Xd + (static_cast<size_t>(m) * N + t * E) * obs_dim,
                    cur_obs.data() + Slot(m, 0) * obs_dim, sizeof(float) * E * obs_dim);
      }
      at::Tensor xt = X.narrow(1, t * E, E);
      at::Tensor h1a = H1a.narrow(1, t * E, E), h2a = H2a.narrow(1, t * E, E),
                 mu = MU.narrow(1, t * E, E);
      at::Tensor h1c = H1c.narrow(1, t * E, E), h2c = H2c.narrow(1, t * E, E),
                 v = V.narrow(1, t * E, E);
      ForwardInto(pa, xt, h1a, h2a, mu);
      ForwardInto(pc, xt, h1c, h2c, v);

      // sample (unclipped action stored), clip for the env
      for (int m = 0; m < M; ++m) {
        for (int e = 0; e < E; ++e) {
          const size_t row = static_cast<size_t>(m) * N + t * E + e;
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
      env->Step(env_actions.data(), raw_rewards.data());

      // episode bookkeeping; a finished env keeps its terminal obs, then resets
      bool any_done = false;
      std::vector<float> terminal_raw;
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

      // VecNormalize.step_wait(), in its order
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
          rewards[(static_cast<size_t>(m) * T + t) * E + e] = rn;
          if (dones[s0 + e]) {
            NormalizeRows(m, terminal_raw.data() + (s0 + e) * obs_dim,
                          term_obs.data() + (s0 + e) * obs_dim, 1);
            r[e] = 0.0;
          }
        }
      }

      // time-limit truncation: r += gamma * V(terminal obs); a terminal state
      // (the task says the episode ended for good) bootstraps nothing
      if (any_done) {
        at::Tensor vt = Forward(pc, ObsTensor(term_obs)).contiguous();
        const float* vtd = vt.data_ptr<float>();
        for (int s = 0; s < M * E; ++s) {
          if (dones[s] && truncated[s]) {
            const int m = s / E, e = s % E;
            rewards[(static_cast<size_t>(m) * T + t) * E + e] += hp.gamma * vtd[s];
          }
        }
      }
      for (int m = 0; m < M; ++m) {
        for (int e = 0; e < E; ++e) {
          const size_t k = (static_cast<size_t>(m) * T + t) * E + e;
          starts[k] = last_starts[Slot(m, e)];
          values[k] = Vd[static_cast<size_t>(m) * N + t * E + e];
        }
      }
      for (int s = 0; s < M * E; ++s) last_starts[s] = dones[s];
    }

    // compute_returns_and_advantage(last_values = V(new_obs), dones)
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
            const size_t kn = (static_cast<size_t>(m) * T + t + 1) * E + e;
            next_non_terminal = 1.0 - starts[kn];
            next_value = values[kn];
          }
          const size_t k = (static_cast<size_t>(m) * T + t) * E + e;
          const double delta = rewards[k] + hp.gamma * next_value * next_non_terminal - values[k];
          last_gae = delta + hp.gamma * hp.gae_lambda * next_non_terminal * last_gae;
          advantages[k] = last_gae;
          returns[k] = last_gae + values[k];
        }
      }
    }

    // loss gradients at the outputs:
    //   policy: -(1/N) sum adv * logp;  value: vf_coef * (1/N) sum (ret - v)^2;
    //   entropy: ent_coef * -(mean entropy)
    float* dmu = dMU.data_ptr<float>();
    float* dv = dV.data_ptr<float>();
    std::vector<float> dls(static_cast<size_t>(M) * act_dim, 0.0f);
    const double inv_n = 1.0 / N;
    for (int m = 0; m < M; ++m) {
      std::vector<double> inv_var(act_dim), acc(act_dim);
      for (int j = 0; j < act_dim; ++j) {
        inv_var[j] = std::exp(-2.0 * static_cast<double>(ls_data[m * act_dim + j]));
        acc[j] = 0.0;
      }
      for (int t = 0; t < T; ++t) {
        for (int e = 0; e < E; ++e) {
          const size_t row = static_cast<size_t>(m) * N + t * E + e;
          const size_t k = (static_cast<size_t>(m) * T + t) * E + e;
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
    BackwardInto(pa, ga, X, H1a, H2a, dMU);
    BackwardInto(pc, gc, X, H1c, H2c, dV);

    // clip_grad_norm_(max_grad_norm) per model, then RMSprop
    at::Tensor norm = grads.mul(grads).sum(1, true).sqrt_();
    at::Tensor coef = at::clamp_max(norm.add_(1e-6).reciprocal_().mul_(hp.max_grad_norm), 1.0);
    grads.mul_(coef);
    square_avg.mul_(hp.rms_alpha).addcmul_(grads, grads, 1.0 - hp.rms_alpha);
    params.addcdiv_(grads, square_avg.sqrt().add_(hp.rms_eps), -hp.learning_rate);
    ++update_count;
  }

  at::Tensor ModelRow(int m) const { return params.narrow(0, m, 1); }

  [[noreturn]] void Diverged(int m, const char* what) const {
    throw std::runtime_error("seed " + std::to_string(seeds[m]) + ": training diverged at update " +
                             std::to_string(update_count + 1) + " (" + what +
                             "); try a smaller learning_rate or max_grad_norm");
  }

  // Every model's parameters are finite (else Diverged names the first that is not).
  void CheckFinite() const {
    at::Tensor ok = at::isfinite(params).all(1).contiguous();
    const bool* okd = ok.data_ptr<bool>();
    for (int m = 0; m < M; ++m) {
      if (!okd[m]) Diverged(m, "a parameter is not finite");
    }
  }

  void CheckModel(int m) const {
    if (m < 0 || m >= M) {
      throw std::out_of_range("A2CEnsemble: model " + std::to_string(m) + " out of range (" +
                              std::to_string(M) + " models)");
    }
  }
};

A2CEnsemble::A2CEnsemble(std::vector<uint64_t> seeds, const A2CHyperParams& hp,
                         const WidowXReachOptions& env_options)
    : A2CEnsemble(std::move(seeds), hp, std::make_shared<const WidowXReachTask>(env_options)) {}

A2CEnsemble::A2CEnsemble(std::vector<uint64_t> seeds, const A2CHyperParams& hp, std::shared_ptr<const Task> task)
    : impl_(std::make_unique<Impl>()) {
  if (!task) throw std::invalid_argument("A2CEnsemble: no task");
  if (seeds.empty()) throw std::invalid_argument("A2CEnsemble: no seeds");
  if (hp.n_envs < 1 || hp.n_steps < 1 || hp.hidden < 1) {
    throw std::invalid_argument("A2CEnsemble: n_envs, n_steps and hidden must be >= 1");
  }
  if (!(hp.max_grad_norm > 0)) {
    throw std::invalid_argument("A2CEnsemble: max_grad_norm must be > 0 (a large value disables clipping)");
  }
  c10::InferenceMode guard;
  Impl& s = *impl_;
  s.seeds = std::move(seeds);
  s.hp = hp;
  s.task = std::move(task);
  const TaskSpec& spec = s.task->spec();
  s.obs_dim = spec.obs_dim;
  s.act_dim = spec.act_dim;
  s.action_low = spec.action_low;
  s.action_high = spec.action_high;
  const int obs_dim = s.obs_dim, act_dim = s.act_dim;
  s.M = static_cast<int>(s.seeds.size());
  s.E = hp.n_envs;
  s.T = hp.n_steps;
  s.N = s.E * s.T;
  s.actor = MlpLayout(obs_dim, hp.hidden, act_dim, 0);
  s.log_std = s.actor.end;
  s.critic = MlpLayout(obs_dim, hp.hidden, 1, s.log_std + act_dim);
  s.P = s.critic.end;

  const auto f = at::TensorOptions().dtype(at::kFloat);
  s.params = at::zeros({s.M, s.P}, f);
  s.grads = at::zeros({s.M, s.P}, f);
  s.square_avg = at::zeros({s.M, s.P}, f);
  s.pa = MakeViews(s.params, s.actor);
  s.pc = MakeViews(s.params, s.critic);
  s.ga = MakeViews(s.grads, s.actor);
  s.gc = MakeViews(s.grads, s.critic);
  s.g_log_std = s.grads.narrow(1, s.log_std, act_dim);
  const int H = hp.hidden;
  s.X = at::zeros({s.M, s.N, obs_dim}, f);
  s.H1a = at::zeros({s.M, s.N, H}, f);
  s.H2a = at::zeros({s.M, s.N, H}, f);
  s.MU = at::zeros({s.M, s.N, act_dim}, f);
  s.A = at::zeros({s.M, s.N, act_dim}, f);
  s.H1c = at::zeros({s.M, s.N, H}, f);
  s.H2c = at::zeros({s.M, s.N, H}, f);
  s.V = at::zeros({s.M, s.N, 1}, f);
  s.dMU = at::zeros({s.M, s.N, act_dim}, f);
  s.dV = at::zeros({s.M, s.N, 1}, f);

  s.InitWeights();

  s.env = s.task->MakeBatch(s.M * s.E);
  for (int m = 0; m < s.M; ++m) s.noise.emplace_back(StreamSeed(s.seeds[m], 2));
  s.obs_rms.assign(s.M, RunningMeanStd(obs_dim));
  s.ret_rms.assign(s.M, RunningMeanStd(1));
  const size_t slots = static_cast<size_t>(s.M) * s.E;
  s.ret.assign(slots, 0.0);
  s.cur_obs.assign(slots * obs_dim, 0.0f);
  s.term_obs.assign(slots * obs_dim, 0.0f);
  s.last_starts.assign(slots, 1);
  s.next_episode.assign(s.M, 0);
  s.ep_return.assign(slots, 0.0);
  s.records.resize(s.M);
  s.env_actions.assign(slots * act_dim, 0.0f);
  s.raw_rewards.assign(slots, 0.0f);
  s.rewards.assign(slots * s.T, 0.0);
  s.values.assign(slots * s.T, 0.0);
  s.advantages.assign(slots * s.T, 0.0);
  s.returns.assign(slots * s.T, 0.0);
  s.starts.assign(slots * s.T, 0);
  s.dones.assign(slots, 0);
  s.truncated.assign(slots, 0);
  s.ResetAllEnvs();
}

A2CEnsemble::~A2CEnsemble() = default;

void A2CEnsemble::Train(int64_t updates, const std::function<void(int64_t)>& progress) {
  c10::InferenceMode guard;
  for (int64_t u = 0; u < updates; ++u) {
    impl_->CollectAndTrain();
    if (progress) progress(u + 1);
  }
  // the last update's parameters are not sampled from before the export
  if (updates > 0) impl_->CheckFinite();
}

int A2CEnsemble::num_models() const { return impl_->M; }
uint64_t A2CEnsemble::seed(int model) const {
  impl_->CheckModel(model);
  return impl_->seeds[model];
}
const A2CHyperParams& A2CEnsemble::hyperparams() const { return impl_->hp; }
const Task& A2CEnsemble::task() const { return *impl_->task; }
int64_t A2CEnsemble::steps_per_model() const { return impl_->update_count * impl_->N; }
int64_t A2CEnsemble::updates() const { return impl_->update_count; }
int A2CEnsemble::num_parameters() const { return impl_->P; }

const std::vector<EpisodeRecord>& A2CEnsemble::episodes(int model) const {
  impl_->CheckModel(model);
  return impl_->records[model];
}

std::vector<float> A2CEnsemble::NormalizeObs(int model, const float* raw_obs, int rows) const {
  impl_->CheckModel(model);
  std::vector<float> out(static_cast<size_t>(rows) * impl_->obs_dim);
  impl_->NormalizeRows(model, raw_obs, out.data(), rows);
  return out;
}

namespace {

// One MLP of one model on rows of normalised observations: rows x cols floats.
std::vector<float> ForwardRows(const at::Tensor& model_row, const MlpLayout& net, const float* obs, int rows,
                               int cols) {
  c10::InferenceMode guard;
  at::Tensor x = at::from_blob(const_cast<float*>(obs), {1, rows, net.in}, at::kFloat);
  at::Tensor y = Forward(MakeViews(model_row, net), x).contiguous();
  return std::vector<float>(y.data_ptr<float>(), y.data_ptr<float>() + static_cast<size_t>(rows) * cols);
}

}  // namespace

std::vector<float> A2CEnsemble::ValueNormalized(int model, const float* obs, int rows) const {
  impl_->CheckModel(model);
  return ForwardRows(impl_->ModelRow(model), impl_->critic, obs, rows, 1);
}

std::vector<float> A2CEnsemble::ActMeanNormalized(int model, const float* obs, int rows) const {
  impl_->CheckModel(model);
  return ForwardRows(impl_->ModelRow(model), impl_->actor, obs, rows, impl_->act_dim);
}

std::vector<float> A2CEnsemble::Value(int model, const float* raw_obs, int rows) const {
  const std::vector<float> x = NormalizeObs(model, raw_obs, rows);
  return ValueNormalized(model, x.data(), rows);
}

std::vector<float> A2CEnsemble::ActMean(int model, const float* raw_obs, int rows) const {
  const std::vector<float> x = NormalizeObs(model, raw_obs, rows);
  return ActMeanNormalized(model, x.data(), rows);
}

std::vector<float> A2CEnsemble::Parameters(int model) const {
  impl_->CheckModel(model);
  c10::InferenceMode guard;
  at::Tensor row = impl_->params[model].contiguous();
  return std::vector<float>(row.data_ptr<float>(), row.data_ptr<float>() + impl_->P);
}

std::vector<double> A2CEnsemble::ObsStatistics(int model) const {
  impl_->CheckModel(model);
  std::vector<double> out(impl_->obs_rms[model].mean);
  out.insert(out.end(), impl_->obs_rms[model].var.begin(), impl_->obs_rms[model].var.end());
  return out;
}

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
  std::vector<float> x(static_cast<size_t>(s.M) * B * obs_dim), actions(static_cast<size_t>(s.M) * B * act_dim),
      rewards(static_cast<size_t>(s.M) * B);
  std::vector<double> ret(static_cast<size_t>(s.M) * B, 0.0);
  at::Tensor xt = at::from_blob(x.data(), {s.M, B, obs_dim}, at::kFloat);
  while (!env->done(0)) {
    for (int m = 0; m < s.M; ++m) {
      s.NormalizeRows(m, env->observations() + m * B * obs_dim, x.data() + m * B * obs_dim, B);
    }
    at::Tensor mu = Forward(s.pa, xt).contiguous();
    const float* mud = mu.data_ptr<float>();
    for (size_t i = 0; i < actions.size(); ++i) {
      actions[i] = std::clamp(mud[i], s.action_low[i % act_dim], s.action_high[i % act_dim]);
    }
    env->Step(actions.data(), rewards.data());
    for (int i = 0; i < s.M * B; ++i) ret[i] += rewards[i];
  }
  for (int m = 0; m < s.M; ++m) {
    int hits = 0;
    double total = 0.0;
    for (int k = 0; k < B; ++k) {
      hits += env->Success(m * B + k) ? 1 : 0;  // the task's definition, as symx run counts it
      total += ret[m * B + k];
    }
    success[m] = static_cast<double>(hits) / B;
    if (mean_return) (*mean_return)[m] = total / B;
  }
  return success;
}

void A2CEnsemble::Export(int model, const std::string& path) const {
  impl_->CheckModel(model);
  const Impl& s = *impl_;
  c10::InferenceMode guard;
  // the numbers, cloned out of the ensemble ([in, out] weights, [out] biases)
  auto piece = [&](int offset, int rows, int cols) {
    at::Tensor t = s.params[model].narrow(0, offset, static_cast<int64_t>(rows) * cols).clone();
    return rows == 1 ? t.view({cols}) : t.view({rows, cols});
  };
  std::vector<double> stats = ObsStatistics(model);
  const int obs_dim = s.obs_dim, act_dim = s.act_dim;
  at::Tensor mean = at::from_blob(stats.data(), {obs_dim}, at::kDouble).clone();
  at::Tensor var = at::from_blob(stats.data() + obs_dim, {obs_dim}, at::kDouble).clone();
  at::Tensor log_std = piece(s.log_std, 1, act_dim);
  std::string text;
  {
    // a module built outside InferenceMode, so that it holds ordinary tensors
    c10::InferenceMode off(false);
    torch::jit::Module m("SymxActorCritic");
    auto reg = [&](const std::string& name, const at::Tensor& t) {
      m.register_buffer(name, at::empty_like(t).copy_(t));
    };
    reg("obs_mean", mean);
    reg("obs_var", var);
    // one MLP's three layers as <prefix>_w1.._b3 (weights stored [in, out])
    auto reg_mlp = [&](const std::string& prefix, const auto& net) {
      reg(prefix + "_w1", piece(net.w1, net.in, net.hidden));
      reg(prefix + "_b1", piece(net.b1, 1, net.hidden));
      reg(prefix + "_w2", piece(net.w2, net.hidden, net.hidden));
      reg(prefix + "_b2", piece(net.b2, 1, net.hidden));
      reg(prefix + "_w3", piece(net.w3, net.hidden, net.out));
      reg(prefix + "_b3", piece(net.b3, 1, net.out));
    };
    reg_mlp("pi", s.actor);
    reg("log_std", log_std);
    reg_mlp("vf", s.critic);
    m.register_attribute("normalize_obs", c10::BoolType::get(), s.hp.normalize_obs);
    m.register_attribute("clip_obs", c10::FloatType::get(), s.hp.clip_obs);
    m.register_attribute("epsilon", c10::FloatType::get(), s.hp.norm_epsilon);
    m.define(R"JIT(
def normalize(self, obs: Tensor) -> Tensor:
    if self.normalize_obs:
        z = (obs.double() - self.obs_mean) / torch.sqrt(self.obs_var + self.epsilon)
        return torch.clamp(z, -self.clip_obs, self.clip_obs).float()
    return obs.float()

def value(self, obs: Tensor) -> Tensor:
    x = self.normalize(obs)
    h = torch.tanh(torch.addmm(self.vf_b1, x, self.vf_w1))
    h = torch.tanh(torch.addmm(self.vf_b2, h, self.vf_w2))
    return torch.addmm(self.vf_b3, h, self.vf_w3).squeeze(1)

def act(self, obs: Tensor) -> Tensor:
    x = self.normalize(obs)
    h = torch.tanh(torch.addmm(self.pi_b1, x, self.pi_w1))
    h = torch.tanh(torch.addmm(self.pi_b2, h, self.pi_w2))
    return torch.addmm(self.pi_b3, h, self.pi_w3)

def forward(self, obs: Tensor) -> Tensor:
    return self.act(obs)
)JIT");
    std::ostringstream out;
    m.save(out);
    text = out.str();
  }
  WriteFileAtomically(path, text);
}

}  // namespace symx
