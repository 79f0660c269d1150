#include <cstdio>
#include <filesystem>
#include <set>

#include "symx/envs/widowx_spec.h"
#include "symx/runtime/commands.h"
#include "symx/runtime/plugin_loader.h"
#include "symx/runtime/run_config.h"
#include "symx/runtime/symmetry_set.h"

namespace symx {
namespace fs = std::filesystem;

namespace {

void PrintLibrary(const PluginLibrary& lib) {
  const symx_plugin& d = lib.descriptor();
  std::printf("  %-14s abi %u  params [%s]%s\n    %s\n    %s\n", d.name, d.abi_version,
              JoinNames(lib.param_names()).c_str(),
              (d.flags & SYMX_PLUGIN_INVOLUTION) ? "  involution" : "", d.description ? d.description : "",
              lib.path().c_str());
}

}  // namespace

int PluginsCommand(const std::string& config_path) {
  try {
    std::vector<std::string> dirs;
    RunConfig config;
    if (!config_path.empty()) {
      config = LoadRunConfig(config_path, ConfigUse::kPluginsOnly);
      dirs.push_back(config.dir);
      dirs.insert(dirs.end(), config.plugin_path.begin(), config.plugin_path.end());
    }
    const std::vector<std::string> search = PluginSearchPath(dirs);
    std::printf("plugin search path:\n");
    for (const auto& d : search) std::printf("  %s\n", d.c_str());
    std::printf("plugin libraries found:\n");
    std::set<std::string> seen;
    int failures = 0;
    for (const auto& dir : search) {
      std::error_code ec;
      for (const auto& entry : fs::directory_iterator(dir, ec)) {
        const std::string file = entry.path().filename().string();
        if (file.rfind("libsymx_", 0) != 0 || entry.path().extension() != ".so") continue;
        const std::string name = file.substr(8, file.size() - 11);
        if (!seen.insert(name).second) continue;  // shadowed by an earlier folder
        try {
          PrintLibrary(*PluginLibrary::Open(entry.path().string(), search));
        } catch (const PluginError& e) {
          std::printf("  %-14s unusable: %s\n", name.c_str(), e.what());
          ++failures;
        }
      }
    }
    if (failures) std::printf("  (%d librar%s found but unusable, see above)\n", failures, failures == 1 ? "y" : "ies");
    if (!config_path.empty()) {
      const SymmetrySet set = SymmetrySet::Load(config, kObsDim, kActDim);
      std::printf("declared in %s:\n", config_path.c_str());
      for (const auto& p : config.plugins) {
        std::string params;
        for (const auto& [k, v] : p.params) params += (params.empty() ? "" : ", ") + k + ": " + v;
        std::printf("  %-16s library %-12s %s\n", p.name.c_str(), p.library.c_str(), params.c_str());
      }
      for (const auto& policy : config.policies) {
        std::string labels = "identity";
        for (const auto& c : set.CandidatesOf(policy)) labels += ", " + c.label;
        std::printf("  policy %-14s candidates: %s\n", policy.name.c_str(), labels.c_str());
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "symx plugins: %s\n", e.what());
    return 1;
  }
}

}  // namespace symx
