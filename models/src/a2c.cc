// A2C (Stable-Baselines3 semantics) as a batched ensemble in LibTorch:
// construction, the public accessors and the checks. The state is in
// a2c_impl.h; the networks in batched_mlp.h; rollout, update, evaluation and
// export in a2c_rollout.cc, a2c_update.cc, a2c_evaluate.cc, a2c_export.cc.
#include "symx/models/a2c.h"

#include <ATen/ATen.h>
#include <c10/core/InferenceMode.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "a2c_impl.h"
#include "symx/envs/widowx_task.h"

namespace symx {

void A2CEnsemble::Impl::Allocate() {
  const auto f = at::TensorOptions().dtype(at::kFloat);
  params = at::zeros({M, P}, f);
  grads = at::zeros({M, P}, f);
  square_avg = at::zeros({M, P}, f);
  native = NativeTrainingKernels(&why_not_native);
  if (native) why_not_native.clear();
  if (fast_tanh && !native) {
    throw std::invalid_argument("numerics: fast needs the native training engine, which cannot run here: " +
                                why_not_native);
  }
  pa = MakeViews(params, actor, native, fast_tanh);
  pc = MakeViews(params, critic, native, fast_tanh);
  ga = MakeViews(grads, actor, native, fast_tanh);
  gc = MakeViews(grads, critic, native, fast_tanh);
  g_log_std = grads.narrow(1, log_std, act_dim);
  const int H = hp.hidden;
  X = at::zeros({M, N, obs_dim}, f);
  H1a = at::zeros({M, N, H}, f);
  H2a = at::zeros({M, N, H}, f);
  MU = at::zeros({M, N, act_dim}, f);
  A = at::zeros({M, N, act_dim}, f);
  H1c = at::zeros({M, N, H}, f);
  H2c = at::zeros({M, N, H}, f);
  V = at::zeros({M, N, 1}, f);
  dMU = at::zeros({M, N, act_dim}, f);
  dV = at::zeros({M, N, 1}, f);

  const size_t slots = static_cast<size_t>(M) * E;
  ret.assign(slots, 0.0);
  cur_obs.assign(slots * obs_dim, 0.0f);
  term_obs.assign(slots * obs_dim, 0.0f);
  last_starts.assign(slots, 1);
  next_episode.assign(M, 0);
  ep_return.assign(slots, 0.0);
  records.resize(M);
  env_actions.assign(slots * act_dim, 0.0f);
  raw_rewards.assign(slots, 0.0f);
  rewards.assign(slots * T, 0.0);
  values.assign(slots * T, 0.0);
  advantages.assign(slots * T, 0.0);
  returns.assign(slots * T, 0.0);
  starts.assign(slots * T, 0);
  dones.assign(slots, 0);
  truncated.assign(slots, 0);
}

void A2CEnsemble::Impl::InitWeights() {
  std::vector<float> row(P, 0.0f);
  for (int m = 0; m < M; ++m) {
    NormalStream rng(StreamSeed(seeds[m], 1));
    std::fill(row.begin(), row.end(), 0.0f);  // zero biases
    InitOrthogonal(actor, 0.01, rng, row.data());
    for (int j = 0; j < act_dim; ++j) row[log_std + j] = static_cast<float>(hp.log_std_init);
    InitOrthogonal(critic, 1.0, rng, row.data());
    std::memcpy(params[m].data_ptr<float>(), row.data(), sizeof(float) * P);
  }
}

void A2CEnsemble::Impl::NormalizeRows(int m, const float* raw, float* out, int rows) const {
  const int n = rows * obs_dim;
  if (!hp.normalize_obs) {
    for (int i = 0; i < n; ++i) out[i] = raw[i];
    return;
  }
  // (x - mean) / sqrt(var + eps), clamped: the square roots once a call, not once a row, and the
  // clamp as std::clamp's selects, so that the compiler vectorises the loop (the same numbers)
  const RunningMeanStd& rms = obs_rms[m];
  thread_local std::vector<double> scale;
  scale.resize(obs_dim);
  for (int k = 0; k < obs_dim; ++k) scale[k] = std::sqrt(rms.var[k] + hp.norm_epsilon);
  const double* mean = rms.mean.data();
  const double* sc = scale.data();
  const double lo = -hp.clip_obs, hi = hp.clip_obs;
  for (int r = 0; r < rows; ++r, raw += obs_dim, out += obs_dim) {
    for (int k = 0; k < obs_dim; ++k) {
      const double z = (static_cast<double>(raw[k]) - mean[k]) / sc[k];
      out[k] = static_cast<float>(z < lo ? lo : (hi < z ? hi : z));
    }
  }
}

at::Tensor A2CEnsemble::Impl::ModelRow(int m) const { return params.narrow(0, m, 1); }

void A2CEnsemble::Impl::Diverged(int m, const char* what) const {
  throw std::runtime_error("seed " + std::to_string(seeds[m]) + ": training diverged at update " +
                           std::to_string(update_count + 1) + " (" + what +
                           "); try a smaller learning_rate or max_grad_norm");
}

void A2CEnsemble::Impl::CheckFinite() const {
  const float* p = params.data_ptr<float>();  // contiguous [M, P]
  for (int m = 0; m < M; ++m) {
    const float* row = p + static_cast<size_t>(m) * P;
    if (!std::all_of(row, row + P, [](float v) { return std::isfinite(v); })) {
      Diverged(m, "a parameter is not finite");
    }
  }
}

void A2CEnsemble::Impl::CheckModel(int m) const {
  if (m < 0 || m >= M) {
    throw std::out_of_range("A2CEnsemble: model " + std::to_string(m) + " out of range (" +
                            std::to_string(M) + " models)");
  }
}

A2CEnsemble::A2CEnsemble(std::vector<uint64_t> seeds, const A2CHyperParams& hp,
                         const WidowXReachOptions& env_options)
    : A2CEnsemble(std::move(seeds), hp, std::make_shared<const WidowXReachTask>(env_options)) {}

A2CEnsemble::A2CEnsemble(std::vector<uint64_t> seeds, const A2CHyperParams& hp, std::shared_ptr<const Task> task,
                         bool fast_tanh)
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
  s.fast_tanh = fast_tanh;
  s.task = std::move(task);
  const TaskSpec& spec = s.task->spec();
  s.obs_dim = spec.obs_dim;
  s.act_dim = spec.act_dim;
  s.action_low = spec.action_low;
  s.action_high = spec.action_high;
  s.M = static_cast<int>(s.seeds.size());
  s.E = hp.n_envs;
  s.T = hp.n_steps;
  s.N = s.E * s.T;
  s.actor = MlpLayout(s.obs_dim, hp.hidden, s.act_dim, 0);
  s.log_std = s.actor.end;
  s.critic = MlpLayout(s.obs_dim, hp.hidden, 1, s.log_std + s.act_dim);
  s.P = s.critic.end;
  s.Allocate();
  s.InitWeights();
  s.env = s.task->MakeBatch(s.M * s.E);
  for (int m = 0; m < s.M; ++m) s.noise.emplace_back(StreamSeed(s.seeds[m], 2));
  s.obs_rms.assign(s.M, RunningMeanStd(s.obs_dim));
  s.ret_rms.assign(s.M, RunningMeanStd(1));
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
const char* A2CEnsemble::engine() const { return impl_->native ? "native" : "libtorch"; }
const std::string& A2CEnsemble::engine_reason() const { return impl_->why_not_native; }
bool A2CEnsemble::fast_tanh() const { return impl_->fast_tanh; }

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
std::vector<float> ForwardRows(const at::Tensor& model_row, const MlpLayout& net, bool native, bool fast_tanh,
                               const float* obs, int rows, int cols) {
  c10::InferenceMode guard;
  at::Tensor x = at::from_blob(const_cast<float*>(obs), {1, rows, net.in}, at::kFloat);
  at::Tensor y = Forward(MakeViews(model_row, net, native, fast_tanh), x).contiguous();
  return std::vector<float>(y.data_ptr<float>(), y.data_ptr<float>() + static_cast<size_t>(rows) * cols);
}

}  // namespace

std::vector<float> A2CEnsemble::ValueNormalized(int model, const float* obs, int rows) const {
  impl_->CheckModel(model);
  return ForwardRows(impl_->ModelRow(model), impl_->critic, impl_->native, impl_->fast_tanh, obs, rows, 1);
}

std::vector<float> A2CEnsemble::ActMeanNormalized(int model, const float* obs, int rows) const {
  impl_->CheckModel(model);
  return ForwardRows(impl_->ModelRow(model), impl_->actor, impl_->native, impl_->fast_tanh, obs, rows,
                     impl_->act_dim);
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

}  // namespace symx
