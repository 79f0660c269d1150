#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>

#include "symx/runtime/commands.h"
#include "symx/runtime/model.h"
#include "symx/runtime/run_config.h"
#include "symx/runtime/symmetry_set.h"
#include "symx/runtime/text_util.h"
#include "symx/runtime/verifier.h"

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

}  // namespace

int VerifyCommand(const std::string& config_path, const std::string& only, const VerifyOptions& given) {
  try {
    RunConfig config = LoadRunConfig(config_path, ConfigUse::kPluginsOnly);
    // --isolate: every plugin runs in a child process, whatever the config says
    if (given.isolate) {
      for (auto& p : config.plugins) p.isolate = true;
    }
    VerifyOptions options = given;
    options.task = config.env.task;
    options.run_batch = config.env.batch > 0 ? std::min(config.env.batch, config.env.episodes) : config.env.episodes;
    const SymmetrySet set = SymmetrySet::Load(config, options.task->spec().obs_dim, options.task->spec().act_dim);
    // every declared plugin, then every composition the policies use
    std::vector<std::pair<std::string, std::vector<std::string>>> targets;
    std::set<std::string> seen;
    for (const auto& p : config.plugins) {
      targets.push_back({p.name, {p.name}});
      seen.insert(p.name);
    }
    for (const auto& policy : config.policies) {
      for (const auto& chain : policy.candidates) {
        const std::string label = ChainLabel(chain);
        if (seen.insert(label).second) targets.push_back({label, chain});
      }
    }
    if (!only.empty()) {
      std::vector<std::pair<std::string, std::vector<std::string>>> picked;
      std::vector<std::string> names;
      for (const auto& t : targets) {
        names.push_back(t.first);
        if (t.first == only) picked.push_back(t);
      }
      if (picked.empty()) {
        throw ConfigError(config_path + ": --plugin " + only + ": no such plugin or composition (have: " +
                          (names.empty() ? std::string("none") : JoinNames(names)) + ")");
      }
      targets = picked;
    }
    if (targets.empty()) throw ConfigError(config_path + ": declares no plugins to verify");

    // the states the task really visits: its starts, and a model's rollouts
    std::vector<TaskStateSet> task_sets = {
        StartStates(*config.env.task, config.env.seed, std::min(config.env.episodes, kMaxStartStates))};
    if (!options.model.empty()) task_sets.push_back(VisitedStates(options.model, config.env, options.model_episodes));

    int failed = 0;
    std::vector<VerifyReport> reports;  // --json: printed together at the end
    for (const auto& [label, names] : targets) {
      std::vector<const SymmetryTransform*> chain;
      for (const auto& n : names) chain.push_back(&set.Get(n));
      const VerifyReport report = VerifySymmetry(label, chain, options, task_sets);
      if (options.json) {
        reports.push_back(report);
      } else {
        std::printf("%s\n", FormatReport(report, options).c_str());
      }
      failed += !report.passed;
    }
    const int status = failed ? kExitNotASymmetry : 0;
    if (options.json) {
      std::printf("%s\n", VerifyJson(config_path, options, reports, status).c_str());
    } else if (failed) {
      std::printf("symx verify: %d of %zu transforms are not symmetries of %s within %.1e\n", failed,
                  targets.size(), options.task->spec().name.c_str(), options.tolerance);
    } else {
      std::printf("symx verify: all %zu transforms are symmetries of %s on interior and start states%s\n",
                  targets.size(), options.task->spec().name.c_str(),
                  options.model.empty() ? "" : " and the model's visited states");
    }
    std::fflush(stdout);
    return status;
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "symx verify: %s\n", OneLine(e.what()).c_str());
    return 1;
  }
}

}  // namespace symx
