// symx_env_demo: a few seeded episodes of a scripted policy on the WidowX
// reach environment, printing distance and reward. A smoke test a person can
// read: a proportional controller on the EE-goal error should close in.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <vector>

#include "symx/envs/widowx_reach.h"

namespace {

// Moves each joint a small step in the direction that reduces |EE - goal|,
// found by finite differences through the environment's own kinematics.
void ScriptedAction(symx::WidowXKinematics& fk, const double* q, const double* goal, float* a) {
  const auto ee = fk.EndEffector(q);
  const double d0 = std::hypot(ee[0] - goal[0], ee[1] - goal[1], ee[2] - goal[2]);
  for (int j = 0; j < symx::kNumJoints; ++j) {
    double qp[symx::kNumJoints];
    for (int k = 0; k < symx::kNumJoints; ++k) qp[k] = q[k];
    qp[j] += 1e-4;
    const auto e = fk.EndEffector(qp);
    const double grad = (std::hypot(e[0] - goal[0], e[1] - goal[1], e[2] - goal[2]) - d0) / 1e-4;
    a[j] = static_cast<float>(-40.0 * grad * d0);  // clipped to [-2, 2] by the env
  }
  a[5] = 0.0f;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const int episodes = argc > 1 ? std::atoi(argv[1]) : 3;
    if (episodes < 1) throw std::invalid_argument("usage: symx_env_demo [EPISODES >= 1]");
    symx::WidowXReachBatch env(episodes);
    symx::WidowXKinematics fk;
    env.ResetAll(/*seed=*/0, /*first_episode=*/0);
    std::printf("%-8s %-6s %-12s %-12s\n", "episode", "step", "distance_m", "reward");
    std::vector<double> returns(env.num_envs(), 0.0);
    std::vector<float> action(symx::kActDim * env.num_envs()), rewards(env.num_envs());
    for (int t = 0; t < symx::kEpisodeSteps; ++t) {
      for (int i = 0; i < env.num_envs(); ++i) {
        ScriptedAction(fk, env.joints(i), env.goal(i), action.data() + i * symx::kActDim);
      }
      env.Step(action.data(), rewards.data());
      for (int i = 0; i < env.num_envs(); ++i) {
        returns[i] += rewards[i];
        if (t % 25 == 24) std::printf("%-8d %-6d %-12.5f %-12.5f\n", i, t + 1, env.distance(i), rewards[i]);
      }
    }
    for (int i = 0; i < env.num_envs(); ++i) {
      std::printf("episode %d: return %.3f, final distance %.4f m\n", i, returns[i], env.distance(i));
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "symx_env_demo: %s\n", e.what());
    return 1;
  }
}
