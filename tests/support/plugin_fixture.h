// Opens a shipped or test plugin through the real loader, for widowx_reach
// (15 observations, 6 actions). The shipped reflection and rotation plugins
// have no default indices: they start from widowx_reach's preset of the same
// name (envs/src/widowx_task.cc), and `params` replace or add to it.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "symx/envs/widowx_task.h"
#include "symx/runtime/plugin_loader.h"

namespace symx::testing {

inline std::unique_ptr<SymmetryTransform> MakeTransform(
    const std::string& library, const std::vector<std::pair<std::string, std::string>>& params = {},
    const std::string& name = "") {
  std::vector<std::pair<std::string, std::string>> merged;
  for (const auto& preset : WidowXReachTask().Presets()) {
    if (preset.name == library && preset.library == library) merged = preset.params;
  }
  for (const auto& [key, value] : params) {
    bool replaced = false;
    for (auto& kv : merged) {
      if (kv.first == key) {
        kv.second = value;
        replaced = true;
      }
    }
    if (!replaced) merged.emplace_back(key, value);
  }
  return std::make_unique<SymmetryTransform>(
      name.empty() ? library : name,
      PluginLibrary::Open(library, {SYMX_TEST_PLUGIN_DIR, SYMX_PLUGIN_BUILD_DIR}), merged, 15, 6);
}

inline std::vector<float> Obs(const SymmetryTransform& t, const std::vector<float>& in) {
  std::vector<float> out(in.size());
  t.TransformObs(in.data(), out.data(), static_cast<int64_t>(in.size() / 15));
  return out;
}

inline std::vector<float> Act(const SymmetryTransform& t, const std::vector<float>& obs,
                              const std::vector<float>& action) {
  std::vector<float> out(action.size());
  t.TransformAction(obs.data(), action.data(), out.data(), static_cast<int64_t>(action.size() / 6));
  return out;
}

}  // namespace symx::testing
