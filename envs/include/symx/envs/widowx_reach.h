// The WidowX reach environment, batched: one object steps N environments at
// once over contiguous float arrays. Observation and action layouts are in
// widowx_spec.h. The arm moves kinematically: each step writes the joint
// angles to MuJoCo's qpos and runs mj_kinematics to read the end effector;
// physics is never integrated (as in rl_reach's resetJointState).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "symx/envs/task.h"
#include "symx/envs/widowx_spec.h"

struct mjModel_;
struct mjData_;

namespace symx {

class SplitMix64;

// A NaN action component: slot `env`, component `index` (0..kActDim-1). The
// env rejects it rather than guessing; callers add which model or policy and
// which step produced it.
class BadActionError : public std::invalid_argument {
 public:
  BadActionError(int env, int index);
  int env() const { return env_; }
  int index() const { return index_; }

 private:
  int env_, index_;
};

enum class StartMode { kFixed, kRandomBase };

struct WidowXReachOptions {
  StartMode start = StartMode::kFixed;
  double base_low = -3.141592653589793;  // q1 range of the random_base start
  double base_high = 3.141592653589793;
  int episode_steps = kEpisodeSteps;
  std::string mjcf_path;  // empty: the MJCF built into the library (envs/widowx.xml)
};

// The compiled MuJoCo model, shared read-only by every batch that uses it.
class WidowXModel {
 public:
  // Loads and checks the MJCF (empty path: the built-in one). Throws
  // MujocoError naming the file and what is wrong.
  static std::shared_ptr<const WidowXModel> Load(const std::string& mjcf_path = "");
  ~WidowXModel();
  WidowXModel(const WidowXModel&) = delete;
  WidowXModel& operator=(const WidowXModel&) = delete;

  const mjModel_* model() const { return model_; }
  int ee_site() const { return ee_site_; }
  int goal_mocap() const { return goal_mocap_; }
  const std::array<int, kNumJoints>& qpos_address() const { return qpos_address_; }
  // The bodies from the world to the EE site's body, parents first; empty
  // when one of them has a ball or free joint or is a mocap body (then
  // WidowXKinematics runs the whole of mj_kinematics).
  const std::vector<int>& ee_chain() const { return ee_chain_; }

 private:
  WidowXModel() = default;
  mjModel_* model_ = nullptr;
  std::vector<int> ee_chain_;
  int ee_site_ = -1;
  int goal_mocap_ = -1;
  std::array<int, kNumJoints> qpos_address_{};
};

// Forward kinematics through MuJoCo for one joint vector: the EE position.
// Only the bodies on the EE's chain are posed, with the same MuJoCo functions
// in the same order as mj_kinematics (bit for bit its site_xpos; the geoms,
// inertial frames and other bodies it would also pose are not needed).
// Owns its own mjData; not thread-safe (make one per thread).
class WidowXKinematics {
 public:
  explicit WidowXKinematics(std::shared_ptr<const WidowXModel> model = WidowXModel::Load());
  ~WidowXKinematics();
  WidowXKinematics(const WidowXKinematics&) = delete;
  WidowXKinematics& operator=(const WidowXKinematics&) = delete;

  std::array<double, 3> EndEffector(const double* q);
  // The end effectors of n (1..4) joint vectors q[0..n), four at once in SIMD
  // lanes where the CPU has AVX2 (envs/src/widowx_lanes.h): the same bits as
  // EndEffector on each.
  void EndEffectors(const double* const* q, int n, std::array<double, 3>* ee);
  // the same through the whole of mj_kinematics (the reference of the tests)
  std::array<double, 3> EndEffectorFullKinematics(const double* q);
  // Whether EndEffectors runs four in lanes here (else one by one).
  bool lanes() const;

 private:
  std::shared_ptr<const WidowXModel> model_;
  mjData_* data_ = nullptr;
};

// The task's batch (TaskBatch). Its metrics are min_distance (closest EE-goal
// distance after a step of the episode, m) and final_distance; success is
// min_distance <= 50 mm.
class WidowXReachBatch : public TaskBatch {
 public:
  explicit WidowXReachBatch(int num_envs, WidowXReachOptions options = {});

