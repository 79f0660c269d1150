// The one list of tasks symx knows, keyed by the name configs use
// (`env.task:` in run configs, `task:` in training configs), as mujoco_mpc's
// GetTasks(). Adding a task is one entry in envs/src/task_registry.cc.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "symx/envs/task.h"

namespace symx {

struct TaskOptionInfo {
  std::string key;      // a key of the config's task section
  std::string help;     // what it takes and its default, one line
  bool list = false;    // a YAML list (its items reach the task space-joined)
};

struct TaskEntry {
  std::string name;
  std::string summary;                  // one line
  std::vector<TaskOptionInfo> options;  // the task's own keys, beside task/episodes/seed/batch
  // Builds the task with these options (absent keys: defaults). Throws
  // TaskOptionError naming the key for a value it cannot accept.
  std::function<std::shared_ptr<const Task>(const TaskParams&)> make;
};

const std::vector<TaskEntry>& Tasks();
// nullptr if no task has that name
const TaskEntry* FindTask(const std::string& name);
// "'widowx_reach' or 'point_mass'", for error messages
std::string TaskNameList();
// The task `name` with options `params`; throws std::invalid_argument for an
// unknown name and TaskOptionError for a bad option.
std::shared_ptr<const Task> MakeTask(const std::string& name, const TaskParams& params = {});

// Helpers for a task's option parsing: the value of `key` in params, or
// nullptr; numbers parsed exactly, with TaskOptionError naming the key.
const std::string* FindParam(const TaskParams& params, const std::string& key);
double ParamDouble(const std::string& key, const std::string& text);
std::vector<double> ParamDoubles(const std::string& key, const std::string& text);
// How far x lies outside [low, high] (0 inside), for OutOfDistribution.
inline double DistanceOutside(double x, double low, double high) {
  return x < low ? low - x : x > high ? x - high : 0.0;
}
// Shortest text that reads back to the same double ("0.1", "-3.141592653589793").
std::string ExactText(double value);

}  // namespace symx
