#include "symx/envs/pendulum.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>

#include "symx/envs/mujoco_handlers.h"
#include "symx/envs/seeding.h"
#include "symx/envs/task_registry.h"
#include "symx/envs/widowx_reach.h"  // BadActionError

namespace symx {

// generated from envs/pendulum.xml at build time (pendulum_mjcf.cc)
extern const char kPendulumMjcf[];

namespace {

constexpr int kObs = 3, kAct = 1;
constexpr const char* kBuiltinName = "pendulum.xml";
constexpr double kPi = 3.14159265358979323846;
// The most thetadot can change in one step: dt (3 g / 2 l + 3 max_torque / m l^2).
constexpr double kMaxSpeedChange = kPendulumDt * (15.0 + 3.0 * kPendulumMaxTorque);

// The MuJoCo calls made here, each run through CallMujoco (plain data only).
struct DataCall {
  const mjModel* model;
  mjData* data;
};
void MakeData(void* p) {
  auto* c = static_cast<DataCall*>(p);
  c->data = mj_makeData(c->model);
}
void MjStep(void* p) {
  auto* c = static_cast<DataCall*>(p);
  mj_step(c->model, c->data);
}

mjModel* CompileBuiltin() {
  InstallMujocoHandlers();
  mjModel* model = LoadBuiltinMjcf(kBuiltinName, kPendulumMjcf);
  if (model->nq != 1 || model->nv != 1 || model->nu != 1) {
    mj_deleteModel(model);
    throw MujocoError("built-in pendulum.xml: expected one hinge and one motor");
  }
  return model;
}

}  // namespace

double PendulumAngleNormalize(double x) {
  // Python's %: the result takes the divisor's sign
  double r = std::fmod(x + kPi, 2.0 * kPi);
  if (r < 0) r += 2.0 * kPi;
  return r - kPi;
}

const mjModel* PendulumModel() {
  static std::mutex mutex;
  static const mjModel* model = nullptr;  // kept for the process
  std::lock_guard<std::mutex> lock(mutex);
  if (model == nullptr) model = CompileBuiltin();
  return model;
}

PendulumBatch::PendulumBatch(int num_envs) : num_envs_(num_envs) {
  if (num_envs <= 0) throw std::invalid_argument("PendulumBatch: num_envs must be >= 1");
  DataCall call{PendulumModel(), nullptr};
  CallMujoco("mj_makeData", MakeData, &call);
  if (call.data == nullptr) throw MujocoError("mj_makeData: MuJoCo could not make the pendulum's data");
  data_ = call.data;
  state_.assign(num_envs * 2, 0.0);
  last_reward_.assign(num_envs, 0.0);
  steps_.assign(num_envs, 0);
  upright_steps_.assign(num_envs, 0);
  obs_.assign(num_envs * kObs, 0.0f);
  for (int i = 0; i < num_envs; ++i) Reset(i, 0, i);
}

PendulumBatch::~PendulumBatch() { mj_deleteData(data_); }

void PendulumBatch::Reset(int env, uint64_t seed, uint64_t episode) {
  SplitMix64 stream = EpisodeStream(seed, episode);
  ResetFrom(env, stream);
}

void PendulumBatch::ResetTraining(int env, uint64_t seed, uint64_t episode) {
  SplitMix64 stream = TrainingEpisodeStream(seed, episode);
  ResetFrom(env, stream);
}

void PendulumBatch::ResetFrom(int env, SplitMix64& stream) {
  double s[2];
  s[0] = stream.Uniform(-kPi, kPi);
  s[1] = stream.Uniform(-1.0, 1.0);
  SetState(env, s);
}

void PendulumBatch::SetState(int env, const double* state) {
  state_[env * 2] = state[0];
  state_[env * 2 + 1] = state[1];
  steps_[env] = 0;
  upright_steps_[env] = 0;
  last_reward_[env] = 0.0;
  Observe(env);
}

void PendulumBatch::GetState(int env, double* state) const {
  state[0] = state_[env * 2];
  state[1] = state_[env * 2 + 1];
}

void PendulumBatch::Observe(int env) {
  const double theta = state_[env * 2];
  float* o = obs_.data() + env * kObs;
  o[0] = static_cast<float>(std::cos(theta));
  o[1] = static_cast<float>(std::sin(theta));
  o[2] = static_cast<float>(state_[env * 2 + 1]);
}

void PendulumBatch::Check(int env, const float* action) const {
  if (done(env)) {
    throw std::logic_error("PendulumBatch::Step: episode of env " + std::to_string(env) +
                           " is over; Reset it first");
  }
  if (std::isnan(action[0])) throw BadActionError(env, 0);
}

float PendulumBatch::StepChecked(int env, const float* action) {
  double* s = state_.data() + env * 2;
  const double u = std::clamp(static_cast<double>(action[0]), -kPendulumMaxTorque, kPendulumMaxTorque);
  const double angle = PendulumAngleNormalize(s[0]);
  last_reward_[env] = -(angle * angle + 0.1 * s[1] * s[1] + 0.001 * u * u);

  const mjModel* m = PendulumModel();
  data_->time = 0;
  data_->qpos[0] = s[0];
  data_->qvel[0] = s[1];
  data_->ctrl[0] = u;
  DataCall call{m, data_};
  CallMujoco("mj_step (pendulum)", MjStep, &call);
  double theta = data_->qpos[0], thetadot = data_->qvel[0];
  if (std::abs(thetadot) > kPendulumMaxSpeed) {
    // Gymnasium clips the new speed before it moves theta; MuJoCo moved qpos
    // with the unclipped qvel, so redo its position update (qpos += qvel dt
    // for a hinge) with the clipped one.
    thetadot = std::clamp(thetadot, -kPendulumMaxSpeed, kPendulumMaxSpeed);
    theta = s[0] + thetadot * m->opt.timestep;
  }
  s[0] = theta;
  s[1] = thetadot;
  ++steps_[env];
  if (std::abs(PendulumAngleNormalize(theta)) < kPendulumUpright) ++upright_steps_[env];
  Observe(env);
  return static_cast<float>(last_reward_[env]);
}

float PendulumBatch::StepOne(int env, const float* action) {
  Check(env, action);
  return StepChecked(env, action);
}

void PendulumBatch::Step(const float* actions, float* rewards) {
  for (int i = 0; i < num_envs_; ++i) Check(i, actions + i * kAct);
  for (int i = 0; i < num_envs_; ++i) rewards[i] = StepChecked(i, actions + i * kAct);
}

void PendulumBatch::Metrics(int env, double* out) const {
  out[0] = std::abs(PendulumAngleNormalize(state_[env * 2]));
  out[1] = upright_steps_[env];
}

bool PendulumBatch::Success(int env) const {
  return std::abs(PendulumAngleNormalize(state_[env * 2])) < kPendulumUpright;
}

PendulumTask::PendulumTask() {
  spec_.name = "pendulum";
  spec_.obs_dim = kObs;
  spec_.act_dim = kAct;
  spec_.action_low.assign(kAct, static_cast<float>(-kPendulumMaxTorque));
  spec_.action_high.assign(kAct, static_cast<float>(kPendulumMaxTorque));
  spec_.episode_steps = kPendulumSteps;
  spec_.obs_names = {"cos theta", "sin theta", "thetadot"};
  spec_.action_names = {"torque"};
  spec_.metrics = {"final_abs_angle", "upright_steps"};
  spec_.success = "final_abs_angle < 0.1 rad (upright after the last step)";
  spec_.state_blocks = {{"theta", 1, {"theta"}}, {"thetadot", 1, {"thetadot"}}};
  spec_.near_bounds = "near the +-8 rad/s speed clip";
}

std::shared_ptr<const PendulumTask> PendulumTask::FromParams(const TaskParams&) {
  return std::make_shared<const PendulumTask>();
}

std::unique_ptr<TaskBatch> PendulumTask::MakeBatch(int num_envs) const {
  return std::make_unique<PendulumBatch>(num_envs);
}

void PendulumTask::SampleState(SplitMix64& rng, bool near_bounds, double* s, float* action) const {
  s[0] = rng.Uniform(-kPi, kPi);
  // interior: no torque can take the speed to the clip in one step
  const double inner = kPendulumMaxSpeed - kMaxSpeedChange - 0.05;
  s[1] = near_bounds ? (rng.Uniform() < 0.5 ? -1.0 : 1.0) * rng.Uniform(inner + 0.05, kPendulumMaxSpeed)
                     : rng.Uniform(-inner, inner);
  action[0] = static_cast<float>(rng.Uniform(-1.25 * kPendulumMaxTorque, 1.25 * kPendulumMaxTorque));
}

bool PendulumTask::NearBounds(const double* s) const {
  return std::abs(s[1]) + kMaxSpeedChange > kPendulumMaxSpeed;
}

void PendulumTask::StateFromObservation(const float* obs, double* s) const {
  s[0] = std::atan2(static_cast<double>(obs[1]), static_cast<double>(obs[0]));
  s[1] = std::clamp(static_cast<double>(obs[2]), -kPendulumMaxSpeed, kPendulumMaxSpeed);
}

void PendulumTask::OutOfDistribution(const float* obs, bool starts, double* d) const {
  // (cos, sin) lies on the unit circle; the speed within the clip (starts: within +-1)
  const double off_circle = std::abs(std::hypot(static_cast<double>(obs[0]), static_cast<double>(obs[1])) - 1.0);
  d[0] = off_circle;
  d[1] = off_circle;
  const double limit = starts ? 1.0 : kPendulumMaxSpeed;
  d[2] = DistanceOutside(obs[2], -limit, limit);
}

std::vector<PluginPreset> PendulumTask::Presets() const {
  return {{"reflection", "reflection", {{"obs_negate", "1 2"}, {"action_negate", "0"}},
           "theta -> -theta (sin theta, thetadot and the torque negated)"}};
}

}  // namespace symx
