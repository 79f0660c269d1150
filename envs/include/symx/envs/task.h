// The task interface: what the runtime, verify and the trainer know of a task.
// A task is a spec (sizes, bounds, names, metrics: plain data) apart from its
// behaviour (a batch of environments stepped together), as EnvPool splits
// EnvSpec from Env. Tasks are listed in one registry (task_registry.h), keyed
// by the name configs use; docs/tasks.md shows how to add one.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace symx {

class SplitMix64;

// A task's own config keys as read from YAML: key and value text (a list's
// items joined by single spaces), in the order given.
using TaskParams = std::vector<std::pair<std::string, std::string>>;

// A task option the task cannot accept: key() names it, what() says what was
// expected ("expected 'fixed' or 'random_base', got 'x'"). The config reader
// adds the file, line and YAML path.
class TaskOptionError : public std::invalid_argument {
 public:
  TaskOptionError(std::string key, const std::string& what)
      : std::invalid_argument(what), key_(std::move(key)) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// A named run of a task's state vector, e.g. {"q", 5} (what verify reports).
// `elements` names each entry ("q1" .. "q5"); empty: name1 .. nameN (the name
// alone for size 1). episodes.csv's start_* columns use these names.
struct StateBlock {
  std::string name;
  int size = 0;
  std::vector<std::string> elements;
};

// A plugin configuration the task ships under a name (e.g. `reflection` for
// widowx_reach: obs 1, 4, 7, 9 and action 0 negated), for `preset:` in configs.
struct PluginPreset {
  std::string name;
  std::string library;
  TaskParams params;
  std::string about;  // one line for docs and `symx tasks`
};

struct TaskSpec {
  std::string name;                          // the registry key, e.g. "widowx_reach"
  int obs_dim = 0;
  int act_dim = 0;
  std::vector<float> action_low, action_high;  // per component; the runtime clips to them
  int episode_steps = 0;                     // every episode ends by its time limit here
  std::vector<std::string> obs_names;        // one per index, e.g. "ee-goal x"
  std::vector<std::string> action_names;
  std::vector<std::string> metrics;          // per-episode numbers the task reports, e.g. min_distance
  std::string success;                       // what success means, e.g. "min_distance <= 0.05 m"
  std::vector<StateBlock> state_blocks;      // the verify state vector, in order
  std::string near_bounds;                   // where verify's near-bounds states are, e.g.
                                             // "near the +-3.2 joint clip"

  int state_dim() const {
    int n = 0;
    for (const auto& b : state_blocks) n += b.size;
    return n;
  }
  // one name per state entry, in order (StateBlock::elements), e.g. "goal_z"
  std::vector<std::string> StateNames() const;
  // "obs[5] ee-goal z", "action[0] q1 delta"
  std::string ObsName(int i) const;
  std::string ActionName(int i) const;
};

// num_envs environments of one configured task, stepped together over
// contiguous float arrays. Not thread-safe: one per thread.
class TaskBatch {
 public:
  virtual ~TaskBatch() = default;
  virtual int num_envs() const = 0;

  // Starts episode `episode` of run seed `seed` in slot `env` (symx run): the
  // start depends on (seed, episode) only, whatever the batch.
  virtual void Reset(int env, uint64_t seed, uint64_t episode) = 0;
  // Starts training episode `episode` of model seed `seed` (symx train), from
  // streams apart from every evaluation stream.
  virtual void ResetTraining(int env, uint64_t seed, uint64_t episode) = 0;

  // One action (act_dim floats) per slot, one reward per slot. Every slot is
  // checked before any moves (a NaN component, a finished episode: throws,
  // and no slot has stepped). Actions outside the bounds are clipped.
  virtual void Step(const float* actions, float* rewards) = 0;
  virtual float StepOne(int env, const float* action) = 0;

  virtual const float* observations() const = 0;  // num_envs x obs_dim
  virtual int step_count(int env) const = 0;
  virtual bool done(int env) const = 0;       // the episode is over
  virtual bool truncated(int env) const = 0;  // over by the time limit (the trainer bootstraps
                                              // from V of the last observation), not terminal
  // The spec's metrics of the slot's episode so far (since its reset), and
  // whether it counts as a success by the spec's definition.
  virtual void Metrics(int env, double* out) const = 0;
  virtual bool Success(int env) const = 0;

  // verify: the slot's state vector (spec().state_blocks), and putting a slot
  // into a state (step count 0).
  virtual void GetState(int env, double* state) const = 0;
  virtual void SetState(int env, const double* state) = 0;
};

// One configured task (its options applied): the spec, batches, and what
// verify needs to judge a symmetry of it.
class Task {
 public:
  virtual ~Task() = default;
  virtual const TaskSpec& spec() const = 0;
  virtual std::unique_ptr<TaskBatch> MakeBatch(int num_envs) const = 0;

  // The options in effect, every key the task reads (defaults included), as
  // exact text: they go into resolved configs and job fingerprints.
  virtual TaskParams Options() const = 0;
  // A short name of the start distribution, e.g. "fixed" ("start states (fixed, ...)").
  virtual std::string StartLabel() const = 0;

  // verify: a random state and action to try there: interior states keep away
  // from every clip; near_bounds states put the task where a clip may bite.
  // Actions go past the bounds, so the action clip is exercised too.
  virtual void SampleState(SplitMix64& rng, bool near_bounds, double* state, float* action) const = 0;
  // Whether a clip may bite on the next step from this state.
  virtual bool NearBounds(const double* state) const = 0;
  // The state an observation encodes, brought inside the state bounds:
  // SetState then reproduces the observation if the task can produce it.
  virtual void StateFromObservation(const float* obs, double* state) const = 0;
  // How far an observation lies outside the task's own states, per
  // observation index (0 = inside); with starts, outside its reset's starts.
  virtual void OutOfDistribution(const float* obs, bool starts, double* distance) const = 0;

  // Plugin configurations the task ships (configs use them with `preset:`).
  virtual std::vector<PluginPreset> Presets() const { return {}; }
};

}  // namespace symx
