#include "symx/runtime/evaluator.h"

#include <algorithm>
#include <limits>

#include "symx/envs/widowx_reach.h"

namespace symx {

std::vector<EpisodeResult> EvaluateJob(const ActorCriticModel& model, SymmetryPolicy& policy,
                                       const EnvConfig& env, const std::atomic<bool>* stop,
                                       std::atomic<int64_t>* steps_done) {
  const int total = env.episodes;
  const int batch = env.batch > 0 ? std::min(env.batch, total) : total;
  const int K1 = policy.num_candidates();
  std::vector<EpisodeResult> results(total);
  WidowXReachBatch sim(batch, env.options);
  std::vector<float> actions(static_cast<std::size_t>(batch) * kActDim), rewards(batch);
  std::vector<StepChoice> choices(batch);

  for (int first = 0; first < total; first += batch) {
    const int n = std::min(batch, total - first);
    // the last batch may be short: the spare slots replay episodes and are ignored
    for (int i = 0; i < batch; ++i) sim.Reset(i, env.seed, first + std::min(i, n - 1));
    for (int i = 0; i < n; ++i) {
      EpisodeResult& r = results[first + i];
      r.episode = first + i;
      r.seed = env.seed;
      r.wins.assign(K1, 0);
      r.min_distance = std::numeric_limits<double>::infinity();  // distances after steps count
    }
    for (int t = 0; t < env.options.episode_steps; ++t) {
      if (stop != nullptr && stop->load(std::memory_order_relaxed)) throw Interrupted();
      policy.Act(model, sim.observations(), batch, actions.data(), choices.data());
      sim.Step(actions.data(), rewards.data());
      for (int i = 0; i < n; ++i) {
        EpisodeResult& r = results[first + i];
        r.episode_return += rewards[i];
        r.min_distance = std::min(r.min_distance, sim.distance(i));
        r.wins[choices[i].winner] += 1;
        r.mean_value_gap += choices[i].value_gap;
      }
      if (steps_done != nullptr) steps_done->fetch_add(n, std::memory_order_relaxed);
    }
    for (int i = 0; i < n; ++i) {
      EpisodeResult& r = results[first + i];
      r.final_distance = sim.distance(i);
      r.success = r.min_distance <= kSuccessRadius;
      r.mean_value_gap /= env.options.episode_steps;
    }
  }
  return results;
}

}  // namespace symx