  int num_envs() const override { return num_envs_; }
  const WidowXReachOptions& options() const { return options_; }

  // Starts episode `episode` of run seed `seed` in slot `env`: the goal (and,
  // for random_base, q1) come from a stream that depends on (seed, episode)
  // only, whatever the batch size.
  void Reset(int env, uint64_t seed, uint64_t episode) override;
  // Starts training episode `episode` of model seed `seed` (symx train): from
  // TrainingEpisodeStream, apart from every evaluation stream of Reset.
  void ResetTraining(int env, uint64_t seed, uint64_t episode) override;
  // Slot i starts episode first_episode + i.
  void ResetAll(uint64_t seed, uint64_t first_episode);
  // Puts slot `env` into a given state (5 joint angles, goal xyz), step count 0.
  void SetState(int env, const double* q, const double* goal);
  // The verify state vector: q1..q5 then goal xyz (8 numbers).
  void SetState(int env, const double* state) override { SetState(env, state, state + kNumJoints); }
  void GetState(int env, double* state) const override;

  // Applies one action (kActDim floats) per slot, all slots at once; writes one
  // reward per slot. Actions are clipped to [-2, 2] (+-inf to the bounds),
  // scaled, and the joints clipped to +-3.2 rad. Every slot is checked before
  // any moves: throws BadActionError for a NaN component and std::logic_error
  // if a slot's episode is over, and then no slot has stepped.
  void Step(const float* actions, float* rewards) override;
  // The same for a single slot.
  float StepOne(int env, const float* action) override;

  const float* observations() const override { return obs_.data(); }  // num_envs x kObsDim
  const float* observation(int env) const { return obs_.data() + env * kObsDim; }
  double distance(int env) const { return distance_[env]; }  // |EE - goal| (m)
  int step_count(int env) const override { return steps_[env]; }
  bool done(int env) const override { return steps_[env] >= options_.episode_steps; }
  bool truncated(int env) const override { return done(env); }  // only the time limit ends an episode
  // closest distance after a step of this episode (+inf before the first step)
  double min_distance(int env) const { return min_distance_[env]; }
  void Metrics(int env, double* out) const override;
  bool Success(int env) const override { return min_distance_[env] <= kSuccessRadius; }
  const double* joints(int env) const { return q_.data() + env * kNumJoints; }
  const double* goal(int env) const { return goal_.data() + env * 3; }
  const double* end_effector(int env) const { return ee_.data() + env * 3; }

 private:
  void ResetFrom(int env, SplitMix64& stream);
  void CheckAction(int env, const float* action) const;
  float StepChecked(int env, const float* action);
  void MoveJoints(int env, const float* action);  // the action's joint step, clipped; one step more
  void UpdateKinematics(int env);
  void Observe(int env, const std::array<double, 3>& ee);  // obs and distance from the EE
  float Reward(int env);                                   // this step's reward; min_distance updated

  int num_envs_;
  WidowXReachOptions options_;
  WidowXKinematics kinematics_;
  std::vector<double> q_, goal_, ee_, distance_, min_distance_;
  std::vector<int> steps_;
  std::vector<float> obs_;
};

// Reward of a step that ends at EE-goal distance d.
inline float ReachReward(double d) { return d >= kRewardThreshold ? static_cast<float>(-d) : 1.0f; }

// The state an observation encodes: joint angles (obs 9-13) and goal (obs
// 6-8). SetState(env, q, goal) then reproduces the observation if it is one
// the environment can produce.
inline void StateFromObservation(const float* obs, double* q, double* goal) {
  for (int j = 0; j < kNumJoints; ++j) q[j] = obs[kObsJoints + j];
  for (int k = 0; k < 3; ++k) goal[k] = obs[kObsGoal + k];
}

// Parses "fixed" / "random_base"; throws std::invalid_argument otherwise.
StartMode ParseStartMode(const std::string& name);
const char* StartModeName(StartMode mode);

}  // namespace symx
