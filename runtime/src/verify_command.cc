#include <algorithm>
#include <cstdio>
#include <set>

#include "symx/runtime/commands.h"
#include "symx/runtime/run_config.h"
#include "symx/runtime/symmetry_set.h"
#include "symx/common/text_util.h"
#include "symx/runtime/verifier.h"
#include "symx/runtime/verify_setup.h"

namespace symx {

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

    int failed = 0;
    std::vector<VerifyReport> reports;  // --json: printed together at the end
    for (const auto& [label, names] : targets) {
      std::vector<const SymmetryTransform*> chain;
      for (const auto& n : names) chain.push_back(&set.Get(n));
      const VerifyReport report = VerifySymmetry(label, chain, options, task_sets);
      if (options.json) {
        reports.push_back(report);
      } else {
        std::printf("%s\n", FormatReport(report, options).c_str());
      }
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
