#include "symx/envs/widowx_task.h"

#include <algorithm>
#include <cmath>

#include "symx/envs/seeding.h"
#include "symx/envs/task_registry.h"

namespace symx {
namespace {

TaskSpec WidowXSpec(const WidowXReachOptions& options) {
  TaskSpec s;
  s.name = "widowx_reach";
  s.obs_dim = kObsDim;
  s.act_dim = kActDim;
  s.action_low.assign(kActDim, kActionLow);
  s.action_high.assign(kActDim, kActionHigh);
  s.episode_steps = options.episode_steps;
  s.obs_names = {"ee-shoulder x", "ee-shoulder y", "ee-shoulder z", "ee-goal x", "ee-goal y",
                 "ee-goal z",     "goal x",        "goal y",        "goal z",    "q1",
                 "q2",            "q3",            "q4",            "q5",        "joint_6"};
  s.action_names = {"q1 delta", "q2 delta", "q3 delta", "q4 delta", "q5 delta", "gripper (unused)"};
  s.metrics = {"min_distance", "final_distance"};
  s.success = "min_distance <= 0.05 m (EE within 50 mm of the goal after some step)";
  s.state_blocks = {{"q", kNumJoints, {"q1", "q2", "q3", "q4", "q5"}}, {"goal", 3, {"goal_x", "goal_y", "goal_z"}}};
  s.near_bounds = "near the +-3.2 joint clip";
  return s;
}

}  // namespace

WidowXReachTask::WidowXReachTask(WidowXReachOptions options)
    : options_(std::move(options)), spec_(WidowXSpec(options_)) {}

std::shared_ptr<const WidowXReachTask> WidowXReachTask::FromParams(const TaskParams& params) {
  WidowXReachOptions o;
  if (const std::string* start = FindParam(params, "start")) {
    try {
      o.start = ParseStartMode(*start);
    } catch (const std::invalid_argument& e) {
      throw TaskOptionError("start", e.what());
    }
  }
  if (const std::string* range = FindParam(params, "base_range")) {
    const std::vector<double> r = ParamDoubles("base_range", *range);
    if (r.size() != 2 || !(r[0] <= r[1])) throw TaskOptionError("base_range", "expected [low, high] with low <= high");
    // q1 starts inside the joint limit (a huge range overflows into NaN states)
    if (r[0] < -kJointLimit || r[1] > kJointLimit) {
      throw TaskOptionError("base_range", "expected a q1 range within the joint limit [-3.2, 3.2] rad, got [" +
                                              ExactText(r[0]) + ", " + ExactText(r[1]) + "]");
    }
    o.base_low = r[0];
    o.base_high = r[1];
  }
  return std::make_shared<const WidowXReachTask>(o);
}

std::unique_ptr<TaskBatch> WidowXReachTask::MakeBatch(int num_envs) const {
  return std::make_unique<WidowXReachBatch>(num_envs, options_);
}

TaskParams WidowXReachTask::Options() const {
  return {{"start", StartModeName(options_.start)},
          {"base_range", ExactText(options_.base_low) + " " + ExactText(options_.base_high)}};
}

void WidowXReachTask::SampleState(SplitMix64& rng, bool near_bounds, double* state, float* action) const {
  double* q = state;
  double* goal = state + kNumJoints;
  for (int j = 0; j < kNumJoints; ++j) q[j] = rng.Uniform(-kJointLimit + 0.1, kJointLimit - 0.1);
  for (int k = 0; k < 3; ++k) goal[k] = rng.Uniform(kGoalLow[k], kGoalHigh[k]);
  // actions include values beyond [-2, 2], so the action clip is exercised too
  for (int k = 0; k < kActDim; ++k) action[k] = static_cast<float>(rng.Uniform(-2.5, 2.5));
  if (near_bounds) {
    // q1 within one full step of a limit, and a large base action of either
    // sign (whether it pushes into the clip depends on the action map)
    const double side = rng.Uniform() < 0.5 ? -1.0 : 1.0;
    q[0] = side * (kJointLimit - rng.Uniform(0.0, 2.0 * kActionScale[0]));
    action[0] = static_cast<float>((rng.Uniform() < 0.5 ? -1.0 : 1.0) * rng.Uniform(1.0, 2.5));
  }
}

// a joint one full step (the largest action) from the clip: the clip may bite
bool WidowXReachTask::NearBounds(const double* state) const {
  for (int j = 0; j < kNumJoints; ++j) {
    if (std::abs(state[j]) + 2.0 * kActionScale[j] > kJointLimit) return true;
  }
  return false;
}

void WidowXReachTask::StateFromObservation(const float* obs, double* state) const {
  symx::StateFromObservation(obs, state, state + kNumJoints);
  for (int j = 0; j < kNumJoints; ++j) state[j] = std::clamp(state[j], -kJointLimit, kJointLimit);
}

// The view's goal outside the goal box, and for start states its joints off
// the starts the reset produces (the start pose; q1 in the base range for
// random_base).
void WidowXReachTask::OutOfDistribution(const float* obs, bool starts, double* d) const {
  std::fill(d, d + kObsDim, 0.0);
  for (int k = 0; k < 3; ++k) d[kObsGoal + k] = DistanceOutside(obs[kObsGoal + k], kGoalLow[k], kGoalHigh[k]);
  if (!starts) return;
  for (int j = 0; j < kNumJoints; ++j) {
    const double q = obs[kObsJoints + j];
    d[kObsJoints + j] = j == 0 && options_.start == StartMode::kRandomBase
                            ? DistanceOutside(q, options_.base_low, options_.base_high)
                            : std::abs(q - kStartPose[j]);
  }
}

std::vector<PluginPreset> WidowXReachTask::Presets() const {
  return {
      {"reflection", "reflection", {{"obs_negate", "1 4 7 9"}, {"action_negate", "0"}},
       "the paper's reflection across the x-z plane: y of EE-shoulder, EE-goal and goal, q1, and action 0"},
      {"full_mirror", "reflection", {{"obs_negate", "1 4 7 9 13"}, {"action_negate", "0 4"}},
       "the reflection with the wrist roll q5 mirrored too"},
      {"rotation", "rotation", {{"vectors", "0 3 6"}, {"angle_index", "9"}},
       "the paper's rotation about the base axis by -q1 (to q1 = 0)"},
  };
}

}  // namespace symx
