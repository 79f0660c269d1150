#include "symx/envs/task_registry.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "symx/envs/pendulum.h"
#include "symx/envs/point_mass.h"
#include "symx/envs/reacher.h"
#include "symx/envs/widowx_task.h"

namespace symx {

// The task list. A new task: its files in envs/, one entry here, docs/tasks.md.
const std::vector<TaskEntry>& Tasks() {
  static const std::vector<TaskEntry> tasks = {
      {"widowx_reach",
       "WidowX 250 reach (rl_reach widowx_reacher-v28, the paper's task; kinematic, MuJoCo)",
       {{"start", "fixed (default: the start pose) or random_base (q1 drawn from base_range)", false},
        {"base_range", "[low, high] q1 range of random_base starts, within +-3.2 (default [-pi, pi])", true}},
       [](const TaskParams& p) -> std::shared_ptr<const Task> { return WidowXReachTask::FromParams(p); }},
      {"point_mass",
       "a point moving in the plane toward a goal (the minimal example task of docs/tasks.md)",
       {{"start", "center (default) or random (uniform in the arena)", false},
        {"terminate", "false (default) or true (the episode ends at the goal: a terminal state)", false}},
       [](const TaskParams& p) -> std::shared_ptr<const Task> { return PointMassTask::FromParams(p); }},
      {"pendulum",
       "Gymnasium Pendulum-v1 in MuJoCo (swing up and hold a torque-limited rod): 3 obs, 1 action, 200 steps",
       {},
       [](const TaskParams& p) -> std::shared_ptr<const Task> { return PendulumTask::FromParams(p); }},
      {"reacher",
       "Gymnasium Reacher-v5 in MuJoCo (a torque-driven two-link arm reaching a target): 10 obs, 2 actions, 50 steps",
       {{"version", "v5 (default: 10 obs, distance after the step) or v4 (11 obs with dz, distance before)", false},
        {"start", "gym (default: q ~ U(-0.1, 0.1)) or full_circle (q0 ~ U(-pi, pi))", false}},
       [](const TaskParams& p) -> std::shared_ptr<const Task> { return ReacherTask::FromParams(p); }},
  };
  return tasks;
}

const TaskEntry* FindTask(const std::string& name) {
  for (const auto& t : Tasks()) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

std::string TaskNameList() {
  std::string out;
  const auto& tasks = Tasks();
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    if (i > 0) out += i + 1 == tasks.size() ? " or " : ", ";
    out += "'" + tasks[i].name + "'";
  }
  return out;
}

std::shared_ptr<const Task> MakeTask(const std::string& name, const TaskParams& params) {
  const TaskEntry* entry = FindTask(name);
  if (entry == nullptr) throw std::invalid_argument("unknown task '" + name + "': expected " + TaskNameList());
  for (const auto& [key, value] : params) {
    bool known = false;
    for (const auto& o : entry->options) known = known || o.key == key;
    if (!known) throw TaskOptionError(key, "task " + name + " has no option '" + key + "'");
  }
  return entry->make(params);
}

const std::string* FindParam(const TaskParams& params, const std::string& key) {
  for (const auto& [k, v] : params) {
    if (k == key) return &v;
  }
  return nullptr;
}

double ParamDouble(const std::string& key, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) {
    throw TaskOptionError(key, "expected a finite number, got '" + text + "'");
  }
  return v;
}

std::vector<double> ParamDoubles(const std::string& key, const std::string& text) {
  std::istringstream in(text);
  std::vector<double> out;
  for (std::string item; in >> item;) out.push_back(ParamDouble(key, item));
  return out;
}

std::string ExactText(double value) {
  char buf[40];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, value);
    if (std::strtod(buf, nullptr) == value) break;
  }
  return buf;
}

std::vector<std::string> TaskSpec::StateNames() const {
  std::vector<std::string> names;
  for (const auto& b : state_blocks) {
    for (int k = 0; k < b.size; ++k) {
      if (k < static_cast<int>(b.elements.size())) {
        names.push_back(b.elements[k]);
      } else {
        names.push_back(b.size == 1 ? b.name : b.name + std::to_string(k + 1));
      }
    }
  }
  return names;
}

std::string TaskSpec::ObsName(int i) const {
  std::string out = "obs[" + std::to_string(i) + "]";
  if (i >= 0 && i < static_cast<int>(obs_names.size())) out += " " + obs_names[i];
  return out;
}

std::string TaskSpec::ActionName(int i) const {
  std::string out = "action[" + std::to_string(i) + "]";
  if (i >= 0 && i < static_cast<int>(action_names.size())) out += " " + action_names[i];
  return out;
}

}  // namespace symx
