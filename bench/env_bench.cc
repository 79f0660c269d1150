// Environment throughput: kinematic steps per second, one env and batched,
// on one core. Run: build/bin/env_bench
#include <benchmark/benchmark.h>

#include <vector>

#include "symx/envs/widowx_reach.h"

namespace {

void BM_EnvStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  symx::WidowXReachBatch env(n);
  std::vector<float> actions(n * symx::kActDim, 0.3f), rewards(n);
  uint64_t episode = 0;
  env.ResetAll(0, episode);
  for (auto _ : state) {
    if (env.done(0)) env.ResetAll(0, episode += n);
    env.Step(actions.data(), rewards.data());
    benchmark::DoNotOptimize(rewards.data());
  }
  state.SetItemsProcessed(state.iterations() * n);  // items = env steps
}
BENCHMARK(BM_EnvStep)->Arg(1)->Arg(8)->Arg(100)->Arg(1000);

void BM_ForwardKinematics(benchmark::State& state) {
  symx::WidowXKinematics fk;
  double q[symx::kNumJoints] = {0.1, -0.5, 0.7, -0.2, 0.0};
  for (auto _ : state) {
    q[0] += 1e-6;
    benchmark::DoNotOptimize(fk.EndEffector(q));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ForwardKinematics);

}  // namespace

BENCHMARK_MAIN();
