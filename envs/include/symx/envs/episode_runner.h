// The one episode loop: plays the episodes in every slot of a batch to their
// ends. symx run (runtime/evaluator.cc) and the trainer's evaluation
// (models/a2c_evaluate.cc) both use it, so there is one definition of an
// episode's return, its metrics and its success.
//
// A slot is stepped until the task says it is done: at its time limit, or
// earlier where the task ends an episode (a terminal state, e.g. point_mass
// with terminate: true). Its metrics and success are read when it ends.
#pragma once

#include <functional>
#include <vector>

#include "symx/envs/task.h"

namespace symx {

struct EpisodeTally {
  double episode_return = 0.0;
  int steps = 0;            // control steps taken (< episode_steps when the task ended it early)
  bool truncated = false;   // ended by the time limit (not in a terminal state)
  std::vector<double> metrics;  // TaskSpec::metrics, at the episode's end
  bool success = false;         // by the task's definition
  // The first control step after which Success() held (0: at the start), -1
  // for never: when the episode would have counted as a success, had it ended
  // there (widowx_reach: the first step within 50 mm).
  int first_success_step = -1;
  std::vector<double> start;    // the state at the start (TaskSpec::state_blocks)
};

// live[i] != 0: slot i is still in its episode at this step.
using LiveSlots = std::vector<char>;
// Fills the actions of every slot (num_envs x act_dim) for the batch's current
// observations at control step `step`; rows of finished slots are not used.
using ActFn = std::function<void(int step, const LiveSlots& live, float* actions)>;
// Told each step's rewards (one per slot; 0 for a finished slot) and which
// slots took that step (live before the step).
using SteppedFn = std::function<void(int step, const float* rewards, const LiveSlots& live)>;

// Every slot must have been reset. Steps the whole batch at once while every
// slot is live and each live slot alone once some have ended. Returns one
// tally per slot. Errors of the task (a NaN action) propagate.
std::vector<EpisodeTally> PlayEpisodes(TaskBatch& batch, const TaskSpec& spec, const ActFn& act,
                                       const SteppedFn& stepped = {});

}  // namespace symx
