#include "symx/runtime/verify_setup.h"

#include <algorithm>
#include <filesystem>
#include <memory>

#include "symx/runtime/model.h"
#include "symx/common/yaml_reader.h"

namespace symx {
namespace {

// start states checked: those of the config's episodes, up to this many
constexpr int kMaxStartStates = 10000;

// The states the base policy of `path` visits in the first `episodes`
// episodes of the config's task (every state before each step, with the
// model's action there).
TaskStateSet VisitedStates(const std::string& path, const EnvConfig& env, int episodes) {
  const TaskSpec& spec = env.task->spec();
  const std::unique_ptr<ActorCriticModel> model = ActorCriticModel::Load(path, spec.obs_dim, spec.act_dim);
  const std::unique_ptr<TaskBatch> sim = env.task->MakeBatch(episodes);
  for (int i = 0; i < episodes; ++i) sim->Reset(i, env.seed, i);
  std::vector<float> actions(static_cast<std::size_t>(episodes) * spec.act_dim), rewards(episodes);
  TaskStateSet set;
  set.name = "visited by " + std::filesystem::path(path).filename().string() + " (" + std::to_string(episodes) +
             " episodes)";
  while (!sim->done(0)) {
    model->Act(sim->observations(), episodes, actions.data());
    for (int i = 0; i < episodes; ++i) {
      TaskState s;
      s.state.resize(spec.state_dim());
      sim->GetState(i, s.state.data());
      s.action.assign(&actions[i * spec.act_dim], &actions[(i + 1) * spec.act_dim]);
      set.states.push_back(s);
    }
    sim->Step(actions.data(), rewards.data());
  }
  return set;
}

bool FromCli(const VerifyOptions& o, const std::string& key) {
  return std::find(o.from_cli.begin(), o.from_cli.end(), key) != o.from_cli.end();
}

// an integer key in [low, high]
int IntIn(const YamlMap& map, const std::string& key, int fallback, int low, int high) {
  const auto v = map.Find(key);
  if (!v) return fallback;
  const int64_t x = v->As<int64_t>();
  if (x < low || x > high) {
    v->Fail("expected an integer " + std::to_string(low) + ".." + std::to_string(high) + ", got " + std::to_string(x));
  }
  return static_cast<int>(x);
}

}  // namespace

void ReadVerifySection(const std::string& config_path, VerifyOptions* o) {
  const YamlDocument doc = YamlDocument::Load(config_path);
  const YamlValue root = doc.root();
  if (!root.IsMap() || !root.node()["verify"]) return;
  const YamlValue section(root.node()["verify"], std::make_shared<std::string>(root.file()), "verify");
  if (section.IsNull()) return;
  section.CheckUniqueKeys();
  const YamlMap map(section, {"steps", "states", "clip_states", "tolerance", "seed"});
  if (!FromCli(*o, "steps")) o->steps = IntIn(map, "steps", o->steps, 1, kMaxVerifySteps);
  if (!FromCli(*o, "states")) o->states = IntIn(map, "states", o->states, 1, 100000000);
  if (!FromCli(*o, "clip_states")) o->clip_states = IntIn(map, "clip_states", o->clip_states, 0, 100000000);
  if (!FromCli(*o, "tolerance")) {
    if (const auto v = map.Find("tolerance")) {
      const double t = v->As<double>();
      if (!(t >= 1e-12 && t <= 1e6)) v->Fail("expected a number 1e-12..1e6, got " + v->As<std::string>());
      o->tolerance = t;
    }
  }
  if (!FromCli(*o, "seed")) o->seed = map.Get<uint64_t>("seed", o->seed);
}

VerifyOptions VerifyOptionsFor(const std::string& config_path, const RunConfig& config, const VerifyOptions& given) {
  VerifyOptions options = given;
  ReadVerifySection(config_path, &options);
  options.task = config.env.task;
  options.run_batch = config.env.batch > 0 ? std::min(config.env.batch, config.env.episodes) : config.env.episodes;
  return options;
}

std::vector<TaskStateSet> VerifyTaskSets(const RunConfig& config, const VerifyOptions& options) {
  std::vector<TaskStateSet> sets = {
      StartStates(*config.env.task, config.env.seed, std::min(config.env.episodes, kMaxStartStates))};
  if (!options.model.empty()) sets.push_back(VisitedStates(options.model, config.env, options.model_episodes));
  return sets;
}

}  // namespace symx
