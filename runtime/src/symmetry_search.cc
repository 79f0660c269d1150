#include "symx/runtime/symmetry_search.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>

#include "symx/envs/seeding.h"

namespace symx {

SignedPermutation SignedPermutation::Identity(int dim) {
  SignedPermutation p;
  for (int i = 0; i < dim; ++i) p.perm.push_back(i);
  p.sign.assign(dim, 1);
  return p;
}

bool SignedPermutation::IsPermutationIdentity() const {
  for (std::size_t i = 0; i < perm.size(); ++i) {
    if (perm[i] != static_cast<int>(i)) return false;
  }
  return true;
}

bool SignedPermutation::IsIdentity() const {
  return IsPermutationIdentity() && std::all_of(sign.begin(), sign.end(), [](int s) { return s == 1; });
}

void SignedPermutation::Apply(const float* in, float* out) const {
  for (std::size_t i = 0; i < perm.size(); ++i) out[i] = static_cast<float>(sign[i]) * in[perm[i]];
}

SignedPermutation SignedPermutation::Then(const SignedPermutation& next) const {
  SignedPermutation r;
  for (std::size_t j = 0; j < next.perm.size(); ++j) {
    r.perm.push_back(perm[next.perm[j]]);
    r.sign.push_back(next.sign[j] * sign[next.perm[j]]);
  }
  return r;
}

LinearCandidate Compose(const LinearCandidate& g, const LinearCandidate& h) {
  return {g.obs.Then(h.obs), h.action.Then(g.action)};
}

namespace {

// "goal x" -> ("goal", 0); no axis: -1
int AxisOf(const std::string& name, std::string* prefix) {
  if (name.size() < 2 || name[name.size() - 2] != ' ') return -1;
  const char c = name.back();
  if (c < 'x' || c > 'z') return -1;
  *prefix = name.substr(0, name.size() - 2);
  return c - 'x';
}

// The index permutation that moves axis a to sigma[a] for every named
// vector, or false if some image has no index of that name.
bool AxisPermutation(const std::vector<std::string>& names, const std::vector<int>& sigma, std::vector<int>* perm) {
  std::map<std::pair<std::string, int>, int> index;
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::string p;
    const int a = AxisOf(names[i], &p);
    if (a >= 0) index[{p, a}] = static_cast<int>(i);
  }
  perm->resize(names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::string p;
    const int a = AxisOf(names[i], &p);
    (*perm)[i] = static_cast<int>(i);
    if (a < 0) continue;
    const auto it = index.find({p, sigma[a]});
    if (it == index.end()) return false;
    (*perm)[i] = it->second;
  }
  return true;
}

// (obs perm, action perm) for each permutation of the axes the names use
std::vector<std::pair<std::vector<int>, std::vector<int>>> AxisPermutations(const TaskSpec& spec, bool permute) {
  int axes = 0;
  for (const auto* names : {&spec.obs_names, &spec.action_names}) {
    for (const auto& n : *names) {
      std::string p;
      axes = std::max(axes, AxisOf(n, &p) + 1);
    }
  }
  std::vector<int> sigma = {0, 1, 2};
  sigma.resize(permute ? axes : 0);
  std::vector<std::pair<std::vector<int>, std::vector<int>>> out;
  do {
    std::vector<int> full = {0, 1, 2};
    std::copy(sigma.begin(), sigma.end(), full.begin());
    std::vector<int> obs, act;
    if (AxisPermutation(spec.obs_names, full, &obs) && AxisPermutation(spec.action_names, full, &act)) {
      out.push_back({obs, act});
    }
  } while (std::next_permutation(sigma.begin(), sigma.end()));
  return out;
}

struct Probe {
  std::vector<double> state;
  std::vector<float> action, obs;
};

double MaxDiff(const float* a, const float* b, int n) {
  double d = 0;
  for (int i = 0; i < n; ++i) {
    const double x = std::abs(static_cast<double>(a[i]) - b[i]);
    d = std::isfinite(x) ? std::max(d, x) : INFINITY;
  }
  return d;
}

}  // namespace

