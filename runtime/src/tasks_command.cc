// `symx tasks`: what the task registry holds, for people writing configs.
#include <cstdio>

#include "symx/envs/task_registry.h"
#include "symx/runtime/commands.h"

namespace symx {

int TasksCommand() {
  for (const TaskEntry& entry : Tasks()) {
    const auto task = entry.make({});
    const TaskSpec& s = task->spec();
    std::printf("%s: %s\n", entry.name.c_str(), entry.summary.c_str());
    std::printf("  %d observations, %d actions, %d steps per episode\n", s.obs_dim, s.act_dim, s.episode_steps);
    std::string metrics;
    for (const auto& m : s.metrics) metrics += (metrics.empty() ? "" : ", ") + m;
    std::printf("  metrics: %s; success: %s\n", metrics.c_str(), s.success.c_str());
    if (entry.options.empty()) std::printf("  config keys: none beside task, episodes, seed, batch\n");
    if (!entry.options.empty()) std::printf("  config keys (beside task, episodes, seed, batch):\n");
    for (const auto& o : entry.options) std::printf("    %s: %s\n", o.key.c_str(), o.help.c_str());
    const auto presets = task->Presets();
    if (!presets.empty()) std::printf("  plugin presets (`preset: NAME` in a plugin entry):\n");
    for (const auto& p : presets) {
      std::string params;
      for (const auto& [k, v] : p.params) params += (params.empty() ? "" : ", ") + k + ": [" + v + "]";
      std::printf("    %s: library %s {%s}: %s\n", p.name.c_str(), p.library.c_str(), params.c_str(), p.about.c_str());
    }
  }
  return 0;
}

}  // namespace symx
