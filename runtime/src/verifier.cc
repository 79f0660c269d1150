#include "symx/runtime/verifier.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "symx/envs/seeding.h"

namespace symx {
namespace {

using Obs = std::vector<float>;
using Action = std::vector<float>;

// the chain's transform of o, and the observation each link was applied to
Obs Forward(const std::vector<const SymmetryTransform*>& chain, const Obs& o, std::vector<Obs>* stages) {
  Obs x = o;
  if (stages) stages->clear();
  for (const auto* t : chain) {
    if (stages) stages->push_back(x);
    Obs y(x.size());
    t->TransformObs(x.data(), y.data(), 1);
    x = y;
  }
  return x;
}

// the transform chosen for the reference stages applied to another observation
Obs ForwardWith(const std::vector<const SymmetryTransform*>& chain, const std::vector<Obs>& stages,
                const Obs& o) {
  Obs x = o;
  for (std::size_t j = 0; j < chain.size(); ++j) {
    Obs y(x.size());
    chain[j]->TransformObsWith(stages[j].data(), x.data(), y.data(), 1);
    x = y;
  }
  return x;
}

Action Back(const std::vector<const SymmetryTransform*>& chain, const std::vector<Obs>& stages,
            const Action& a) {
  Action x = a;
  for (int j = static_cast<int>(chain.size()) - 1; j >= 0; --j) {
    Action y(x.size());
    chain[j]->TransformAction(stages[j].data(), x.data(), y.data(), 1);
    x = y;
  }
  return x;
}

using Sample = TaskState;

Sample Draw(const Task& task, SplitMix64& rng, bool near_clip) {
  Sample s;
  s.state.resize(task.spec().state_dim());
  s.action.resize(task.spec().act_dim);
  task.SampleState(rng, near_clip, s.state.data(), s.action.data());
  return s;
}

class Accumulator {
 public:
  Accumulator(std::string name, int dim) { r_.name = std::move(name); r_.per_index.assign(dim, 0.0); }
  void Add(const std::vector<double>& residual, const Sample& s, double tolerance, int step = -1) {
    ++r_.states;
    double worst = 0;
    int index = 0;
    for (std::size_t i = 0; i < residual.size(); ++i) {
      r_.per_index[i] = std::max(r_.per_index[i], residual[i]);
      if (residual[i] > worst) {
        worst = residual[i];
        index = static_cast<int>(i);
      }
    }
    if (worst <= tolerance) ++r_.within;
    if (worst > r_.max_residual || r_.worst_index < 0) {
      r_.max_residual = worst;
      r_.worst_index = index;
      r_.worst_state = s.state;
      r_.worst_action = s.action;
      r_.worst_step = step;
    }
  }
  CheckResult result(bool judged = true) const {
    CheckResult r = r_;
    r.judged = judged;
    return r;
  }

