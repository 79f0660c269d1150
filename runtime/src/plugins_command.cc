#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

#include "symx/runtime/commands.h"
#include "symx/runtime/plugin_checks.h"
#include "symx/runtime/plugin_loader.h"
#include "symx/runtime/run_config.h"
#include "symx/runtime/symmetry_set.h"
#include "symx/common/text_util.h"

namespace symx {
namespace fs = std::filesystem;

namespace {

void PrintLibrary(const PluginLibrary& lib) {
  const symx_plugin& d = lib.descriptor();
  std::vector<std::string> params;
  for (const auto& p : lib.param_names()) params.push_back(PluginText(p.c_str(), 256));
  std::printf("  %-14s abi %u  params [%s]%s\n    %s\n    %s\n", PluginText(d.name, 256).c_str(), d.abi_version,
              JoinNames(params).c_str(), (d.flags & SYMX_PLUGIN_INVOLUTION) ? "  involution" : "",
              PluginText(d.description).c_str(), lib.path().c_str());
}

// libsymx_*.so files in dir, sorted (a folder that cannot be read has none)
std::vector<fs::path> LibrariesIn(const std::string& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string file = it->path().filename().string();
    if (file.size() > 11 && file.rfind("libsymx_", 0) == 0 && it->path().extension() == ".so") {
      out.push_back(it->path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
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
    // every library in every folder: broken ones are listed as unusable (the
    // probe keeps a crashing one out of this process), shadowed ones as such
    std::map<std::string, std::string> first;  // name -> the path a bare name finds
    int failures = 0;
    for (const auto& dir : search) {
      for (const fs::path& file : LibrariesIn(dir)) {
        const std::string f = file.filename().string();
        const std::string name = f.substr(8, f.size() - 11);
        const auto [it, fresh] = first.emplace(name, file.string());
        if (!fresh) {
          std::printf("  %-14s shadowed by %s\n    %s\n", name.c_str(), it->second.c_str(), file.c_str());
          continue;
        }
        try {
          PrintLibrary(*PluginLibrary::Open(file.string(), search));
          std::fflush(stdout);  // the listing so far survives whatever comes next
        } catch (const std::exception& e) {
          std::printf("  %-14s unusable: %s\n", name.c_str(), e.what());
          ++failures;
        }
      }
    }
    if (failures) std::printf("  (%d librar%s found but unusable, see above)\n", failures, failures == 1 ? "y" : "ies");
    if (!config_path.empty()) {
      const SymmetrySet set = SymmetrySet::Load(config, config.env.task->spec().obs_dim, config.env.task->spec().act_dim);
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
    std::fprintf(stderr, "symx plugins: %s\n", OneLine(e.what()).c_str());
    return 1;
  }
}

}  // namespace symx
