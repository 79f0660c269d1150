// point_mass: a minimal second task, a point that moves in the plane toward a
// goal (no MuJoCo). It exists to keep the task interface honest: it is
// registered in envs/src/task_registry.cc and nothing in runtime/, plugins/ or
// models/ names it. docs/tasks.md walks through it.
//
// State: position p (2) in the arena [-1, 1]^2, goal g (2) in [-0.8, 0.8]^2.
// Observation, 6 float32: p x, p y, g - p x, g - p y, g x, g y.
// Action, 2 float32 in [-1, 1]: p += 0.05 a, then p clipped to the arena.
// Reward -|g - p| after each step; 50 steps; success: within 0.05 of the goal
// after some step. Its own config keys: start (center | random) and terminate
// (true: the episode ends, terminal and not truncated, at the first step that
// brings the point within 0.05 of the goal; the early end that the evaluator
// and the trainer handle).
// Mirror symmetries: y -> -y (obs 1, 3, 5; action 1) and x -> -x (obs 0, 2, 4; action 0).
#pragma once

#include <memory>
#include <vector>

#include "symx/envs/task.h"

namespace symx {

struct PointMassOptions {
  bool random_start = false;  // start: random (uniform in the arena) instead of center
  bool terminate = false;     // terminate: true: the episode ends at the goal
};

inline constexpr double kPointMassArena = 1.0;    // |p_i| <= 1
inline constexpr double kPointMassGoalBox = 0.8;  // |g_i| <= 0.8
inline constexpr double kPointMassStep = 0.05;    // position change per unit action
inline constexpr int kPointMassSteps = 50;
inline constexpr double kPointMassSuccess = 0.05;

class PointMassBatch : public TaskBatch {
 public:
  PointMassBatch(int num_envs, PointMassOptions options);
  int num_envs() const override { return num_envs_; }
  void Reset(int env, uint64_t seed, uint64_t episode) override;
  void ResetTraining(int env, uint64_t seed, uint64_t episode) override;
  void Step(const float* actions, float* rewards) override;
  float StepOne(int env, const float* action) override;
  const float* observations() const override { return obs_.data(); }
  int step_count(int env) const override { return steps_[env]; }
  bool done(int env) const override { return steps_[env] >= kPointMassSteps || AtGoal(env); }
  bool truncated(int env) const override { return steps_[env] >= kPointMassSteps && !AtGoal(env); }
  void Metrics(int env, double* out) const override;
  bool Success(int env) const override { return min_distance_[env] <= kPointMassSuccess; }
  void GetState(int env, double* state) const override;
  void SetState(int env, const double* state) override;

 private:
  void ResetFrom(int env, SplitMix64& stream);
  void Check(int env, const float* action) const;
  float StepChecked(int env, const float* action);
  void Observe(int env);
  // the terminal state of terminate: true (after a step, not at the start)
  bool AtGoal(int env) const {
    return options_.terminate && steps_[env] > 0 && distance_[env] <= kPointMassSuccess;
  }

  int num_envs_;
  PointMassOptions options_;
  std::vector<double> state_, distance_, min_distance_;  // state: p x, p y, g x, g y per slot
  std::vector<int> steps_;
  std::vector<float> obs_;
};

class PointMassTask : public Task {
 public:
  explicit PointMassTask(PointMassOptions options = {});
  static std::shared_ptr<const PointMassTask> FromParams(const TaskParams& params);

  const TaskSpec& spec() const override { return spec_; }
  std::unique_ptr<TaskBatch> MakeBatch(int num_envs) const override;
  TaskParams Options() const override;
  std::string StartLabel() const override { return options_.random_start ? "random" : "center"; }
  void SampleState(SplitMix64& rng, bool near_bounds, double* state, float* action) const override;
  bool NearBounds(const double* state) const override;
  void StateFromObservation(const float* obs, double* state) const override;
  void OutOfDistribution(const float* obs, bool starts, double* distance) const override;
  std::vector<PluginPreset> Presets() const override;

 private:
  PointMassOptions options_;
  TaskSpec spec_;
};

}  // namespace symx
