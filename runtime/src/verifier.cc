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

struct Sample {
  std::array<double, kNumJoints> q;
  std::array<double, 3> goal;
  Action action;
};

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
  CheckResult result() const { return r_; }

 private:
  CheckResult r_;
};

template <typename A, typename B>
std::vector<double> AbsDiff(const A& a, const B& b) {
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = std::abs(static_cast<double>(a[i]) - b[i]);
  return d;
}

std::vector<CheckResult> RunChecks(const std::vector<const SymmetryTransform*>& chain, int count,
                                   bool near_clip, const VerifyOptions& options, bool involution) {
  SplitMix64 rng(options.seed * 2 + (near_clip ? 1 : 0) + 0x9E37ULL);
  WidowXReachBatch env(2);  // slot 0: the real state, slot 1: the transformed one
  Accumulator realizable("realizable", kObsDim), equivariance("equivariance", kObsDim),
      reward("reward", 1), invol("involution", kObsDim + kActDim);
  for (int n = 0; n < count; ++n) {
    const Sample s = Draw(rng, near_clip);
    env.SetState(0, s.q.data(), s.goal.data());
    Obs o;
    std::copy(env.observation(0), env.observation(0) + kObsDim, o.begin());
    std::vector<Obs> stages;
    const Obs om = Forward(chain, o, &stages);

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
  std::vector<CheckResult> out = {realizable.result(), equivariance.result(), reward.result()};
  if (involution) out.push_back(invol.result());
  return out;
}

const char* kObsNames[kObsDim] = {"ee-shoulder x", "ee-shoulder y", "ee-shoulder z", "ee-goal x",
                                  "ee-goal y",     "ee-goal z",     "goal x",        "goal y",
                                  "goal z",        "q1",            "q2",            "q3",
                                  "q4",            "q5",            "joint_6"};

std::string IndexName(const CheckResult& c) {
  if (c.name == "reward") return "reward";
  if (c.worst_index < kObsDim) return "obs[" + std::to_string(c.worst_index) + "] " + kObsNames[c.worst_index];
  return "action[" + std::to_string(c.worst_index - kObsDim) + "]";
}

}  // namespace

VerifyReport VerifySymmetry(const std::string& label, const std::vector<const SymmetryTransform*>& chain,
                            const VerifyOptions& options) {
  VerifyReport report;
  report.label = label;
  bool involution = !chain.empty();
  for (const auto* t : chain) {
    involution = involution && t->claims_involution();
    report.state_dependent = report.state_dependent || t->state_dependent();
  }
  involution = involution && chain.size() == 1;  // a composition of involutions need not be one
  report.interior = RunChecks(chain, options.states, false, options, involution);
  report.near_clip = RunChecks(chain, options.clip_states, true, options, involution);
  report.passed = true;
  for (const auto& c : report.interior) report.passed = report.passed && c.within == c.states;
  return report;
}

std::string FormatReport(const VerifyReport& r, const VerifyOptions& options) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof(line), "%s: %s (tolerance %.1e%s)\n", r.label.c_str(), r.passed ? "PASS" : "FAIL",
                options.tolerance, r.state_dependent ? ", state-dependent" : "");
  out += line;
  auto table = [&](const std::vector<CheckResult>& checks, const char* title) {
    std::snprintf(line, sizeof(line), "  %-28s %-13s %-12s %s\n", title, "within tol", "max resid", "worst at");
    out += line;
    for (const auto& c : checks) {
      std::snprintf(line, sizeof(line), "  %-28s %5d/%-7d %-12.3e %s\n", c.name.c_str(), c.within, c.states,
                    c.max_residual, IndexName(c).c_str());
      out += line;
    }
  };
  table(r.interior, "interior states");
  table(r.near_clip, "near the +-3.2 joint clip");
  for (const auto& c : r.interior) {
    if (c.name == "reward") continue;
    std::string per;
    for (std::size_t i = 0; i < c.per_index.size(); ++i) {
      std::snprintf(line, sizeof(line), "%s%.1e", i ? " " : "", c.per_index[i]);
      per += line;
    }
    out += "  per-index max residual, " + c.name + ": [" + per + "]\n";
  }
  if (!r.passed) {
    for (const auto& c : r.interior) {
      if (c.within == c.states) continue;
      std::snprintf(line, sizeof(line),
                    "  worst %s state: q = (%.4f, %.4f, %.4f, %.4f, %.4f), goal = (%.4f, %.4f, %.4f), "
                    "action = (%.3f, %.3f, %.3f, %.3f, %.3f, %.3f): residual %.3e at %s\n",
                    c.name.c_str(), c.worst_q[0], c.worst_q[1], c.worst_q[2], c.worst_q[3], c.worst_q[4],
                    c.worst_goal[0], c.worst_goal[1], c.worst_goal[2], c.worst_action[0], c.worst_action[1],
                    c.worst_action[2], c.worst_action[3], c.worst_action[4], c.worst_action[5],
                    c.max_residual, IndexName(c).c_str());
      out += line;
    }
  }
  return out;
}

}  // namespace symx
