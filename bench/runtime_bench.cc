// The Experiment 1 workload (base, rotation and reflection policies, 100
// episodes of 100 steps) through the engine of `symx run`, against a naive
// loop: one environment, one unbatched model call per query. Both on one
// thread, in the same run; the ratio is printed at the end.
// Run: build/bin/runtime_bench
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <memory>

#include "symx/envs/widowx_reach.h"
#include "symx/runtime/evaluator.h"
#include "symx/runtime/plugin_loader.h"
#include "symx/runtime/policy.h"
#include "temp_dir.h"
#include "test_models.h"

namespace {

struct Fixture {
  Fixture() {
    symx::UseSingleThreadedTorch();
    const std::string dir = symx::testing::MakeTempDir();
    // same architecture and cost as the trained models (15-64-64 tanh, normalisation inside)
    symx::testing::SaveRandomMlpModel(dir + "/m.pt", 0);
    model = symx::ActorCriticModel::Load(dir + "/m.pt", symx::kObsDim, symx::kActDim);
    const std::vector<std::string> dirs = {SYMX_PLUGIN_BUILD_DIR};
    reflection = std::make_unique<symx::SymmetryTransform>(
        "reflect_y", symx::PluginLibrary::Open("reflection", dirs),
        std::vector<std::pair<std::string, std::string>>{{"obs_negate", "1 4 7 9"}, {"action_negate", "0"}},
        symx::kObsDim, symx::kActDim);
    rotation = std::make_unique<symx::SymmetryTransform>(
        "rotate_base", symx::PluginLibrary::Open("rotation", dirs),
        std::vector<std::pair<std::string, std::string>>{{"vectors", "0 3 6"}, {"angle_index", "9"}},
        symx::kObsDim, symx::kActDim);
  }
  std::vector<std::vector<symx::Candidate>> Policies() const {
    return {{}, {{"rotate_base", {rotation.get()}}}, {{"reflect_y", {reflection.get()}}}};
  }
  std::unique_ptr<symx::ActorCriticModel> model;
  std::unique_ptr<symx::SymmetryTransform> reflection, rotation;
};

Fixture& Get() {
  static Fixture f;
  return f;
}

void BM_Engine(benchmark::State& state) {
  Fixture& f = Get();
  symx::EnvConfig env;
  env.episodes = 100;
  int64_t steps = 0;
  for (auto _ : state) {
    for (const auto& candidates : f.Policies()) {
      symx::SymmetryPolicy policy(candidates, symx::ChooseMode::kValue, symx::kObsDim, symx::kActDim);
      benchmark::DoNotOptimize(symx::EvaluateJob(*f.model, policy, env));
      steps += env.episodes * symx::kEpisodeSteps;
    }
  }
  state.SetItemsProcessed(steps);  // control steps
}
BENCHMARK(BM_Engine)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// Algorithm 1 as a per-step loop: V(o), V(o^m), pi(o or o^m), each a call of batch 1.
void BM_NaiveLoop(benchmark::State& state) {
  Fixture& f = Get();
  const int episodes = 5;
  int64_t steps = 0;
  symx::WidowXReachBatch env(1);
  float obs_m[symx::kObsDim], action[symx::kActDim], action_back[symx::kActDim], reward, v, v_m;
  for (auto _ : state) {
    for (const auto& candidates : f.Policies()) {
      for (int e = 0; e < episodes; ++e) {
        env.Reset(0, 0, e);
        for (int t = 0; t < symx::kEpisodeSteps; ++t) {
          const float* obs = env.observation(0);
          if (candidates.empty()) {
            f.model->Act(obs, 1, action);
          } else {
            const symx::SymmetryTransform& sym = *candidates[0].chain[0];
            sym.TransformObs(obs, obs_m, 1);
            f.model->Value(obs, 1, &v);
            f.model->Value(obs_m, 1, &v_m);
            if (v >= v_m) {
              f.model->Act(obs, 1, action);
            } else {
              f.model->Act(obs_m, 1, action_back);
              sym.TransformAction(obs, action_back, action, 1);
            }
          }
          reward = env.StepOne(0, action);
          benchmark::DoNotOptimize(reward);
          ++steps;
        }
      }
    }
  }
  state.SetItemsProcessed(steps);
}
BENCHMARK(BM_NaiveLoop)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// Remembers items/s per benchmark so that main() can print the ratio.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& run : runs) {
      auto it = run.counters.find("items_per_second");
      if (it != run.counters.end()) rate[run.benchmark_name()] = it->second;
    }
  }
  std::map<std::string, double> rate;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double engine = reporter.rate["BM_Engine/min_time:2.000"];
  const double naive = reporter.rate["BM_NaiveLoop/min_time:2.000"];
  if (engine > 0) std::printf("\nBM_Engine: %.0f control steps/s\n", engine);
  if (engine > 0 && naive > 0) {
    std::printf("engine %.0f control steps/s, naive loop %.0f control steps/s: %.1fx (one thread)\n",
                engine, naive, engine / naive);
    std::printf("the paper's Experiment 1 (3M control steps) at this rate: %.1f s on one thread\n",
                3.0e6 / engine);
  }
  return 0;
}
