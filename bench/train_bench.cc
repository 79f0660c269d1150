// Trainer throughput: environment steps per second of A2C training (rollout
// and update), for one model alone and for batched ensembles, on one core,
// in the same run; prints each ensemble's speed-up per model over the model
// alone. Run: build/bin/train_bench
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include "symx/models/a2c.h"
#include "symx/runtime/model.h"

namespace {

void BM_TrainEnsemble(benchmark::State& state) {
  symx::UseSingleThreadedTorch();
  const int models = static_cast<int>(state.range(0));
  std::vector<uint64_t> seeds(models);
  std::iota(seeds.begin(), seeds.end(), 0);
  symx::A2CEnsemble ens(seeds, symx::A2CHyperParams{}, symx::WidowXReachOptions{});
  ens.Train(20);  // warm up
  const int64_t steps_per_update =
      static_cast<int64_t>(ens.hyperparams().n_envs) * ens.hyperparams().n_steps * models;
  for (auto _ : state) ens.Train(1);
  // items = environment steps, all models together
  state.SetItemsProcessed(state.iterations() * steps_per_update);
  state.counters["models"] = models;
}
BENCHMARK(BM_TrainEnsemble)->Arg(1)->Arg(10)->Arg(25)->Arg(50)->Unit(benchmark::kMicrosecond)
    ->MinTime(2.0);

// Records items/s per run, to print the ratios at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      auto it = run.counters.find("items_per_second");
      auto m = run.counters.find("models");
      if (it != run.counters.end() && m != run.counters.end()) {
        rates_[static_cast<int>(m->second.value)] = it->second.value;
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void PrintRatios() const {
    auto alone = rates_.find(1);
    if (alone == rates_.end()) return;
    std::printf("\nenv steps/s on one core (rollout + update); 3M steps per model:\n");
    for (const auto& [models, rate] : rates_) {
      std::printf("  ensemble of %3d: %9.0f steps/s, %.2fx the model alone; 3M steps each: %.0f s wall, "
                  "%.1f core-s per model\n",
                  models, rate, rate / alone->second, 3e6 * models / rate, 3e6 / rate);
    }
  }

 private:
  std::map<int, double> rates_;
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
