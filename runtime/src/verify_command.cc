#include <algorithm>
#include <atomic>
#include <cstdio>
#include <mutex>
#include <set>
#include <stdexcept>

#include "symx/runtime/commands.h"
#include "symx/runtime/run_config.h"
#include "symx/runtime/symmetry_set.h"
#include "symx/common/progress_line.h"
#include "symx/common/text_util.h"
#include "symx/common/worker_pool.h"
#include "symx/runtime/verifier.h"
#include "symx/runtime/verify_setup.h"

namespace symx {
namespace {

using Targets = std::vector<std::pair<std::string, std::vector<std::string>>>;

// Checks the targets on the pool's workers, each taking the next unchecked
// one with its own plugin instances (as a run's jobs do), so the reports are
// the same whatever the thread count; they come back in the targets' order.
// The first error stops the others and is rethrown.
std::vector<VerifyReport> VerifyTargets(const Targets& targets, const SymmetrySet& set, const VerifyOptions& options,
                                        const std::vector<TaskStateSet>& task_sets, int config_threads) {
  const int n = static_cast<int>(targets.size());
  const int threads = std::max(1, std::min(options.threads > 0 ? options.threads : config_threads, n));
  std::vector<VerifyReport> reports(n);
  std::atomic<int> next{0};
  std::atomic<bool> stop{false};
  // the error of the lowest target index (-1: making the instances), as one
  // thread checking them in order would report: targets below it were all
  // taken before the stop and run to their end
  std::mutex error_mutex;
  int error_index = n;
  std::string first_error;
  ProgressLine line("verify", "transforms", n, options.progress && !options.json);
  auto work = [&](int) {
    int at = -1;
    try {
      const SymmetrySet instances = set.Instantiate();
      for (at = next++; at < n && !stop.load(); at = next++) {
        std::vector<const SymmetryTransform*> chain;
        for (const auto& name : targets[at].second) chain.push_back(&instances.Get(name));
        reports[at] = VerifySymmetry(targets[at].first, chain, options, task_sets);
        line.done().fetch_add(1);
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (at < error_index) {
        error_index = at;
        first_error = e.what();
      }
      stop = true;
    }
  };
  WorkerPool pool(threads, &stop, work);
  pool.Join(&line);
  if (!first_error.empty()) throw std::runtime_error(first_error);
  return reports;
}

}  // namespace

int VerifyCommand(const std::string& config_path, const std::string& only, const VerifyOptions& given) {
  try {
    RunConfig config = LoadRunConfig(config_path, ConfigUse::kPluginsOnly);
    // --isolate: every plugin runs in a child process, whatever the config says
    if (given.isolate) {
      for (auto& p : config.plugins) p.isolate = true;
    }
    const VerifyOptions options = VerifyOptionsFor(config_path, config, given);
    const SymmetrySet set = SymmetrySet::Load(config, options.task->spec().obs_dim, options.task->spec().act_dim);
    // every declared plugin, then every composition the policies use
    std::vector<std::pair<std::string, std::vector<std::string>>> targets;
    std::set<std::string> seen;
    for (const auto& p : config.plugins) {
      targets.push_back({p.name, {p.name}});
      seen.insert(p.name);
    }
    for (const auto& policy : config.policies) {
      for (const auto& chain : policy.candidates) {
        const std::string label = ChainLabel(chain);
        if (seen.insert(label).second) targets.push_back({label, chain});
      }
    }
    if (!only.empty()) {
      std::vector<std::pair<std::string, std::vector<std::string>>> picked;
      std::vector<std::string> names;
      for (const auto& t : targets) {
        names.push_back(t.first);
        if (t.first == only) picked.push_back(t);
      }
      if (picked.empty()) {
        throw ConfigError(config_path + ": --plugin " + only + ": no such plugin or composition (have: " +
                          (names.empty() ? std::string("none") : JoinNames(names)) + ")");
      }
      targets = picked;
    }
    if (targets.empty()) throw ConfigError(config_path + ": declares no plugins to verify");

    // the states the task really visits: its starts, and a model's rollouts
    const std::vector<TaskStateSet> task_sets = VerifyTaskSets(config, options);

    const std::vector<VerifyReport> reports = VerifyTargets(targets, set, options, task_sets, config.threads);
    int failed = 0;
    for (const auto& report : reports) {
      if (!options.json) std::printf("%s\n", FormatReport(report, options).c_str());
      failed += !report.passed;
    }
    const int status = failed ? kExitNotASymmetry : 0;
    if (options.json) {
      std::printf("%s\n", VerifyJson(config_path, options, reports, status).c_str());
    } else if (failed) {
      std::printf("symx verify: %d of %zu transforms are not symmetries of %s within %.1e\n", failed,
                  targets.size(), options.task->spec().name.c_str(), options.tolerance);
    } else {
      std::printf("symx verify: all %zu transforms are symmetries of %s on interior and start states%s\n",
                  targets.size(), options.task->spec().name.c_str(),
                  options.model.empty() ? "" : " and the model's visited states");
    }
    std::fflush(stdout);
    return status;
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "symx verify: %s\n", OneLine(e.what()).c_str());
    return 1;
  }
}

}  // namespace symx
