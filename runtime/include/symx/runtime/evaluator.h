// Evaluating one model under one policy: its episodes run in lockstep
// batches, with one batched critic call and one batched actor call per step
// (SymmetryPolicy). Episode k always uses the stream (seed, k), so every
// policy sees the same goals and starts: comparisons are paired.
#pragma once

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "symx/runtime/model.h"
#include "symx/runtime/policy.h"
#include "symx/runtime/run_config.h"

namespace symx {

struct EpisodeResult {
  int episode = 0;
  uint64_t seed = 0;
  double episode_return = 0.0;
  std::vector<double> metrics;  // the task's per-episode metrics (TaskSpec::metrics), e.g. for
                                // widowx_reach min_distance and final_distance (m)
  bool success = false;         // by the task's definition (widowx_reach: min_distance <= 50 mm)
  std::vector<int> wins;        // steps won per candidate (identity first); empty when the
                                // policy averages all views (no view chose the action)
  double mean_value_gap = 0.0;  // mean over steps of V(chosen) - V(identity); NaN when averaged
  int steps = 0;                // control steps taken (fewer than episode_steps if the task ended it)
  int first_success_step = -1;  // first step after which the task's success held; -1: never
  std::vector<double> start;    // the state at the start (TaskSpec::StateNames(): goal, joints)
};

struct JobResult {
  std::string model_set;
  std::string model_file;
  std::string policy;
  std::vector<std::string> candidate_labels;  // identity first
  std::vector<std::string> metric_names;      // the task's TaskSpec::metrics
  std::vector<std::string> start_names;       // the task's TaskSpec::StateNames()
  std::vector<EpisodeResult> episodes;
  ChooseMode choose = ChooseMode::kValue;  // kAverage*: wins and value gap are not recorded
};

class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

// Runs env.episodes episodes of env.task; checks `stop` between steps and throws
// Interrupted when it is set. A failing model or plugin, or a NaN action,
// throws std::runtime_error "policy 'p', episode(s) E, step T: <cause>". `on_steps` (optional) is told how many control
// steps were done, for progress displays.
std::vector<EpisodeResult> EvaluateJob(const ActorCriticModel& model, SymmetryPolicy& policy,
                                       const EnvConfig& env, const std::atomic<bool>* stop = nullptr,
                                       std::atomic<int64_t>* steps_done = nullptr);

}  // namespace symx
