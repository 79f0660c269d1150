// The statistics a run's summary computes, at the size of the paper's
// Experiment 1 plus the beyond-the-paper policies: 10 policies x 2 metrics,
// 100 models, 2000 resamples (intervals, paired differences, probability of
// improvement, Wilcoxon, the performance profile). Printed beside the time of
// the plain means of the same data, the baseline they replace.
//   build/bin/statistics_bench
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "symx/runtime/statistics.h"

namespace {

using namespace symx::stats;

struct Data {
  std::vector<double> x, y, thresholds;
  Data() {
    for (int i = 0; i < 100; ++i) {
      x.push_back((i * 37) % 101);
      y.push_back((i * 53) % 97);
    }
    for (int t = 0; t <= 100; ++t) thresholds.push_back(t);
  }
};

void BM_RunStatistics(benchmark::State& state) {
  const Data d;
  const BootstrapOptions options;
  for (auto _ : state) {
    for (int policy = 0; policy < 10; ++policy) {
      for (int metric = 0; metric < 2; ++metric) {
        benchmark::DoNotOptimize(EstimateWithIntervals(d.x, options, StreamSeed(0, std::to_string(policy * 2 + metric))));
        benchmark::DoNotOptimize(EstimateWithIntervals(Differences(d.x, d.y), options, 1));
        benchmark::DoNotOptimize(ProbabilityOfImprovementWithInterval(d.x, d.y, options, 2));
        benchmark::DoNotOptimize(Wilcoxon(Differences(d.x, d.y)));
      }
      benchmark::DoNotOptimize(PerformanceProfile(d.x, d.thresholds, options, 3));
    }
  }
}
BENCHMARK(BM_RunStatistics)->Unit(benchmark::kMillisecond);

void BM_MeansOnly(benchmark::State& state) {
  const Data d;
  for (auto _ : state) {
    for (int i = 0; i < 20; ++i) benchmark::DoNotOptimize(Mean(d.x));
  }
}
BENCHMARK(BM_MeansOnly)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
