// The Experiment 1 workload (base, rotation and reflection policies, 100
// episodes of 100 steps, one shipped model) through the engine of `symx run`,
// with the model on its native engine (as `symx run` loads it) and forced onto
// TorchScript, against a naive loop: one environment, one unbatched model call
// per query. All on one thread, in the same run; the ratios are printed at the
// end, with the critic's cost per row and its GFLOP/s at several batch sizes,
// also with `numerics: fast` (Eigen's tanh, model.h) against the exact engine,
// and each against issue 15's limit (the multiply-adds at 50 GFLOP/s); and
// the tanh kernels alone: Sleef's, native_kernels::Tanh (Sleef's bits; its
// AVX-512 replica where the CPU has it) and Eigen's (numerics: fast).
// Run: build/bin/runtime_bench
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include "symx/common/native_kernels.h"

#include "symx/envs/widowx_reach.h"
#include "symx/runtime/evaluator.h"
#include "symx/runtime/plugin_loader.h"
#include "symx/runtime/policy.h"

namespace {

struct Fixture {
  Fixture() {
    symx::UseSingleThreadedTorch();
    const std::string path = std::string(SYMX_SOURCE_DIR) + "/models/exp1/a2c_seed000.pt";
    model = symx::ActorCriticModel::Load(path, symx::kObsDim, symx::kActDim);
    torchscript = symx::ActorCriticModel::Load(path, symx::kObsDim, symx::kActDim, "widowx_reach",
                                               symx::ModelEngine::kTorchScript);
    fast = symx::ActorCriticModel::Load(path, symx::kObsDim, symx::kActDim, "widowx_reach",
                                        symx::ModelEngine::kAuto, symx::Numerics::kFast);
    std::printf("model %s: engine %s (baseline: %s)\n", path.c_str(), model->engine(), torchscript->engine());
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
  std::unique_ptr<symx::ActorCriticModel> model, torchscript, fast;
  std::unique_ptr<symx::SymmetryTransform> reflection, rotation;
};

Fixture& Get() {
  static Fixture f;
  return f;
}

// three 100-episode jobs, one per policy, as `symx run` runs them
void RunJobs(benchmark::State& state, const symx::ActorCriticModel& model) {
  Fixture& f = Get();
  symx::EnvConfig env;
  env.episodes = 100;
  int64_t steps = 0;
  for (auto _ : state) {
    for (const auto& candidates : f.Policies()) {
      symx::SymmetryPolicy policy(candidates, symx::ChooseMode::kValue, symx::kObsDim, symx::kActDim);
      benchmark::DoNotOptimize(symx::EvaluateJob(model, policy, env));
      steps += env.episodes * symx::kEpisodeSteps;
    }
  }
  state.SetItemsProcessed(steps);  // control steps
}
void BM_Engine(benchmark::State& state) { RunJobs(state, *Get().model); }
BENCHMARK(BM_Engine)->Unit(benchmark::kMillisecond)->MinTime(2.0);
void BM_EngineTorchScript(benchmark::State& state) { RunJobs(state, *Get().torchscript); }
BENCHMARK(BM_EngineTorchScript)->Unit(benchmark::kMillisecond)->MinTime(2.0);
void BM_EngineFast(benchmark::State& state) { RunJobs(state, *Get().fast); }
BENCHMARK(BM_EngineFast)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The critic alone on a batch of rows: its cost per row against the
// multiply-add count (15*64 + 64*64 + 64 = 5120 per row, 2 flops each).
constexpr double kCriticFlopsPerRow = 2.0 * (15 * 64 + 64 * 64 + 64);
void CriticRows(benchmark::State& state, const symx::ActorCriticModel& model) {
  const int rows = static_cast<int>(state.range(0));
  std::vector<float> obs(static_cast<std::size_t>(rows) * symx::kObsDim), values(rows);
  symx::WidowXReachBatch env(std::min(rows, 100));
  for (int r = 0; r < rows; ++r) {  // real observations
    std::copy(env.observation(r % env.num_envs()), env.observation(r % env.num_envs()) + symx::kObsDim,
              obs.begin() + static_cast<std::ptrdiff_t>(r) * symx::kObsDim);
  }
  for (auto _ : state) {
    model.Value(obs.data(), rows, values.data());
    benchmark::DoNotOptimize(values.data());
  }
  state.SetItemsProcessed(state.iterations() * rows);  // rows
  state.counters["GFLOP/s"] = benchmark::Counter(state.iterations() * rows * kCriticFlopsPerRow / 1e9,
                                                 benchmark::Counter::kIsRate);
}
void BM_CriticRows(benchmark::State& state) { CriticRows(state, *Get().model); }
BENCHMARK(BM_CriticRows)->Arg(1)->Arg(100)->Arg(200)->Arg(300)->Arg(1000)->Arg(3000)->MinTime(0.5);
void BM_CriticRowsTorchScript(benchmark::State& state) { CriticRows(state, *Get().torchscript); }
BENCHMARK(BM_CriticRowsTorchScript)->Arg(1)->Arg(100)->Arg(200)->Arg(300)->Arg(1000)->Arg(3000)->MinTime(0.5);
void BM_CriticRowsFast(benchmark::State& state) { CriticRows(state, *Get().fast); }
BENCHMARK(BM_CriticRowsFast)->Arg(1)->Arg(100)->Arg(200)->Arg(300)->Arg(1000)->Arg(3000)->MinTime(0.5);

// The tanh kernels on 4096 floats drawn from N(0, 2) (a hidden layer's
// pre-activations are of this size; the replica's share handed to Sleef
// depends on how many are near 0): 0 Sleef's own, 1 native_kernels::Tanh, 2 Eigen's.
void BM_TanhKernel(benchmark::State& state) {
  namespace nk = symx::native_kernels;
  if (!nk::Missing().empty()) {
    state.SkipWithError(nk::Missing().c_str());
    return;
  }
  std::mt19937 random(7);
  std::normal_distribution<float> normal(0.0f, 2.0f);
  std::vector<float> input(4096), x(input.size());
  for (float& v : input) v = normal(random);
  void (*const kernel[])(float*, int64_t) = {nk::SleefTanh, nk::Tanh, nk::FastTanh};
  for (auto _ : state) {
    std::copy(input.begin(), input.end(), x.begin());
    kernel[state.range(0)](x.data(), static_cast<int64_t>(x.size()));
    benchmark::DoNotOptimize(x.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(x.size()));
}
BENCHMARK(BM_TanhKernel)->Arg(0)->Arg(1)->Arg(2)->MinTime(0.5);

// Algorithm 1 as a per-step loop: V(o), V(o^m), pi(o or o^m), each a call of batch 1 on
// TorchScript, as a LibTorch user would write it.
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
            f.torchscript->Act(obs, 1, action);
          } else {
            const symx::SymmetryTransform& sym = *candidates[0].chain[0];
            sym.TransformObs(obs, obs_m, 1);
            f.torchscript->Value(obs, 1, &v);
            f.torchscript->Value(obs_m, 1, &v_m);
            if (v >= v_m) {
              f.torchscript->Act(obs, 1, action);
            } else {
              f.torchscript->Act(obs_m, 1, action_back);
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
  const double torchscript = reporter.rate["BM_EngineTorchScript/min_time:2.000"];
  const double naive = reporter.rate["BM_NaiveLoop/min_time:2.000"];
  if (engine > 0) std::printf("\nBM_Engine: %.0f control steps/s\n", engine);
  if (engine > 0 && naive > 0) {
    std::printf("engine %.0f control steps/s, naive loop %.0f control steps/s: %.1fx (one thread)\n",
                engine, naive, engine / naive);
    std::printf("the paper's Experiment 1 (3M control steps) at this rate: %.1f s on one thread\n",
                3.0e6 / engine);
  }
  const double fast = reporter.rate["BM_EngineFast/min_time:2.000"];
  if (engine > 0 && fast > 0) {
    std::printf("numerics: fast vs exact: %.2fx (%.0f vs %.0f control steps/s)\n", fast / engine, fast, engine);
  }
  if (engine > 0 && torchscript > 0) {
    std::printf("native engine vs the same model on TorchScript: %.2fx (%.0f vs %.0f control steps/s)\n",
                engine / torchscript, engine, torchscript);
  }
  // issue 15's limit: the multiply-adds at a realistic 50 GFLOP/s a core for such small matrices
  const double limit_us = kCriticFlopsPerRow / 50e9 * 1e6;
  std::printf("critic per row (%.0f flops; the limit at 50 GFLOP/s: %.3f us), native exact | native fast | "
              "TorchScript:\n", kCriticFlopsPerRow, limit_us);
  for (const char* rows : {"1", "100", "200", "300", "1000", "3000"}) {
    const double n = reporter.rate[std::string("BM_CriticRows/") + rows + "/min_time:0.500"];
    const double f = reporter.rate[std::string("BM_CriticRowsFast/") + rows + "/min_time:0.500"];
    const double t = reporter.rate[std::string("BM_CriticRowsTorchScript/") + rows + "/min_time:0.500"];
    if (n > 0 && f > 0 && t > 0) {
      std::printf("  %5s rows: %.3f us/row (%.2fx the limit), %.1f GFLOP/s  |  %.3f us/row (%.2fx), %.1f GFLOP/s"
                  "  |  %.3f us/row, %.1f GFLOP/s\n",
                  rows, 1e6 / n, 1e6 / n / limit_us, n * kCriticFlopsPerRow / 1e9, 1e6 / f, 1e6 / f / limit_us,
                  f * kCriticFlopsPerRow / 1e9, 1e6 / t, t * kCriticFlopsPerRow / 1e9);
    }
  }
  const double sleef = reporter.rate["BM_TanhKernel/0/min_time:0.500"];
  const double bits = reporter.rate["BM_TanhKernel/1/min_time:0.500"];
  const double eigen = reporter.rate["BM_TanhKernel/2/min_time:0.500"];
  if (sleef > 0 && bits > 0 && eigen > 0) {
    std::printf("tanh a float: Sleef's %.3f ns | native_kernels::Tanh (%s, Sleef's bits) %.3f ns, %.2fx | "
                "Eigen's (numerics: fast) %.3f ns, %.2fx\n",
                1e9 / sleef, symx::native_kernels::TanhForm().c_str(), 1e9 / bits, bits / sleef, 1e9 / eigen,
                eigen / sleef);
  }
  return 0;
}
