// pendulum: Gymnasium Pendulum-v1 (gymnasium/envs/classic_control/pendulum.py)
// as a MuJoCo 2.2 model (envs/pendulum.xml; the derivation is in
// shared/spec/pendulum.md), so that RL Zoo's own Pendulum models run in symx.
//
// State (theta, thetadot), theta = 0 upright, theta not wrapped.
// Observation, 3 float32: cos theta, sin theta, thetadot (|thetadot| <= 8).
// Action, 1 float32 torque, clipped to [-2, 2].
// Step: reward = -(angle_normalize(theta)^2 + 0.1 thetadot^2 + 0.001 u^2) of the
// state before the step; then one mj_step (dt 0.05, semi-implicit Euler) with
// thetadot clipped to +-8 before it moves theta, as Gymnasium does.
// 200 steps, truncated (never terminal). Reset theta ~ U(-pi, pi), thetadot ~ U(-1, 1).
// Metrics: final_abs_angle (|angle| after the last step, rad) and upright_steps
// (steps that ended with |angle| < 0.1 rad); success: final_abs_angle < 0.1.
// Reflection symmetry: obs 1, 2 and action 0 negated (preset `reflection`).
#pragma once

#include <memory>
#include <vector>

#include "symx/envs/task.h"

struct mjModel_;
struct mjData_;

namespace symx {

inline constexpr double kPendulumMaxSpeed = 8.0;
inline constexpr double kPendulumMaxTorque = 2.0;
inline constexpr double kPendulumDt = 0.05;
inline constexpr int kPendulumSteps = 200;
inline constexpr double kPendulumUpright = 0.1;  // rad: "upright" for the metrics and success

// ((x + pi) mod 2 pi) - pi, as Gymnasium's angle_normalize (Python's mod: result in [-pi, pi)).
double PendulumAngleNormalize(double x);

// The compiled built-in pendulum.xml, shared by every batch of the process.
const mjModel_* PendulumModel();

class PendulumBatch : public TaskBatch {
 public:
  explicit PendulumBatch(int num_envs);
  ~PendulumBatch() override;
  PendulumBatch(const PendulumBatch&) = delete;
  PendulumBatch& operator=(const PendulumBatch&) = delete;

  int num_envs() const override { return num_envs_; }
  void Reset(int env, uint64_t seed, uint64_t episode) override;
  void ResetTraining(int env, uint64_t seed, uint64_t episode) override;
  void Step(const float* actions, float* rewards) override;
  float StepOne(int env, const float* action) override;
  const float* observations() const override { return obs_.data(); }
  int step_count(int env) const override { return steps_[env]; }
  bool done(int env) const override { return steps_[env] >= kPendulumSteps; }
  bool truncated(int env) const override { return done(env); }
  void Metrics(int env, double* out) const override;
  bool Success(int env) const override;
  void GetState(int env, double* state) const override;
  void SetState(int env, const double* state) override;

  // The reward of the slot's last step in double (Step hands out floats).
  double last_reward(int env) const { return last_reward_[env]; }

 private:
  void ResetFrom(int env, SplitMix64& stream);
  void Check(int env, const float* action) const;
  float StepChecked(int env, const float* action);
  void Observe(int env);

  int num_envs_;
  mjData_* data_ = nullptr;  // one mjData, loaded with a slot's state for each step
  std::vector<double> state_, last_reward_;  // state: theta, thetadot per slot
  std::vector<int> steps_, upright_steps_;
  std::vector<float> obs_;
};

class PendulumTask : public Task {
 public:
  PendulumTask();
  static std::shared_ptr<const PendulumTask> FromParams(const TaskParams& params);

  const TaskSpec& spec() const override { return spec_; }
  std::unique_ptr<TaskBatch> MakeBatch(int num_envs) const override;
  TaskParams Options() const override { return {}; }
  std::string StartLabel() const override { return "uniform"; }
  void SampleState(SplitMix64& rng, bool near_bounds, double* state, float* action) const override;
  bool NearBounds(const double* state) const override;
  void StateFromObservation(const float* obs, double* state) const override;
  void OutOfDistribution(const float* obs, bool starts, double* distance) const override;
  std::vector<PluginPreset> Presets() const override;

 private:
  TaskSpec spec_;
};

}  // namespace symx
