// The fixed cost of one `symx run` job: what a job pays besides its episodes.
// A job here is what a worker does for one (model, policy) pair: fresh plugin
// instances, the policy, the environment batch, the episodes, the job file
// (JobCsv, written atomically with fsync). Timed at 1, 10 and 100 episodes of
// the paper's reflection policy on a shipped model; the fixed cost is the
// intercept of the straight line through them, the per-episode cost its slope.
// The once-per-process costs (compiling the MJCF, loading the model) are timed
// separately, before the benchmarks.
// Run: build/bin/job_cost_bench
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "symx/common/atomic_file.h"
#include "symx/envs/widowx_task.h"
#include "symx/runtime/evaluator.h"
#include "symx/runtime/model.h"
#include "symx/runtime/plugin_loader.h"
#include "symx/runtime/policy.h"
#include "symx/runtime/results.h"
#include "temp_dir.h"

namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

struct Fixture {
  Fixture() {
    symx::UseSingleThreadedTorch();
    task = std::make_shared<const symx::WidowXReachTask>(symx::WidowXReachOptions{});
    auto start = std::chrono::steady_clock::now();
    task->MakeBatch(100);  // the first batch of a process compiles the MJCF
    compile_s = Seconds(start);
    start = std::chrono::steady_clock::now();
    model = symx::ActorCriticModel::Load(std::string(SYMX_SOURCE_DIR) + "/models/exp1/a2c_seed000.pt",
                                         symx::kObsDim, symx::kActDim);
    load_s = Seconds(start);
    library = symx::PluginLibrary::Open("reflection", {SYMX_PLUGIN_BUILD_DIR});
    dir = symx::testing::MakeTempDir();
  }
  std::shared_ptr<const symx::WidowXReachTask> task;
  std::unique_ptr<symx::ActorCriticModel> model;
  std::shared_ptr<symx::PluginLibrary> library;
  std::string dir;
  double compile_s = 0, load_s = 0;
};

Fixture& Get() {
  static Fixture f;
  return f;
}

void BM_Job(benchmark::State& state) {
  Fixture& f = Get();
  symx::EnvConfig env;
  env.task = f.task;
  env.episodes = static_cast<int>(state.range(0));
  for (auto _ : state) {
    symx::SymmetryTransform reflect("reflect_y", f.library, {{"obs_negate", "1 4 7 9"}, {"action_negate", "0"}},
                                    symx::kObsDim, symx::kActDim);
    symx::SymmetryPolicy policy({{"reflect_y", {&reflect}}}, symx::ChooseMode::kValue, symx::kObsDim,
                                symx::kActDim);
    symx::JobResult job;
    job.model_set = "exp1";
    job.model_file = "a2c_seed000.pt";
    job.policy = "reflection";
    job.candidate_labels = {"identity", "reflect_y"};
    job.metric_names = f.task->spec().metrics;
    job.start_names = f.task->spec().StateNames();
    job.episodes = symx::EvaluateJob(*f.model, policy, env);
    symx::WriteFileAtomically(f.dir + "/job.csv", symx::JobCsv(job, "fingerprint"));
  }
  state.counters["episodes"] = env.episodes;
}
BENCHMARK(BM_Job)->Arg(1)->Arg(10)->Arg(100)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// Remembers seconds per job by episode count.
class FitReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& run : runs) {
      auto it = run.counters.find("episodes");
      if (it != run.counters.end()) seconds[static_cast<int>(it->second.value)] = run.GetAdjustedRealTime() / 1e3;
    }
  }
  std::map<int, double> seconds;  // the benchmark's unit is ms
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  FitReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const Fixture& f = Get();
  std::printf("\nonce per process: MJCF compiled in %.1f ms, model loaded and checked in %.1f ms (engine %s)\n",
              f.compile_s * 1e3, f.load_s * 1e3, f.model->engine());
  if (reporter.seconds.size() == 3) {
    // least squares through (episodes, seconds)
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const auto& [e, s] : reporter.seconds) {
      sx += e;
      sy += s;
      sxx += static_cast<double>(e) * e;
      sxy += e * s;
    }
    const double n = 3, slope = (n * sxy - sx * sy) / (n * sxx - sx * sx), fixed = (sy - slope * sx) / n;
    std::printf("reflection job: fixed cost %.3f ms per job, %.3f ms per episode (100 control steps)\n",
                fixed * 1e3, slope * 1e3);
    std::printf("a 100-episode job: %.1f%% of its time is the fixed cost\n",
                100.0 * fixed / reporter.seconds[100]);
  }
  benchmark::Shutdown();
  return 0;
}
