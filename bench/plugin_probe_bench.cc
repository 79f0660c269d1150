// What the loading checks cost per plugin library: the child probe (spawn,
// dlopen, entry, descriptor checks) against opening a library this process
// has already loaded (path checks and ELF check only). Prints the ratio.
//   build/bin/plugin_probe_bench
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "symx/runtime/plugin_loader.h"
#include "symx/runtime/plugin_probe.h"

namespace {

const std::string kDir = SYMX_PLUGIN_BUILD_DIR;

void BM_ProbeInAChild(benchmark::State& state) {
  const std::string path = kDir + "/libsymx_reflection.so";
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    state.SkipWithError("libsymx_reflection.so not built");
    return;
  }
  for (auto _ : state) {
    const std::string problem = symx::ProbePlugin(fd, path, "reflection");
    if (!problem.empty()) state.SkipWithError(problem.c_str());
  }
  ::close(fd);
}
BENCHMARK(BM_ProbeInAChild)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_OpenAlreadyLoaded(benchmark::State& state) {
  const std::vector<std::string> dirs = {kDir};
  auto keep = symx::PluginLibrary::Open("reflection", dirs);  // probed and loaded once
  for (auto _ : state) benchmark::DoNotOptimize(symx::PluginLibrary::Open("reflection", dirs));
}
BENCHMARK(BM_OpenAlreadyLoaded)->Unit(benchmark::kMillisecond)->UseRealTime();

// the ratio, from one more timed round of each in this process
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.benchmark_name().find("BM_ProbeInAChild") == 0) probe_ = r.GetAdjustedRealTime();
      if (r.benchmark_name().find("BM_OpenAlreadyLoaded") == 0) open_ = r.GetAdjustedRealTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    if (probe_ > 0 && open_ > 0) {
      std::printf("probe in a child: %.2f ms per library; open of a loaded library: %.3f ms (%.0fx)\n", probe_,
                  open_, probe_ / open_);
    }
  }

 private:
  double probe_ = 0, open_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  return 0;
}
