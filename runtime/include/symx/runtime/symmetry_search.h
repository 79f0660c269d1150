// The search of `symx discover` (docs/discover.md): signed permutations of a
// task's observation and action indices, prefiltered cheaply on a few states
// before the real verifier sees the survivors.
//
// The family: every sign pattern of the observation, composed with each
// permutation of the xyz axes that the index names allow ("goal x" <-> "goal y"
// for every vector at once, actions with axis names alike), and every sign
// pattern of the action. Indices that cannot tell a sign apart are kept fixed
// (an observation that is 0 on every prefilter state, an action component with
// no effect), so that the found maps are not counted twice per such index.
// The obs part is judged alone first (realizable on every prefilter state),
// then each survivor with every action part (one-step equivariance and
// reward), so the cost is axes x 2^n + realizable x 2^m, not 2^(n+m).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "symx/envs/task.h"

namespace symx {

// out[i] = sign[i] * in[perm[i]] (the permutation plugin's convention)
struct SignedPermutation {
  std::vector<int> perm;
  std::vector<int> sign;

  static SignedPermutation Identity(int dim);
  bool IsIdentity() const;
  bool IsPermutationIdentity() const;
  void Apply(const float* in, float* out) const;
  // this map, then `next`
  SignedPermutation Then(const SignedPermutation& next) const;
  bool operator==(const SignedPermutation& o) const { return perm == o.perm && sign == o.sign; }
  bool operator<(const SignedPermutation& o) const { return perm != o.perm ? perm < o.perm : sign < o.sign; }
};

// A candidate symmetry: obs maps the observation to the view, action maps the
// view's action back to the real one (TransformAction of the permutation plugin).
struct LinearCandidate {
  SignedPermutation obs, action;
  bool IsIdentity() const { return obs.IsIdentity() && action.IsIdentity(); }
  bool operator==(const LinearCandidate& o) const { return obs == o.obs && action == o.action; }
  bool operator<(const LinearCandidate& o) const { return obs == o.obs ? action < o.action : obs < o.obs; }
};

// g then h on the observation (the chain [g, h]): obs h.obs o g.obs, action
// g.action o h.action (the way back runs the chain in reverse).
LinearCandidate Compose(const LinearCandidate& g, const LinearCandidate& h);

struct SearchOptions {
  int prefilter_states = 16;
  bool permute_axes = true;
  double tolerance = 1e-4;
  uint64_t seed = 0;
};

inline constexpr int64_t kMaxObsCandidates = int64_t{1} << 22;

struct SearchCounts {
  int axis_permutations = 1;        // permutations of the axes the names allow (identity included)
  std::vector<int> fixed_obs;       // indices 0 on every prefilter state: sign kept
  std::vector<int> fixed_actions;   // action indices with no effect: sign kept
  int64_t obs_tried = 0, obs_realizable = 0;
  int64_t pairs_tried = 0, pairs_passed = 0;  // (obs, action) pairs, identity included
  double seconds = 0;
};

struct SearchResult {
  std::vector<LinearCandidate> survivors;  // realizable and one-step equivariant, identity excluded
  SearchCounts counts;
};

// Throws std::invalid_argument if the family exceeds kMaxObsCandidates.
SearchResult SearchSignedPermutations(const Task& task, const SearchOptions& options);

// The group the candidates generate (closure under Compose; the identity
// first), with each element's word in the generators (indices into
// `generators`; empty: the identity). Stops at max_order elements.
struct GroupElement {
  LinearCandidate map;
  std::vector<int> word;
};
std::vector<GroupElement> GenerateGroup(const std::vector<LinearCandidate>& generators, int obs_dim, int act_dim,
                                        std::size_t max_order = 4096);

}  // namespace symx
