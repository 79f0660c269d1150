#include "symx/runtime/evaluator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "symx/envs/episode_runner.h"

namespace symx {
namespace {

// "policy 'p', episode 3, step 17" (or "episodes 0-99" for a whole batch)
std::string Where(const SymmetryPolicy& policy, int first, int last, int step) {
  std::string out = policy.name().empty() ? std::string("policy") : "policy '" + policy.name() + "'";
  out += first == last ? ", episode " + std::to_string(first)
                       : ", episodes " + std::to_string(first) + "-" + std::to_string(last);
  return out + ", step " + std::to_string(step);
}

}  // namespace

std::vector<EpisodeResult> EvaluateJob(const ActorCriticModel& model, SymmetryPolicy& policy,
                                       const EnvConfig& env, const std::atomic<bool>* stop,
                                       std::atomic<int64_t>* steps_done) {
  const int total = env.episodes;
  const int batch = env.batch > 0 ? std::min(env.batch, total) : total;
  const int K1 = policy.num_candidates();
  // only the value mode has one view that chose each action; the average modes record no wins
  const bool has_winner = ChoosesOneView(policy.mode());
  std::vector<EpisodeResult> results(total);
  const TaskSpec& spec = env.task->spec();
  const int act_dim = spec.act_dim;
  const std::unique_ptr<TaskBatch> owned = env.task->MakeBatch(batch);
  TaskBatch& sim = *owned;
  std::vector<StepChoice> choices(batch);

  for (int first = 0; first < total; first += batch) {
    const int n = std::min(batch, total - first);
    // the last batch may be short: the spare slots replay episodes and are ignored
    for (int i = 0; i < batch; ++i) sim.Reset(i, env.seed, first + std::min(i, n - 1));
    for (int i = 0; i < n; ++i) {
      EpisodeResult& r = results[first + i];
      r.episode = first + i;
      r.seed = env.seed;
      r.wins.assign(has_winner ? K1 : 0, 0);
    }
    auto act = [&](int t, const LiveSlots& live, float* actions) {
      if (stop != nullptr && stop->load(std::memory_order_relaxed)) throw Interrupted();
      try {
        policy.Act(model, sim.observations(), batch, actions, choices.data());
      } catch (const Interrupted&) {
        throw;
      } catch (const std::exception& e) {
        throw std::runtime_error(Where(policy, first, first + n - 1, t) + ": " + e.what());
      }
      for (int i = 0; i < n * act_dim; ++i) {
        // the model and plugins check theirs; this is the last guard
        if (live[i / act_dim] && !std::isfinite(actions[i])) {
          throw std::runtime_error(Where(policy, first + i / act_dim, first + i / act_dim, t) + ": model " +
                                   model.path() + ": the action is NaN or Inf at index " +
                                   std::to_string(i % act_dim));
        }
      }
    };
    auto stepped = [&](int, const float*, const LiveSlots& live) {
      int took = 0;
      for (int i = 0; i < n; ++i) {
        if (!live[i]) continue;
        ++took;
        if (has_winner) {
          EpisodeResult& r = results[first + i];
          r.wins[choices[i].winner] += 1;
          r.mean_value_gap += choices[i].value_gap;
        }
      }
      if (steps_done != nullptr) steps_done->fetch_add(took, std::memory_order_relaxed);
    };
    const std::vector<EpisodeTally> tallies = PlayEpisodes(sim, spec, act, stepped);
    for (int i = 0; i < n; ++i) {
      EpisodeResult& r = results[first + i];
      const EpisodeTally& tally = tallies[i];
      r.episode_return = tally.episode_return;
      r.metrics = tally.metrics;
      r.success = tally.success;
      r.steps = tally.steps;
      r.first_success_step = tally.first_success_step;
      r.start = tally.start;
      r.mean_value_gap = has_winner && tally.steps > 0 ? r.mean_value_gap / tally.steps
                                                       : std::numeric_limits<double>::quiet_NaN();
    }
  }
  return results;
}

}  // namespace symx
