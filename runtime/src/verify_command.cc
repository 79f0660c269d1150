#include <cstdio>
#include <set>

#include "symx/envs/widowx_spec.h"
#include "symx/runtime/commands.h"
#include "symx/runtime/run_config.h"
#include "symx/runtime/symmetry_set.h"
#include "symx/runtime/verifier.h"

namespace symx {

int VerifyCommand(const std::string& config_path, const std::string& only, const VerifyOptions& options) {
  try {
    const RunConfig config = LoadRunConfig(config_path, ConfigUse::kPluginsOnly);
    const SymmetrySet set = SymmetrySet::Load(config, kObsDim, kActDim);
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
    int failed = 0;
    for (const auto& [label, names] : targets) {
      std::vector<const SymmetryTransform*> chain;
      for (const auto& n : names) chain.push_back(&set.Get(n));
      const VerifyReport report = VerifySymmetry(label, chain, options);
      std::printf("%s\n", FormatReport(report, options).c_str());
      failed += !report.passed;
    }
    std::fflush(stdout);
    if (failed) {
      std::fprintf(stderr, "symx verify: %d of %zu transforms are not symmetries of widowx_reach within %.1e\n",
                   failed, targets.size(), options.tolerance);
      return kExitNotASymmetry;
    }
    std::printf("symx verify: all %zu transforms are symmetries of widowx_reach on interior states\n",
                targets.size());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "symx verify: %s\n", e.what());
    return 1;
  }
}

}  // namespace symx
