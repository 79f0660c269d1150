// Checks that a plugin (or a composition of plugins) really is a symmetry of
// a task (envs/task.h: the config's env.task), on many sampled states:
//  - realizable: the transformed observation is one the environment produces
//    (put the environment into the state it encodes and compare);
//  - equivariant: stepping the transformed state with an action gives the
//    same transform of stepping the real state with the mapped-back action;
//  - reward invariant: both steps earn the same reward;
//  - involution, for plugins that claim it: T(T(o)) = o and the action map
//    undoes itself;
//  - in distribution: the view is a state the task itself produces (goal in
//    the goal box; for start states, a start the task's reset produces).
//    Reported, and judged only with judge_distribution;
//  - batch consistency: every transform called on batches of several sizes,
//    rows shuffled, gives each row its single-row result, all finite.
// The task samples the states: interior ones keep away from every clip
// (widowx_reach: every joint 0.1 rad from the +-3.2 clip); near-clip ones put
// it where a clip may bite (q1 within one step of it, where rotation stops
// being exact).
// Start states (the task's reset) and states a model visits are judged too.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "symx/envs/task.h"
#include "symx/envs/widowx_task.h"
#include "symx/runtime/plugin_loader.h"

namespace symx {

struct VerifyOptions {
  int states = 2000;          // interior states
  // consecutive steps from each state, with the same group element and fresh
  // sampled actions (1: one step, as the paper's kinematic task needs)
  int steps = 1;
  int clip_states = 500;      // states near the joint clip (0: that check is skipped)
  double tolerance = 1e-4;    // max abs residual per index
  uint64_t seed = 0;
  // batch consistency: batch sizes 1, 7, 13 and this one (the run's batch:
  // env.batch, else env.episodes), capped at kMaxVerifyBatch
  int run_batch = 100;
  bool judge_distribution = false;  // "in distribution" decides PASS/FAIL (default: warned)
  // the task and its options (e.g. start mode: which starts the reset produces)
  std::shared_ptr<const Task> task = std::make_shared<const WidowXReachTask>();
  bool json = false;                // report as one JSON object (verify_command)
  bool isolate = false;             // run plugins in a child process (not yet wired)
  std::string model;                // roll out this model's base policy and check the visited states
  int model_episodes = 5;
  // the `verify:` keys the command line set (they override the config's)
  std::vector<std::string> from_cli;
  int threads = 0;                  // transforms checked at once (0: the config's threads)
  bool progress = true;             // progress line on stderr when it is a terminal
};

inline constexpr int kMaxVerifyBatch = 65536;
inline constexpr int kMaxVerifySteps = 1000;

struct CheckResult {
  std::string name;   // realizable, equivariance, reward, involution, in distribution, batch consistency
  bool judged = true;                     // counts for PASS/FAIL (otherwise reported only)
  int states = 0, within = 0;             // sampled (rows, for batch consistency), within tolerance
  double max_residual = 0;
  std::vector<double> per_index;          // max residual per observation (or action) index
  int worst_index = -1;                   // -1: nothing was checked
  int worst_step = -1;                    // equivariance, reward: the step (1..steps) of the worst
                                          // residual; -1 for the other checks
  // the worst state (the task's state vector, TaskSpec::state_blocks) and the action tried
  std::vector<double> worst_state;
  std::vector<float> worst_action;
  std::string worst_detail;               // batch consistency: which call, batch size and row
};

// A state of the task (TaskSpec::state_blocks, e.g. joints then goal) and the
// action verify tries there.
struct TaskState {
  std::vector<double> state;
  std::vector<float> action;
};

// States the task really visits (starts of its reset, or a model's rollouts).
struct TaskStateSet {
  std::string name;                // "start states (fixed, seed 0)", "visited by m.pt (5 episodes)"
  bool starts = false;             // in distribution means: a start the reset produces
  std::vector<TaskState> states;
};

struct StateSetReport {
  std::string name;
  int near_clip = 0;               // states within one step of the joint clip, left out
  std::vector<CheckResult> checks;
};

struct VerifyReport {
  std::string label;                      // plugin name or "a+b"
  bool state_dependent = false;
  std::vector<CheckResult> interior;      // checks on interior states (and batch consistency)
  std::vector<CheckResult> near_clip;     // the same checks near the clip (reported, not judged;
                                          // empty when clip_states is 0)
  std::vector<StateSetReport> task_sets;  // start states, visited states (judged)
  bool passed = false;                    // every judged check within tolerance everywhere
};

// chain: transforms applied left to right to the observation
VerifyReport VerifySymmetry(const std::string& label, const std::vector<const SymmetryTransform*>& chain,
                            const VerifyOptions& options, const std::vector<TaskStateSet>& task_sets = {});

// The first `count` start states of the task's reset for run seed `seed`
// (episode k = start of episode k), each with an action drawn from [-2.5, 2.5].
TaskStateSet StartStates(const Task& task, uint64_t seed, int count);

// The batch sizes batch consistency uses for these options (sorted, unique).
std::vector<int> VerifyBatchSizes(const VerifyOptions& options);

// Batch consistency of a chain (verify_batch.cc): every link's transform_obs,
// transform_obs_with and transform_action and the chain as a whole, on
// batches of each size with rows in shuffled order, against single-row calls.
CheckResult CheckBatchConsistency(const std::vector<const SymmetryTransform*>& chain,
                                  const VerifyOptions& options);

// Human-readable report (verify_report.cc).
std::string FormatReport(const VerifyReport& report, const VerifyOptions& options);
// One transform as a JSON object (the "transforms" items of `symx verify --json`).
std::string ReportJson(const VerifyReport& report, const TaskSpec& spec);
// The whole `symx verify --json` object: settings, every transform, verdict.
std::string VerifyJson(const std::string& config, const VerifyOptions& options,
                       const std::vector<VerifyReport>& reports, int exit_status);
// "obs[5] ee-goal z", "action[0]", "reward", "-" (nothing checked)
std::string IndexName(const CheckResult& check, const TaskSpec& spec);

}  // namespace symx
