// The task section that run configs (`env:`) and training configs (top level)
// share: `task:` names a registry entry (envs/task_registry.h) and the task's
// own keys sit beside it (widowx_reach: start, base_range).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "symx/envs/task.h"
#include "symx/common/yaml_reader.h"

namespace symx {

// The keys a map with a task section accepts: task, the named task's own keys,
// then `other`. Fails at `task` for an unknown task (default widowx_reach).
std::vector<std::string> TaskSectionKeys(const YamlValue& section, const std::vector<std::string>& other);

// The configured task of the section; a value the task refuses fails at its key.
std::shared_ptr<const Task> ReadTaskSection(const YamlMap& section);

// The task's options (TaskParams text) as YAML values: numbers stay numbers,
// list options become flow lists. Appended to an open YAML map.
void EmitTaskOptions(YAML::Emitter& out, const Task& task);

}  // namespace symx
