#include "symx/envs/point_mass.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "symx/envs/seeding.h"
#include "symx/envs/task_registry.h"
#include "symx/envs/widowx_reach.h"  // BadActionError

namespace symx {
namespace {

constexpr int kObs = 6, kAct = 2;

}  // namespace

PointMassBatch::PointMassBatch(int num_envs, PointMassOptions options)
    : num_envs_(num_envs), options_(options) {
  if (num_envs <= 0) throw std::invalid_argument("PointMassBatch: num_envs must be >= 1");
  state_.assign(num_envs * 4, 0.0);
  distance_.assign(num_envs, 0.0);
  min_distance_.assign(num_envs, 0.0);
  steps_.assign(num_envs, 0);
  obs_.assign(num_envs * kObs, 0.0f);
  for (int i = 0; i < num_envs; ++i) Reset(i, 0, i);
}

void PointMassBatch::Reset(int env, uint64_t seed, uint64_t episode) {
  SplitMix64 stream = EpisodeStream(seed, episode);
  ResetFrom(env, stream);
}

void PointMassBatch::ResetTraining(int env, uint64_t seed, uint64_t episode) {
  SplitMix64 stream = TrainingEpisodeStream(seed, episode);
  ResetFrom(env, stream);
}

void PointMassBatch::ResetFrom(int env, SplitMix64& stream) {
  double s[4] = {0.0, 0.0, 0.0, 0.0};
  s[2] = stream.Uniform(-kPointMassGoalBox, kPointMassGoalBox);
  s[3] = stream.Uniform(-kPointMassGoalBox, kPointMassGoalBox);
  if (options_.random_start) {
    s[0] = stream.Uniform(-kPointMassArena, kPointMassArena);
    s[1] = stream.Uniform(-kPointMassArena, kPointMassArena);
  }
  SetState(env, s);
}

void PointMassBatch::SetState(int env, const double* state) {
  std::copy(state, state + 4, state_.begin() + env * 4);
  steps_[env] = 0;
  min_distance_[env] = std::numeric_limits<double>::infinity();
  Observe(env);
}

void PointMassBatch::GetState(int env, double* state) const {
  std::copy(state_.begin() + env * 4, state_.begin() + env * 4 + 4, state);
}

void PointMassBatch::Observe(int env) {
  const double* s = state_.data() + env * 4;
  float* o = obs_.data() + env * kObs;
  const double dx = s[2] - s[0], dy = s[3] - s[1];
  o[0] = static_cast<float>(s[0]);
  o[1] = static_cast<float>(s[1]);
  o[2] = static_cast<float>(dx);
  o[3] = static_cast<float>(dy);
  o[4] = static_cast<float>(s[2]);
  o[5] = static_cast<float>(s[3]);
  distance_[env] = std::sqrt(dx * dx + dy * dy);
}

void PointMassBatch::Check(int env, const float* action) const {
  if (done(env)) {
    throw std::logic_error("PointMassBatch::Step: episode of env " + std::to_string(env) +
                           " is over; Reset it first");
  }
  for (int j = 0; j < kAct; ++j) {
    if (std::isnan(action[j])) throw BadActionError(env, j);
  }
}

float PointMassBatch::StepChecked(int env, const float* action) {
  double* s = state_.data() + env * 4;
  for (int j = 0; j < kAct; ++j) {
    const double a = std::clamp(static_cast<double>(action[j]), -1.0, 1.0);
    s[j] = std::clamp(s[j] + kPointMassStep * a, -kPointMassArena, kPointMassArena);
  }
  ++steps_[env];
  Observe(env);
  min_distance_[env] = std::min(min_distance_[env], distance_[env]);
  return static_cast<float>(-distance_[env]);
}

float PointMassBatch::StepOne(int env, const float* action) {
  Check(env, action);
  return StepChecked(env, action);
}

void PointMassBatch::Step(const float* actions, float* rewards) {
  for (int i = 0; i < num_envs_; ++i) Check(i, actions + i * kAct);
  for (int i = 0; i < num_envs_; ++i) rewards[i] = StepChecked(i, actions + i * kAct);
}

void PointMassBatch::Metrics(int env, double* out) const {
  out[0] = min_distance_[env];
  out[1] = distance_[env];
}

PointMassTask::PointMassTask(PointMassOptions options) : options_(options) {
  spec_.name = "point_mass";
  spec_.obs_dim = kObs;
  spec_.act_dim = kAct;
  spec_.action_low.assign(kAct, -1.0f);
  spec_.action_high.assign(kAct, 1.0f);
  spec_.episode_steps = kPointMassSteps;
  spec_.obs_names = {"position x", "position y", "goal-position x", "goal-position y", "goal x", "goal y"};
  spec_.action_names = {"velocity x", "velocity y"};
  spec_.metrics = {"min_distance", "final_distance"};
  spec_.success = "min_distance <= 0.05 (within 0.05 of the goal after some step)";
  spec_.state_blocks = {{"position", 2, {"x", "y"}}, {"goal", 2, {"goal_x", "goal_y"}}};
  spec_.near_bounds = "near the arena wall";
}

std::shared_ptr<const PointMassTask> PointMassTask::FromParams(const TaskParams& params) {
  PointMassOptions o;
  if (const std::string* start = FindParam(params, "start")) {
    if (*start != "center" && *start != "random") {
      throw TaskOptionError("start", "expected 'center' or 'random', got '" + *start + "'");
    }
    o.random_start = *start == "random";
  }
  if (const std::string* terminate = FindParam(params, "terminate")) {
    if (*terminate != "true" && *terminate != "false") {
      throw TaskOptionError("terminate", "expected true or false, got '" + *terminate + "'");
    }
    o.terminate = *terminate == "true";
  }
  return std::make_shared<const PointMassTask>(o);
}

std::unique_ptr<TaskBatch> PointMassTask::MakeBatch(int num_envs) const {
  return std::make_unique<PointMassBatch>(num_envs, options_);
}

TaskParams PointMassTask::Options() const {
  return {{"start", StartLabel()}, {"terminate", options_.terminate ? "true" : "false"}};
}

void PointMassTask::SampleState(SplitMix64& rng, bool near_bounds, double* s, float* action) const {
  const double inner = kPointMassArena - 2.0 * kPointMassStep;  // one full step from the wall
  for (int j = 0; j < 2; ++j) s[j] = rng.Uniform(-inner, inner);
  for (int j = 2; j < 4; ++j) s[j] = rng.Uniform(-kPointMassGoalBox, kPointMassGoalBox);
  for (int j = 0; j < kAct; ++j) action[j] = static_cast<float>(rng.Uniform(-1.25, 1.25));
  if (near_bounds) {
    const int axis = rng.Uniform() < 0.5 ? 0 : 1;
    const double side = rng.Uniform() < 0.5 ? -1.0 : 1.0;
    s[axis] = side * (kPointMassArena - rng.Uniform(0.0, kPointMassStep));
    action[axis] = static_cast<float>((rng.Uniform() < 0.5 ? -1.0 : 1.0) * rng.Uniform(0.5, 1.25));
  }
}

bool PointMassTask::NearBounds(const double* s) const {
  return std::abs(s[0]) + kPointMassStep > kPointMassArena || std::abs(s[1]) + kPointMassStep > kPointMassArena;
}

void PointMassTask::StateFromObservation(const float* obs, double* s) const {
  s[0] = std::clamp(static_cast<double>(obs[0]), -kPointMassArena, kPointMassArena);
  s[1] = std::clamp(static_cast<double>(obs[1]), -kPointMassArena, kPointMassArena);
  s[2] = obs[4];
  s[3] = obs[5];
}

void PointMassTask::OutOfDistribution(const float* obs, bool starts, double* d) const {
  std::fill(d, d + kObs, 0.0);
  for (int k = 4; k < 6; ++k) d[k] = DistanceOutside(obs[k], -kPointMassGoalBox, kPointMassGoalBox);
  if (starts && !options_.random_start) {
    d[0] = std::abs(obs[0]);
    d[1] = std::abs(obs[1]);
  }
}

std::vector<PluginPreset> PointMassTask::Presets() const {
  return {{"mirror_y", "reflection", {{"obs_negate", "1 3 5"}, {"action_negate", "1"}},
           "reflection across the x axis (y -> -y)"},
          {"mirror_x", "reflection", {{"obs_negate", "0 2 4"}, {"action_negate", "0"}},
           "reflection across the y axis (x -> -x)"}};
}

}  // namespace symx
