#include "symx/runtime/task_config.h"

#include <sstream>

#include "symx/envs/task_registry.h"

namespace symx {
std::vector<std::string> TaskSectionKeys(const YamlValue& section, const std::vector<std::string>& other) {
  std::vector<std::string> keys = {"task"};
  const auto with_other = [&] {
    keys.insert(keys.end(), other.begin(), other.end());
    return keys;
  };
  if (!section.IsMap()) return with_other();  // YamlMap reports the wrong type
  std::string name = "widowx_reach";
  for (const auto& [key, value] : section.Entries()) {
    if (key != "task" || !value.IsScalar()) continue;  // ReadTaskSection reports a non-scalar
    name = value.As<std::string>();
    // an unknown task first: the other keys may well be its own
    if (FindTask(name) == nullptr) value.Fail("expected " + TaskNameList() + ", got '" + name + "'");
  }
  for (const auto& o : FindTask(name)->options) keys.push_back(o.key);
  return with_other();
}

std::shared_ptr<const Task> ReadTaskSection(const YamlMap& m) {
  const std::string name = m.Get<std::string>("task", "widowx_reach");
  const TaskEntry* entry = FindTask(name);
  if (entry == nullptr) m.Child("task").Fail("expected " + TaskNameList() + ", got '" + name + "'");
  TaskParams params;
  for (const auto& o : entry->options) {
    const auto v = m.Find(o.key);
    if (!v) continue;
    if (o.list) {
      std::string text;
      for (const auto& item : v->AsList<std::string>()) text += (text.empty() ? "" : " ") + item;
      params.emplace_back(o.key, text);
    } else {
      params.emplace_back(o.key, v->As<std::string>());
    }
  }
  try {
    return MakeTask(name, params);
  } catch (const TaskOptionError& e) {
    m.Child(e.key()).Fail(e.what());
  }
}

void EmitTaskOptions(YAML::Emitter& out, const Task& task) {
  const TaskEntry* entry = FindTask(task.spec().name);
  for (const auto& [key, value] : task.Options()) {
    bool list = false;
    for (const auto& o : entry->options) list = list || (o.key == key && o.list);
    out << YAML::Key << key << YAML::Value;
    if (!list) {
      out << value;
      continue;
    }
    out << YAML::Flow << YAML::BeginSeq;
    std::istringstream in(value);
    for (std::string item; in >> item;) out << item;
    out << YAML::EndSeq;
  }
}

}  // namespace symx
