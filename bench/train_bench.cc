// Trainer throughput: environment steps per second of A2C training (rollout
// and update), for one model alone and for batched ensembles, on one core,
// on the native engine and on LibTorch's ops (SYMX_TRAIN_ENGINE=libtorch; the
// same bits) and on the native engine with `numerics: fast` (Eigen's tanh,
// other bits), in the same run; prints each ensemble's speed-up per model over
// the model alone, the native engine's over LibTorch's ops and fast's over exact.
// Filter: --benchmark_filter='models:50/native:[12]' (native: 0 libtorch, 1 native, 2 native fast).
// Run: build/bin/train_bench
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "symx/envs/widowx_task.h"
#include "symx/models/a2c.h"
#include "symx/runtime/model.h"

namespace {

void BM_TrainEnsemble(benchmark::State& state) {
  symx::UseSingleThreadedTorch();
  const int models = static_cast<int>(state.range(0));
  const bool native = state.range(1) != 0, fast = state.range(1) == 2;
  std::vector<uint64_t> seeds(models);
  std::iota(seeds.begin(), seeds.end(), 0);
  if (!native) setenv("SYMX_TRAIN_ENGINE", "libtorch", 1);
  symx::A2CEnsemble ens(seeds, symx::A2CHyperParams{},
                        std::make_shared<const symx::WidowXReachTask>(symx::WidowXReachOptions{}), fast);
  unsetenv("SYMX_TRAIN_ENGINE");
  if (native && std::string(ens.engine()) != "native") {
    state.SkipWithError("the native engine is not available in this process");
    return;
  }
  ens.Train(20);  // warm up
  const int64_t steps_per_update =
      static_cast<int64_t>(ens.hyperparams().n_envs) * ens.hyperparams().n_steps * models;
  // several updates a call, as symx train makes one call for a whole run: Train's check that
  // every parameter is finite, after its last update, then weighs as little as it does there
  constexpr int kUpdatesPerCall = 10;
  for (auto _ : state) ens.Train(kUpdatesPerCall);
  // items = environment steps, all models together
  state.SetItemsProcessed(state.iterations() * kUpdatesPerCall * steps_per_update);
  state.counters["models"] = models;
  state.counters["native"] = static_cast<double>(state.range(1));
}
BENCHMARK(BM_TrainEnsemble)
    ->ArgNames({"models", "native"})
    ->ArgsProduct({{1, 10, 25, 50}, {0, 1, 2}})
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(2.0);

// Records items/s per run, to print the ratios at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      // with --benchmark_repetitions: the median of the repetitions (the stddev's and cv's
      // counters are those of the spread, not a run)
      if (run.run_type == Run::RT_Aggregate && run.aggregate_name != "median") continue;
      auto it = run.counters.find("items_per_second");
      auto m = run.counters.find("models");
      auto n = run.counters.find("native");
      if (it != run.counters.end() && m != run.counters.end() && n != run.counters.end()) {
        rates_[{static_cast<int>(n->second.value), static_cast<int>(m->second.value)}] = it->second.value;
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void PrintRatios() const {
    std::printf("\nenv steps/s on one core (rollout + update); 3M steps per model:\n");
    const char* names[] = {"libtorch", "native", "native fast"};
    for (const int engine : {0, 1, 2}) {
      auto alone = rates_.find({engine, 1});
      for (const auto& [key, rate] : rates_) {
        if (key.first != engine) continue;
        std::printf("  %-11s ensemble of %3d: %9.0f steps/s", names[engine], key.second, rate);
        if (alone != rates_.end()) std::printf(", %.2fx the model alone", rate / alone->second);
        auto ops = rates_.find({0, key.second});
        if (engine > 0 && ops != rates_.end()) std::printf(", %.2fx LibTorch's ops", rate / ops->second);
        auto exact = rates_.find({1, key.second});
        if (engine == 2 && exact != rates_.end()) std::printf(", %.2fx exact", rate / exact->second);
        std::printf("; %.1f core-s per model\n", 3e6 / rate);
      }
    }
  }

 private:
  std::map<std::pair<int, int>, double> rates_;  // (engine 0/1/2, models) -> steps/s
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.PrintRatios();
  benchmark::Shutdown();
  return 0;
}
