#include "symx/envs/episode_runner.h"

#include <cstddef>

namespace symx {
namespace {

void Finish(const TaskBatch& batch, const TaskSpec& spec, int slot, int steps, EpisodeTally& tally) {
  tally.steps = steps;
  tally.truncated = batch.truncated(slot);
  tally.metrics.resize(spec.metrics.size());
  batch.Metrics(slot, tally.metrics.data());
  tally.success = batch.Success(slot);
}

}  // namespace

std::vector<EpisodeTally> PlayEpisodes(TaskBatch& batch, const TaskSpec& spec, const ActFn& act,
                                       const SteppedFn& stepped) {
  const int n = batch.num_envs();
  const int act_dim = spec.act_dim;
  std::vector<EpisodeTally> tallies(n);
  LiveSlots live(n, 1);
  int live_count = n;
  for (int i = 0; i < n; ++i) {
    tallies[i].start.resize(spec.state_dim());
    batch.GetState(i, tallies[i].start.data());
    if (batch.Success(i)) tallies[i].first_success_step = 0;
    if (batch.done(i)) {  // ended before its first step (a task may start in a terminal state)
      live[i] = 0;
      --live_count;
      Finish(batch, spec, i, 0, tallies[i]);
    }
  }
  std::vector<float> actions(static_cast<std::size_t>(n) * act_dim), rewards(n, 0.0f);
  // the time limit bounds the loop even for a task whose done() never turns true
  for (int t = 0; live_count > 0 && t < spec.episode_steps; ++t) {
    act(t, live, actions.data());
    if (live_count == n) {
      batch.Step(actions.data(), rewards.data());
    } else {
      for (int i = 0; i < n; ++i) rewards[i] = live[i] ? batch.StepOne(i, actions.data() + i * act_dim) : 0.0f;
    }
    for (int i = 0; i < n; ++i) {
      if (live[i]) tallies[i].episode_return += rewards[i];
    }
    if (stepped) stepped(t, rewards.data(), live);
    for (int i = 0; i < n; ++i) {
      if (live[i] && tallies[i].first_success_step < 0 && batch.Success(i)) tallies[i].first_success_step = t + 1;
      if (live[i] && batch.done(i)) {
        live[i] = 0;
        --live_count;
        Finish(batch, spec, i, t + 1, tallies[i]);
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    if (live[i]) Finish(batch, spec, i, spec.episode_steps, tallies[i]);
  }
  return tallies;
}

}  // namespace symx
