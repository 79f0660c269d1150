// Checks that a plugin (or a composition of plugins) really is a symmetry of
// the WidowX reach task, on many sampled states:
//  - realizable: the transformed observation is one the environment produces
//    (put the environment into the state it encodes and compare);
//  - equivariant: stepping the transformed state with an action gives the
//    same transform of stepping the real state with the mapped-back action;
//  - reward invariant: both steps earn the same reward;
//  - involution, for plugins that claim it: T(T(o)) = o and the action map
//    undoes itself.
// Interior states keep every joint 0.1 rad from the +-3.2 clip; near-clip
// states put q1 within one step of it, where rotation stops being exact.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "symx/envs/widowx_spec.h"
#include "symx/runtime/plugin_loader.h"

namespace symx {

struct VerifyOptions {
  int states = 2000;          // interior states
  int clip_states = 500;      // states near the joint clip
  double tolerance = 1e-4;    // max abs residual per index
  uint64_t seed = 0;
};

struct CheckResult {
  std::string name;                       // realizable, equivariance, reward, involution
  int states = 0, within = 0;             // sampled, within tolerance
  double max_residual = 0;
  std::vector<double> per_index;          // max residual per observation (or action) index
  int worst_index = -1;
  // the worst state: joints, goal and the action tried
  std::array<double, kNumJoints> worst_q{};
  std::array<double, 3> worst_goal{};
  std::array<float, kActDim> worst_action{};
};

struct VerifyReport {
  std::string label;                      // plugin name or "a+b"
  bool state_dependent = false;
  std::vector<CheckResult> interior;      // checks on interior states
  std::vector<CheckResult> near_clip;     // the same checks near the clip (reported, not judged)
  bool passed = false;                    // every interior check within tolerance everywhere
};

// chain: transforms applied left to right to the observation
VerifyReport VerifySymmetry(const std::string& label, const std::vector<const SymmetryTransform*>& chain,
                            const VerifyOptions& options);

std::string FormatReport(const VerifyReport& report, const VerifyOptions& options);

}  // namespace symx
