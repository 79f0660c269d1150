#include "train_sidecar.h"

#include <fmt/format.h>

#include <sstream>

#include "symx/envs/task_registry.h"
#include "symx/envs/widowx_task.h"
#include "symx/models/sidecar_json.h"
#include "symx/models/trainer_version.h"
#include "hyperparameters.h"
#include "symx/common/atomic_file.h"
#include "symx/common/text_util.h"

namespace fs = std::filesystem;

namespace symx {
namespace {

// The task's options as sidecar lines: `  "start": "fixed",` and list options
// as number arrays (`  "base_range": [-3.14, 3.14],`).
std::string TaskOptionsJson(const Task& task) {
  std::string out;
  const TaskEntry* entry = FindTask(task.spec().name);
  for (const auto& [key, value] : task.Options()) {
    bool list = false;
    for (const auto& o : entry->options) list = list || (o.key == key && o.list);
    std::string json = JsonString(value);
    if (list) {
      std::istringstream in(value);
      json = "[";
      for (std::string item; in >> item;) json += (json.size() > 1 ? ", " : "") + item;
      json += "]";
    }
    out += "  " + JsonString(key) + ": " + json + ",\n";
  }
  return out;
}

// low, high: the task's action bounds (one pair for every component)
std::string HyperJson(A2CHyperParams p, float low, float high) {
  SchemaJsonWriter json;
  VisitHyperParams(json, p, low, high);
  return json.Json();
}

std::string HyperJson(const TrainConfig& c) {
  const TaskSpec& spec = c.task->spec();
  return HyperJson(c.hp, spec.action_low[0], spec.action_high[0]);
}

// The config as the sidecar records it: relative to the model folder, so that
// shipped files hold no path of the machine that trained them.
std::string ConfigForSidecar(const TrainConfig& c) {
  std::error_code ec;
  const fs::path config = fs::weakly_canonical(fs::absolute(c.file), ec);
  const fs::path folder = fs::weakly_canonical(fs::absolute(c.output), ec);
  fs::path rel = ec ? fs::path() : config.lexically_relative(folder);
  if (rel.empty()) rel = fs::path(c.file).filename();  // other root: the name alone
  return rel.generic_string();
}

}  // namespace

std::string ModelStem(uint64_t seed) { return fmt::format("a2c_seed{:03d}", seed); }

std::string RunKey(const TrainConfig& c, int64_t steps) {
  const Task& task = *c.task;
  std::string task_key;
  if (const auto* widowx = dynamic_cast<const WidowXReachTask*>(&task)) {
    // the key of trainer 2.0.0 before tasks were a registry, so that its models still count as done
    const WidowXReachOptions& o = widowx->options();
    task_key = fmt::format("{}|{}", StartModeName(o.start),
                           o.start == StartMode::kRandomBase ? fmt::format("{},{}", o.base_low, o.base_high)
                                                             : std::string("-"));
  } else {
    task_key = "task=" + task.spec().name;
    for (const auto& [k, v] : task.Options()) task_key += "," + k + "=" + v;
  }
  std::string key = fmt::format("{}|{}|{}|{}|{}", kTrainerVersion, task_key, steps, c.eval_episodes,
                                HyperJson(c));
  if (c.FastTanh()) key += "|numerics=fast";  // exact adds nothing: earlier models keep their key
  return Fnv1aHex(key);
}

bool SidecarHasRunKey(const fs::path& json, const std::string& run_key) {
  try {
    const auto fields = JsonTopLevelStrings(ReadFile(json.string()));
    const auto it = fields.find("run_key");
    return it != fields.end() && it->second == run_key;
  } catch (const std::exception&) {
    return false;
  }
}

std::string SidecarJson(const TrainConfig& c, const std::string& run_key, const SidecarResults& r) {
  const TaskSpec& spec = c.task->spec();
  return fmt::format(
      "{{\n  \"format\": \"symx-actor-critic\",\n  \"file\": \"{}.pt\",\n  \"obs_dim\": {},\n"
      "  \"act_dim\": {},\n  \"seed\": {},\n  \"task\": \"{}\",\n{}"
      "  \"steps\": {},\n  \"episodes\": {},\n"
      "  \"train_success_50mm_last100\": {:.4f},\n  \"train_mean_return_last100\": {:.4f},\n"
      "  \"eval_episodes\": {},\n  \"eval_success_50mm\": {:.4f},\n  \"eval_mean_return\": {:.4f},\n"
      "  \"eval_policy\": \"deterministic (policy mean, clipped to the action bounds); episodes from index {} of the seed's training stream, never trained on\",\n"
      "  \"hyperparameters\": {},\n  \"trainer\": \"{}\",\n  \"trainer_version\": \"{}\",\n"
      "  \"ensemble_size\": {},\n  \"ensemble_wall_time_s\": {:.2f},\n  \"engine\": {},\n  \"numerics\": {},\n"
      "  \"machine\": {},\n"
      "  \"config\": {},\n"
      "  \"run_key\": {}\n}}\n",
      ModelStem(r.seed), spec.obs_dim, spec.act_dim, r.seed, spec.name, TaskOptionsJson(*c.task), r.steps,
      r.episodes, r.train_success, r.train_return, c.eval_episodes, r.eval_success, r.eval_return,
      A2CEnsemble::kEvalEpisodeBase, HyperJson(c), "symx_train (LibTorch A2C, batched ensemble)",
      kTrainerVersion, r.ensemble_size, r.ensemble_wall_time_s, JsonString(r.engine), JsonString(c.numerics),
      MachineJson(r.machine),
      JsonString(ConfigForSidecar(c)),
      JsonString(run_key));
}

}  // namespace symx
