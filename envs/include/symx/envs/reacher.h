// reacher: Gymnasium's MuJoCo Reacher (v5 by default, v4 as an option) on
// MuJoCo 2.2, a planar two-link arm driven by joint torques (envs/reacher.xml
// is Gymnasium's reacher.xml; the facts and their sources are in
// shared/spec/reacher.md and docs/tasks.md).
//
// State (q0, q1, target x, target y, v0, v1); q0 unlimited (not wrapped), q1
// limited to [-3, 3] by MuJoCo's joint limit; the target never moves.
// Observation (float32), read after the step: cos q0, cos q1, sin q0, sin q1,
// target x, target y, v0, v1, fingertip - target x, y (v4: and z, always 0).
// Action: two torques in [-1, 1] (x200 N m gear), clipped to the bounds.
// Step: ctrl = action, two mj_step (frame_skip 2, dt 0.02 s); reward
// -|fingertip - target| - sum(action^2), the distance taken after the step
// (v4: before it). 50 steps, truncated (never terminal).
// Reset: q = U(-0.1, 0.1)^2 (start full_circle: q0 ~ U(-pi, pi)), target
// uniform in the open disk r 0.2, arm velocities U(-0.005, 0.005).
// Metrics: final_distance, min_distance (m, of the distances the observations
// show after each step); success: final_distance < 0.019 m (the fingertip's
// sphere, r 0.01, touches the target's, r 0.009).
// Symmetries: reflection y -> -y (preset `reflection`), rotation about the
// base (presets `rotation`, by -q0, and `rotation_target`, by the target's
// azimuth; plugin planar_rotation).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "symx/envs/mujoco_rk4.h"
#include "symx/envs/task.h"

struct mjModel_;
struct mjData_;

namespace symx {

inline constexpr int kReacherSteps = 50;
inline constexpr int kReacherFrameSkip = 2;
inline constexpr double kReacherJoint1Limit = 3.0;   // rad, joint1's range
inline constexpr double kReacherTargetRadius = 0.2;  // m, the open disk targets are drawn in
inline constexpr double kReacherSuccess = 0.019;     // m, fingertip r 0.01 + target r 0.009

enum class ReacherVersion { kV5, kV4 };
enum class ReacherStart { kGym, kFullCircle };

struct ReacherOptions {
  ReacherVersion version = ReacherVersion::kV5;
  ReacherStart start = ReacherStart::kGym;
};

// The compiled built-in reacher.xml, shared by every batch of the process
// (contacts disabled: none can occur in this model, see reacher.cc).
const mjModel_* ReacherModel();

class ReacherBatch : public TaskBatch {
 public:
  ReacherBatch(int num_envs, ReacherOptions options);
  ~ReacherBatch() override;
  ReacherBatch(const ReacherBatch&) = delete;
  ReacherBatch& operator=(const ReacherBatch&) = delete;

  int num_envs() const override { return num_envs_; }
  void Reset(int env, uint64_t seed, uint64_t episode) override;
  void ResetTraining(int env, uint64_t seed, uint64_t episode) override;
  void Step(const float* actions, float* rewards) override;
  float StepOne(int env, const float* action) override;
  const float* observations() const override { return obs_.data(); }
  int step_count(int env) const override { return steps_[env]; }
  bool done(int env) const override { return steps_[env] >= kReacherSteps; }
  bool truncated(int env) const override { return done(env); }
  void Metrics(int env, double* out) const override;
  bool Success(int env) const override;
  void GetState(int env, double* state) const override;
  void SetState(int env, const double* state) override;

  int obs_dim() const { return obs_dim_; }
  // The slot's last reward in double (Step hands out floats) and its parts.
  double last_reward(int env) const { return last_reward_[env]; }
  double last_reward_dist(int env) const { return last_reward_dist_[env]; }
  // Physics steps run by mj_step itself rather than its inline replay
  // (Rk4Replay: a joint limit within reach, a bad number; a lone slot on a
  // CPU without AVX2).
  long mj_step_calls() const { return mj_step_calls_; }

 private:
  void ResetFrom(int env, SplitMix64& stream);
  void Check(int env, const float* action) const;
  // Steps envs first .. first + n - 1 (n <= Rk4Replay::kLanes), checked, together.
  void StepGroup(int first, int n, const float* actions, float* rewards);
  double Distance(int env) const;  // |xpos(fingertip) - xpos(target)| as the last step left them
  void Observe(int env);
  void Load(int env);  // the slot's state into the shared mjData
  void Save(int env);  // and back

  // What a slot's own mjData would carry from one step to the next.
  struct Slot {
    double qpos[4] = {}, qvel[4] = {}, warmstart[4] = {}, time = 0;
    double fingertip[3] = {}, target[3] = {};  // the bodies' xpos
  };

  int num_envs_, obs_dim_;
  ReacherOptions options_;
  const mjModel_* model_ = nullptr;  // ReacherModel()
  mjData_* data_ = nullptr;          // one, loaded with a slot's state where mj_step runs
  Rk4Replay replay_;                 // mj_step's arithmetic inline, for every other step
  long mj_step_calls_ = 0;
  std::vector<Slot> slots_;
  std::vector<double> last_reward_, last_reward_dist_, distance_, min_distance_;
  std::vector<int> steps_;
  std::vector<float> obs_;
};

class ReacherTask : public Task {
 public:
  explicit ReacherTask(ReacherOptions options = {});
  static std::shared_ptr<const ReacherTask> FromParams(const TaskParams& params);

  const TaskSpec& spec() const override { return spec_; }
  const ReacherOptions& options() const { return options_; }
  std::unique_ptr<TaskBatch> MakeBatch(int num_envs) const override;
  TaskParams Options() const override;
  std::string StartLabel() const override;
  void SampleState(SplitMix64& rng, bool near_bounds, double* state, float* action) const override;
  bool NearBounds(const double* state) const override;
  void StateFromObservation(const float* obs, double* state) const override;
  void OutOfDistribution(const float* obs, bool starts, double* distance) const override;
  std::vector<PluginPreset> Presets() const override;

 private:
  ReacherOptions options_;
  TaskSpec spec_;
};

}  // namespace symx