 private:
  CheckResult r_;
};

template <typename A, typename B>
std::vector<double> AbsDiff(const A& a, const B& b) {
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = std::abs(static_cast<double>(a[i]) - b[i]);
  return d;
}

std::vector<CheckResult> RunChecks(const std::vector<const SymmetryTransform*>& chain,
                                   const std::vector<Sample>& samples, bool judged, bool starts,
                                   const VerifyOptions& options, bool involution) {
  const Task& task = *options.task;
  const TaskSpec& spec = task.spec();
  const int obs_dim = spec.obs_dim;
  const std::unique_ptr<TaskBatch> owned = task.MakeBatch(2);  // slot 0: the real state, slot 1: the transformed one
  TaskBatch& env = *owned;
  const auto observation = [&](int slot) {
    const float* o = env.observations() + slot * obs_dim;
    return Obs(o, o + obs_dim);
  };
  Accumulator realizable("realizable", obs_dim), equivariance("equivariance", obs_dim),
      reward("reward", 1), invol("involution", obs_dim + spec.act_dim),
      in_distribution("in distribution", obs_dim);
  std::vector<double> state_m(spec.state_dim()), outside(obs_dim), state_real(spec.state_dim()),
      scratch(spec.state_dim());
  // never past the episode's end (StepOne refuses a finished episode)
  const int steps = std::clamp(std::min(options.steps, spec.episode_steps > 0 ? spec.episode_steps : options.steps),
                               1, kMaxVerifySteps);
  const bool multi = options.steps > 1;
  uint64_t drawn = 0;
  for (const Sample& s : samples) {
    env.SetState(0, s.state.data());
    const Obs o = observation(0);
    std::vector<Obs> stages;
    const Obs om = Forward(chain, o, &stages);
    task.OutOfDistribution(om.data(), starts, outside.data());
    in_distribution.Add(outside, s, options.tolerance);

    // realizable: the state o^m encodes, put into the environment
    task.StateFromObservation(om.data(), state_m.data());
    env.SetState(1, state_m.data());
    realizable.Add(AbsDiff(om, observation(1)), s, options.tolerance);

    // equivariance and reward: step both with corresponding actions, `steps`
    // times, keeping the group element chosen at s; a step from which a clip
    // may bite (either state near the bounds) ends the run, as near-bounds
    // states are judged apart
    std::vector<double> eq(obs_dim, 0.0);
    double rew = 0;
    int eq_step = 1, rew_step = 1;
    double eq_max = -1;
    SplitMix64 action_rng(options.seed * 0x9E3779B97F4A7C15ULL + (++drawn) * 0xD1B54A32D192ED03ULL + starts);
    Action am = s.action;
    for (int k = 1; k <= steps; ++k) {
      if (k > 1) {
        if (env.done(0) || env.done(1)) break;
        env.GetState(0, state_real.data());
        env.GetState(1, state_m.data());
        if (task.NearBounds(state_real.data()) || task.NearBounds(state_m.data())) break;
        task.SampleState(action_rng, false, scratch.data(), am.data());
      }
      const Action a = Back(chain, stages, am);
      const float r_real = env.StepOne(0, a.data());
      const float r_m = env.StepOne(1, am.data());
      const Obs expected = ForwardWith(chain, stages, observation(0));  // same group element as at o
      const std::vector<double> d = AbsDiff(expected, observation(1));
      const double worst = *std::max_element(d.begin(), d.end());
      if (worst > eq_max) {
        eq_max = worst;
        eq_step = k;
      }
      for (int i = 0; i < obs_dim; ++i) eq[i] = std::max(eq[i], d[i]);
      const double dr = std::abs(static_cast<double>(r_real) - r_m);
      if (dr > rew) {
        rew = dr;
        rew_step = k;
      }
    }
    equivariance.Add(eq, s, options.tolerance, multi ? eq_step : -1);
    reward.Add({rew}, s, options.tolerance, multi ? rew_step : -1);

    if (involution) {
      std::vector<Obs> stages2;
      const Obs back = Forward(chain, om, &stages2);
      const Action a2 = Back(chain, stages2, Back(chain, stages, s.action));
      std::vector<double> d = AbsDiff(back, o);
      const auto da = AbsDiff(a2, s.action);
      d.insert(d.end(), da.begin(), da.end());
      invol.Add(d, s, options.tolerance);
    }
  }
  std::vector<CheckResult> out = {realizable.result(judged), equivariance.result(judged),
                                  reward.result(judged)};
  if (involution) out.push_back(invol.result(judged));
  out.push_back(in_distribution.result(judged && options.judge_distribution));
  return out;
}

std::vector<Sample> DrawSamples(const VerifyOptions& options, bool near_clip, int count) {
  SplitMix64 rng(options.seed * 2 + (near_clip ? 1 : 0) + 0x9E37ULL);
  std::vector<Sample> samples;
  samples.reserve(count);
  for (int n = 0; n < count; ++n) samples.push_back(Draw(*options.task, rng, near_clip));
  return samples;
}

bool AllWithin(const std::vector<CheckResult>& checks) {
  bool ok = true;
  for (const auto& c : checks) ok = ok && (!c.judged || c.within == c.states);
  return ok;
}

}  // namespace

TaskStateSet StartStates(const Task& task, uint64_t seed, int count) {
  TaskStateSet set;
  set.name = "start states (" + task.StartLabel() + ", seed " + std::to_string(seed) + ", episodes 0-" +
             std::to_string(count - 1) + ")";
  set.starts = true;
  const TaskSpec& spec = task.spec();
  const std::unique_ptr<TaskBatch> env = task.MakeBatch(1);
  SplitMix64 rng(seed ^ 0x57A27ULL);  // the actions tried; the starts come from the task's own streams
  // actions a quarter of the action range past each bound (widowx_reach: [-2.5, 2.5])
  for (int k = 0; k < count; ++k) {
    env->Reset(0, seed, static_cast<uint64_t>(k));
    TaskState s;
    s.state.resize(spec.state_dim());
    env->GetState(0, s.state.data());
    s.action.resize(spec.act_dim);
    for (int a = 0; a < spec.act_dim; ++a) {
      const double margin = 0.125 * (spec.action_high[a] - spec.action_low[a]);
      s.action[a] = static_cast<float>(rng.Uniform(spec.action_low[a] - margin, spec.action_high[a] + margin));
    }
    set.states.push_back(s);
  }
  return set;
}

std::vector<int> VerifyBatchSizes(const VerifyOptions& options) {
  std::vector<int> sizes = {1, 7, 13, std::clamp(options.run_batch, 1, kMaxVerifyBatch)};
  std::sort(sizes.begin(), sizes.end());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  return sizes;
}

VerifyReport VerifySymmetry(const std::string& label, const std::vector<const SymmetryTransform*>& chain,
                            const VerifyOptions& options, const std::vector<TaskStateSet>& task_sets) {
  VerifyReport report;
  report.label = label;
  bool involution = !chain.empty();
  for (const auto* t : chain) {
    involution = involution && t->claims_involution();
    report.state_dependent = report.state_dependent || t->state_dependent();
  }
  involution = involution && chain.size() == 1;  // a composition of involutions need not be one
  report.interior = RunChecks(chain, DrawSamples(options, false, options.states), true, false, options,
                              involution);
  report.interior.push_back(CheckBatchConsistency(chain, options));
  if (options.clip_states > 0) {
    report.near_clip = RunChecks(chain, DrawSamples(options, true, options.clip_states), false, false,
                                 options, involution);
  }
  report.passed = AllWithin(report.interior);
  for (const auto& set : task_sets) {
    StateSetReport r;
    r.name = set.name;
    std::vector<Sample> away;
    for (const auto& s : set.states) {
      if (options.task->NearBounds(s.state.data())) {
        ++r.near_clip;
      } else {
        away.push_back(s);
      }
    }
    r.checks = RunChecks(chain, away, true, set.starts, options, involution);
    report.passed = report.passed && AllWithin(r.checks);
    report.task_sets.push_back(std::move(r));
  }
  return report;
}

}  // namespace symx
