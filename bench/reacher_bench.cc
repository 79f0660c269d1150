// The reacher's physics throughput on one core: MuJoCo steps per second of
// ReacherBatch::Step (2 mj_steps per env step, with its observation, reward
// and a reset every 50 steps) against a raw mj_step loop on Gymnasium's model
// as compiled in the same run (the same actions, mj_resetData + mj_forward
// every 100 mj_steps), and the raw loop on the task's model (contacts off).
// Prints the ratios at the end. Goal (issue 13): >= 500k physics
// steps/s/core. Rates are per CPU second (Google Benchmark's default).
// BM_Rk4Replay: the physics replay alone (envs/src/mujoco_rk4.cc) on 1 or 4
// states a call, on AVX2 or the baseline instruction set.
// Run: build/bin/reacher_bench --benchmark_repetitions=3
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "symx/envs/mujoco_handlers.h"
#include "symx/envs/mujoco_rk4.h"
#include "symx/envs/reacher.h"
#include "symx/envs/seeding.h"

namespace symx {
extern const char kReacherMjcf[];  // envs/reacher.xml, built in
}  // namespace symx

namespace {

constexpr int kActionTable = 4096;  // pre-drawn actions, cycled

std::vector<float> Actions(int n) {
  symx::SplitMix64 rng(1);
  std::vector<float> a(static_cast<size_t>(kActionTable) * 2 * n);
  for (float& x : a) x = static_cast<float>(rng.Uniform(-1.0, 1.0));
  return a;
}

void BM_ReacherBatchStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  symx::ReacherBatch env(n, {});
  const std::vector<float> actions = Actions(n);
  std::vector<float> rewards(n);
  uint64_t episode = 0;
  size_t k = 0;
  for (auto _ : state) {
    if (env.done(0)) {
      for (int i = 0; i < n; ++i) env.Reset(i, 0, episode++);
    }
    env.Step(actions.data() + k * 2 * n, rewards.data());
    k = (k + 1) % kActionTable;
    benchmark::DoNotOptimize(rewards.data());
  }
  // items = MuJoCo physics steps (frame_skip 2 per env step)
  state.SetItemsProcessed(state.iterations() * n * symx::kReacherFrameSkip);
}
BENCHMARK(BM_ReacherBatchStep)->Arg(1)->Arg(16)->Arg(100);

// Arg 0: Gymnasium's model as compiled (the baseline); 1: ReacherModel(), the
// same model with the collision stage skipped (no contact can occur).
void BM_RawMjStep(benchmark::State& state) {
  mjModel* gym = state.range(0) == 0 ? symx::LoadBuiltinMjcf("reacher.xml", symx::kReacherMjcf) : nullptr;
  const mjModel* m = gym != nullptr ? gym : symx::ReacherModel();
  mjData* d = mj_makeData(m);
  const std::vector<float> actions = Actions(1);
  size_t k = 0;
  int steps = 0;
  for (auto _ : state) {
    if (steps == 2 * symx::kReacherSteps) {
      mj_resetData(m, d);
      mj_forward(m, d);
      steps = 0;
    }
    d->ctrl[0] = actions[2 * k];
    d->ctrl[1] = actions[2 * k + 1];
    mj_step(m, d);
    ++steps;
    k = (k + 1) % kActionTable;
    benchmark::DoNotOptimize(d->qpos);
  }
  mj_deleteData(d);
  if (gym != nullptr) mj_deleteModel(gym);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RawMjStep)->ArgName("contact_off")->Arg(0)->Arg(1);

// Rk4Replay::StepLanes on `lanes` reacher states from rest-like starts, each
// restarted every 100 physics steps (joint1 stays off its limit).
void BM_Rk4Replay(benchmark::State& state) {
  const int lanes = static_cast<int>(state.range(0));
  symx::Rk4Replay replay(symx::ReacherModel(), state.range(1) != 0);
  if (state.range(1) != 0 && !replay.uses_avx2()) {
    state.SkipWithError("this CPU has no AVX2");
    return;
  }
  const std::vector<float> actions = Actions(lanes);
  double q[4][4], v[4][4], w[4][4], t[4], ctrl[4][2];
  symx::Rk4Replay::State states[4];
  for (int l = 0; l < 4; ++l) states[l] = {q[l], v[l], &t[l], w[l], ctrl[l]};
  size_t k = 0;
  int steps = 100;
  for (auto _ : state) {
    if (steps == 100) {
      for (int l = 0; l < 4; ++l) {
        const double start[4] = {0.05 * l, -0.03 * l, 0.1, -0.1};
        for (int i = 0; i < 4; ++i) {
          q[l][i] = start[i];
          v[l][i] = w[l][i] = 0;
        }
        t[l] = 0;
      }
      steps = 0;
    }
    for (int l = 0; l < lanes; ++l) {
      ctrl[l][0] = actions[(k * lanes + l) * 2];
      ctrl[l][1] = actions[(k * lanes + l) * 2 + 1];
    }
    benchmark::DoNotOptimize(replay.StepLanes(states, lanes));
    ++steps;
    k = (k + 1) % kActionTable;
  }
  state.SetItemsProcessed(state.iterations() * lanes);
}
BENCHMARK(BM_Rk4Replay)->ArgNames({"lanes", "avx2"})->Args({1, 0})->Args({4, 0})->Args({1, 1})->Args({4, 1});

// The console report, and each run's items/s kept for the ratio.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      // one repetition, or the median of several
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name != "median") continue;
      auto it = r.counters.find("items_per_second");
      if (it != r.counters.end()) rates_[r.run_name.str()] = it->second;
    }
  }
  std::map<std::string, double> rates_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto raw = reporter.rates_.find("BM_RawMjStep/contact_off:0");
  if (raw == reporter.rates_.end() || raw->second <= 0) return 0;
  std::printf("\nphysics steps/s/core, raw mj_step of Gymnasium's model as compiled: %.0f\n", raw->second);
  for (const auto& [name, rate] : reporter.rates_) {
    if (name == raw->first) continue;
    std::printf("%s: %.0f physics steps/s/core, %.3f of that\n", name.c_str(), rate, rate / raw->second);
  }
  return 0;
}
