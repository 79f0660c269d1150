#include "symx/runtime/verifier.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "symx/envs/seeding.h"
#include "symx/envs/widowx_reach.h"

namespace symx {
namespace {

using Obs = std::array<float, kObsDim>;
using Action = std::array<float, kActDim>;

// the chain's transform of o, and the observation each link was applied to
Obs Forward(const std::vector<const SymmetryTransform*>& chain, const Obs& o, std::vector<Obs>* stages) {
  Obs x = o;
  if (stages) stages->clear();
  for (const auto* t : chain) {
    if (stages) stages->push_back(x);
    Obs y;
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
    Obs y;
    chain[j]->TransformObsWith(stages[j].data(), x.data(), y.data(), 1);
    x = y;
  }
  return x;
}

Action Back(const std::vector<const SymmetryTransform*>& chain, const std::vector<Obs>& stages,
            const Action& a) {
  Action x = a;
  for (int j = static_cast<int>(chain.size()) - 1; j >= 0; --j) {
    Action y;
    chain[j]->TransformAction(stages[j].data(), x.data(), y.data(), 1);
    x = y;
  }
  return x;
}

using Sample = TaskState;

Sample Draw(SplitMix64& rng, bool near_clip) {
  Sample s;
  for (int j = 0; j < kNumJoints; ++j) s.q[j] = rng.Uniform(-kJointLimit + 0.1, kJointLimit - 0.1);
  for (int k = 0; k < 3; ++k) s.goal[k] = rng.Uniform(kGoalLow[k], kGoalHigh[k]);
  // actions include values beyond [-2, 2], so the action clip is exercised too
  for (int k = 0; k < kActDim; ++k) s.action[k] = static_cast<float>(rng.Uniform(-2.5, 2.5));
  if (near_clip) {
    // q1 within one full step of a limit, and a large base action of either
    // sign (whether it pushes into the clip depends on the action map)
    const double side = rng.Uniform() < 0.5 ? -1.0 : 1.0;
    s.q[0] = side * (kJointLimit - rng.Uniform(0.0, 2.0 * kActionScale[0]));
    s.action[0] = static_cast<float>((rng.Uniform() < 0.5 ? -1.0 : 1.0) * rng.Uniform(1.0, 2.5));
  }
  return s;
}

// a joint one full step (the largest action) from the clip: the clip may bite
bool NearClip(const Sample& s) {
  for (int j = 0; j < kNumJoints; ++j) {
    if (std::abs(s.q[j]) + 2.0 * kActionScale[j] > kJointLimit) return true;
  }
  return false;
}

class Accumulator {
 public:
  Accumulator(std::string name, int dim) { r_.name = std::move(name); r_.per_index.assign(dim, 0.0); }
  void Add(const std::vector<double>& residual, const Sample& s, double tolerance) {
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
      r_.worst_q = s.q;
      r_.worst_goal = s.goal;
      r_.worst_action = s.action;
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

double Outside(double x, double low, double high) { return std::max({0.0, low - x, x - high}); }

// How far the view o^m lies outside the task's own states, per index: its
// goal outside the goal box, and for start states its joints off the starts
// the reset produces (the start pose; q1 in the base range for random_base).
std::vector<double> OutOfDistribution(const Obs& om, bool starts, const WidowXReachOptions& task) {
  std::vector<double> d(kObsDim, 0.0);
  for (int k = 0; k < 3; ++k) d[kObsGoal + k] = Outside(om[kObsGoal + k], kGoalLow[k], kGoalHigh[k]);
  if (starts) {
    for (int j = 0; j < kNumJoints; ++j) {
      const double q = om[kObsJoints + j];
      d[kObsJoints + j] = j == 0 && task.start == StartMode::kRandomBase
                              ? Outside(q, task.base_low, task.base_high)
                              : std::abs(q - kStartPose[j]);
    }
  }
  return d;
}

std::vector<CheckResult> RunChecks(const std::vector<const SymmetryTransform*>& chain,
                                   const std::vector<Sample>& samples, bool judged, bool starts,
                                   const VerifyOptions& options, bool involution) {
  WidowXReachBatch env(2);  // slot 0: the real state, slot 1: the transformed one
  Accumulator realizable("realizable", kObsDim), equivariance("equivariance", kObsDim),
      reward("reward", 1), invol("involution", kObsDim + kActDim),
      in_distribution("in distribution", kObsDim);
  for (const Sample& s : samples) {
    env.SetState(0, s.q.data(), s.goal.data());
    Obs o;
    std::copy(env.observation(0), env.observation(0) + kObsDim, o.begin());
    std::vector<Obs> stages;
    const Obs om = Forward(chain, o, &stages);
    in_distribution.Add(OutOfDistribution(om, starts, options.task), s, options.tolerance);

    // realizable: the state o^m encodes, put into the environment
    double q_m[kNumJoints], goal_m[3];
    StateFromObservation(om.data(), q_m, goal_m);
    for (double& q : q_m) q = std::clamp(q, -kJointLimit, kJointLimit);
    env.SetState(1, q_m, goal_m);
    realizable.Add(AbsDiff(om, env.observation(1)), s, options.tolerance);

    // equivariance and reward: step both with corresponding actions
    const Action a = Back(chain, stages, s.action);
    const float r_real = env.StepOne(0, a.data());
    const float r_m = env.StepOne(1, s.action.data());
    Obs next;
    std::copy(env.observation(0), env.observation(0) + kObsDim, next.begin());
    const Obs expected = ForwardWith(chain, stages, next);  // same group element as at o
    equivariance.Add(AbsDiff(expected, env.observation(1)), s, options.tolerance);
    reward.Add({std::abs(static_cast<double>(r_real) - r_m)}, s, options.tolerance);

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
  for (int n = 0; n < count; ++n) samples.push_back(Draw(rng, near_clip));
  return samples;
}

bool AllWithin(const std::vector<CheckResult>& checks) {
  bool ok = true;
  for (const auto& c : checks) ok = ok && (!c.judged || c.within == c.states);
  return ok;
}

}  // namespace

TaskStateSet StartStates(const WidowXReachOptions& task, uint64_t seed, int count) {
  TaskStateSet set;
  set.name = std::string("start states (") + StartModeName(task.start) + ", seed " + std::to_string(seed) +
             ", episodes 0-" + std::to_string(count - 1) + ")";
  set.starts = true;
  WidowXReachBatch env(1, task);
  SplitMix64 rng(seed ^ 0x57A27ULL);  // the actions tried; the starts come from the task's own streams
  for (int k = 0; k < count; ++k) {
    env.Reset(0, seed, static_cast<uint64_t>(k));
    TaskState s;
    std::copy(env.joints(0), env.joints(0) + kNumJoints, s.q.begin());
    std::copy(env.goal(0), env.goal(0) + 3, s.goal.begin());
    for (int a = 0; a < kActDim; ++a) s.action[a] = static_cast<float>(rng.Uniform(-2.5, 2.5));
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
      if (NearClip(s)) {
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