SearchResult SearchSignedPermutations(const Task& task, const SearchOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const TaskSpec& spec = task.spec();
  const int n = spec.obs_dim, m = spec.act_dim;
  const double tol = options.tolerance;
  SearchResult result;
  SearchCounts& counts = result.counts;
  const std::unique_ptr<TaskBatch> env = task.MakeBatch(2);
  const auto obs_of = [&](int slot) { return env->observations() + slot * n; };

  // the prefilter states (interior: no clip bites in one step)
  SplitMix64 rng(options.seed * 2 + 0xD15C0ULL);
  std::vector<Probe> probes(std::max(1, options.prefilter_states));
  for (Probe& p : probes) {
    p.state.resize(spec.state_dim());
    p.action.resize(m);
    task.SampleState(rng, false, p.state.data(), p.action.data());
    env->SetState(0, p.state.data());
    p.obs.assign(obs_of(0), obs_of(0) + n);
  }
  std::vector<double> state_m(spec.state_dim());
  std::vector<float> om(n), am(m), expected(n);

  // one-step equivariance and reward of (obs map, action map) on every probe
  const auto equivariant = [&](const LinearCandidate& c) {
    for (const Probe& p : probes) {
      env->SetState(0, p.state.data());
      c.obs.Apply(p.obs.data(), om.data());
      task.StateFromObservation(om.data(), state_m.data());
      env->SetState(1, state_m.data());
      c.action.Apply(p.action.data(), am.data());  // the view acts p.action; the real state the mapped one
      const float r_real = env->StepOne(0, am.data());
      const float r_m = env->StepOne(1, p.action.data());
      c.obs.Apply(obs_of(0), expected.data());
      if (MaxDiff(expected.data(), obs_of(1), n) > tol || !(std::abs(double{r_real} - r_m) <= tol)) return false;
    }
    return true;
  };

  // indices that cannot tell their sign apart are kept at +1
  std::vector<int> free_obs, free_act;
  for (int i = 0; i < n; ++i) {
    bool zero = true;
    for (const Probe& p : probes) zero = zero && std::abs(p.obs[i]) <= tol;
    (zero ? counts.fixed_obs : free_obs).push_back(i);
  }
  const LinearCandidate identity{SignedPermutation::Identity(n), SignedPermutation::Identity(m)};
  for (int j = 0; j < m; ++j) {
    LinearCandidate flip = identity;
    flip.action.sign[j] = -1;
    (equivariant(flip) ? counts.fixed_actions : free_act).push_back(j);
  }

  const auto axis_perms = AxisPermutations(spec, options.permute_axes);
  counts.axis_permutations = static_cast<int>(axis_perms.size());
  if (free_obs.size() >= 62 ||
      static_cast<int64_t>(axis_perms.size()) * (int64_t{1} << free_obs.size()) > kMaxObsCandidates) {
    throw std::invalid_argument("the search would try " + std::to_string(axis_perms.size()) + " x 2^" +
                                std::to_string(free_obs.size()) + " observation maps, more than " +
                                std::to_string(kMaxObsCandidates) + " (set discover.permute_axes: false?)");
  }
  if (free_act.size() >= 31) throw std::invalid_argument("the search would try 2^" + std::to_string(free_act.size()) + " action sign patterns");

  for (const auto& [obs_perm, act_perm] : axis_perms) {
    for (uint64_t bits = 0; bits < (uint64_t{1} << free_obs.size()); ++bits) {
      SignedPermutation t{obs_perm, std::vector<int>(n, 1)};
      for (std::size_t b = 0; b < free_obs.size(); ++b) {
        if (bits >> b & 1) t.sign[free_obs[b]] = -1;
      }
      ++counts.obs_tried;
      bool realizable = true;
      for (const Probe& p : probes) {
        t.Apply(p.obs.data(), om.data());
        task.StateFromObservation(om.data(), state_m.data());
        env->SetState(1, state_m.data());
        if (MaxDiff(om.data(), obs_of(1), n) > tol) {
          realizable = false;
          break;
        }
      }
      if (!realizable) continue;
      ++counts.obs_realizable;
      for (uint64_t abits = 0; abits < (uint64_t{1} << free_act.size()); ++abits) {
        LinearCandidate c{t, {act_perm, std::vector<int>(m, 1)}};
        for (std::size_t b = 0; b < free_act.size(); ++b) {
          if (abits >> b & 1) c.action.sign[free_act[b]] = -1;
        }
        ++counts.pairs_tried;
        if (!equivariant(c)) continue;
        ++counts.pairs_passed;
        if (!c.IsIdentity()) result.survivors.push_back(c);
      }
    }
  }
  counts.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

std::vector<GroupElement> GenerateGroup(const std::vector<LinearCandidate>& generators, int obs_dim, int act_dim,
                                        std::size_t max_order) {
  std::vector<GroupElement> group = {{{SignedPermutation::Identity(obs_dim), SignedPermutation::Identity(act_dim)}, {}}};
  std::map<LinearCandidate, std::size_t> seen = {{group[0].map, 0}};
  // breadth first: each element times each generator, shortest words first
  for (std::size_t at = 0; at < group.size() && group.size() < max_order; ++at) {
    for (std::size_t g = 0; g < generators.size() && group.size() < max_order; ++g) {
      const LinearCandidate next = Compose(group[at].map, generators[g]);
      if (seen.count(next)) continue;
      std::vector<int> word = group[at].word;
      word.push_back(static_cast<int>(g));
      seen[next] = group.size();
      group.push_back({next, word});
    }
  }
  return group;
}

}  // namespace symx
