// The cost of isolate: true. The shipped reflection plugin's transform_obs and
// transform_action on batches of 1, 100 and 1000 rows of 15 floats, in process
// (SymmetryTransform) and in a child process (IsolatedPlugin: copy in, one
// message each way, copy out). The ratio per batch is printed at the end.
// Run: build/bin/isolation_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "symx/runtime/isolated_plugin.h"
#include "symx/runtime/plugin_loader.h"

namespace {

constexpr int kObs = 15, kAct = 6;

struct Fixture {
  Fixture() {
    const std::vector<std::string> dirs = {SYMX_PLUGIN_BUILD_DIR};
    auto library = symx::PluginLibrary::Open("reflection", dirs);
    const std::vector<std::pair<std::string, std::string>> params = {{"obs_negate", "1 4 7 9"}, {"action_negate", "0"}};
    local = std::make_unique<symx::SymmetryTransform>("reflect_y", library, params, kObs, kAct);
    remote = symx::IsolatedPlugin::Start("reflect_y", library->path(), params, kObs, kAct);
    std::mt19937 gen(1);
    std::uniform_real_distribution<float> u(-1, 1);
    obs.resize(1000 * kObs);
    act.resize(1000 * kAct);
    for (float& x : obs) x = u(gen);
    for (float& x : act) x = u(gen);
    out.resize(obs.size());
  }
  std::unique_ptr<symx::SymmetryTransform> local;
  std::unique_ptr<symx::IsolatedPlugin> remote;
  std::vector<float> obs, act, out;
};

Fixture& Get() {
  static Fixture f;
  return f;
}

void BM_ObsInProcess(benchmark::State& state) {
  Fixture& f = Get();
  for (auto _ : state) f.local->TransformObs(f.obs.data(), f.out.data(), state.range(0));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
void BM_ObsIsolated(benchmark::State& state) {
  Fixture& f = Get();
  for (auto _ : state) f.remote->TransformObs(f.obs.data(), f.out.data(), state.range(0));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
void BM_ActionInProcess(benchmark::State& state) {
  Fixture& f = Get();
  for (auto _ : state) f.local->TransformAction(f.obs.data(), f.act.data(), f.out.data(), state.range(0));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
void BM_ActionIsolated(benchmark::State& state) {
  Fixture& f = Get();
  for (auto _ : state) f.remote->TransformAction(f.obs.data(), f.act.data(), f.out.data(), state.range(0));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_ObsInProcess)->Arg(1)->Arg(100)->Arg(1000);
BENCHMARK(BM_ObsIsolated)->Arg(1)->Arg(100)->Arg(1000);
BENCHMARK(BM_ActionInProcess)->Arg(1)->Arg(100)->Arg(1000);
BENCHMARK(BM_ActionIsolated)->Arg(1)->Arg(100)->Arg(1000);

// Spawning the server, loading the library, create(), then destroy and reap.
void BM_StartAndStop(benchmark::State& state) {
  const std::string path = Get().local->library().path();
  for (auto _ : state) benchmark::DoNotOptimize(symx::IsolatedPlugin::Start("reflect_y", path, {}, kObs, kAct));
}
BENCHMARK(BM_StartAndStop)->Unit(benchmark::kMillisecond);

// Remembers the time per call of each benchmark (the median, with
// --benchmark_repetitions) so that main() can print ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& run : runs) {
      const std::string name = run.run_name.str();
      if (run.run_type == Run::RT_Iteration && !median_.count(name)) ns[name] = run.GetAdjustedRealTime();
      if (run.run_type == Run::RT_Aggregate && run.aggregate_name == "median") {
        ns[name] = run.GetAdjustedRealTime();
        median_.insert(name);
      }
    }
  }
  std::map<std::string, double> ns;

 private:
  std::set<std::string> median_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("\nisolated / in-process, time per call (reflection, rows of %d floats):\n", kObs);
  for (const char* call : {"Obs", "Action"}) {
    for (int rows : {1, 100, 1000}) {
      const std::string suffix = "/" + std::to_string(rows);
      const double local = reporter.ns["BM_" + std::string(call) + "InProcess" + suffix];
      const double remote = reporter.ns["BM_" + std::string(call) + "Isolated" + suffix];
      if (local > 0 && remote > 0) {
        std::printf("  transform_%-6s %4d rows: in-process %9.0f ns, isolated %9.0f ns: %6.1fx (+%.1f us)\n",
                    std::string(call) == "Obs" ? "obs" : "action", rows, local, remote, remote / local,
                    (remote - local) / 1000.0);
      }
    }
  }
  if (reporter.ns["BM_StartAndStop"] > 0) {
    std::printf("  starting and stopping one isolated instance: %.2f ms\n", reporter.ns["BM_StartAndStop"]);  // in its unit, ms
  }
  return 0;
}
