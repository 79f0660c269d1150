#include "run_plan.h"

#include <algorithm>
#include <filesystem>
#include <set>

#include "run_schema.h"
#include "symx/runtime/results.h"
#include "symx/common/sha256.h"

namespace symx {
namespace fs = std::filesystem;

namespace {

// Contents hashes, each file read once per run.
class FileHashes {
 public:
  const std::string& Of(const std::string& path) {
    auto it = hashes_.find(path);
    if (it == hashes_.end()) it = hashes_.emplace(path, Sha256FileHex(path)).first;
    return it->second;
  }

 private:
  std::map<std::string, std::string> hashes_;
};

// What must match for a finished job file to be reused: every setting that
// can change a number, and the contents of the model and plugin files.
// kResultsVersion changes whenever the engine's results for the same inputs
// would, or the job file format does.
constexpr const char* kResultsVersion = "symx-results-4";
std::string Fingerprint(const RunConfig& config, const PolicyConfig& policy, const SymmetrySet& set,
                        const std::string& model_file, FileHashes& hashes) {
  EnvConfig env = config.env;
  env.batch = env.batch > 0 ? std::min(env.batch, env.episodes) : env.episodes;  // as evaluated
  std::string text = std::string(kResultsVersion) + "|task=" + env.task->spec().name;
  for (const auto& [key, value] : env.task->Options()) text += "|" + key + "=" + value;  // exact text
  SchemaFingerprint fields;  // episodes, seed, batch (run_schema.h)
  VisitEnvFields(fields, env);
  text += "|steps=" + std::to_string(env.task->spec().episode_steps) + fields.text +
          "|choose=" + ChooseModeName(policy.mode);
  for (const auto& chain : policy.candidates) {
    text += "|[";
    for (const auto& name : chain) {
      for (const auto& p : config.plugins) {
        if (p.name != name) continue;
        text += hashes.Of(set.Get(name).library().path()) + "{";  // a rebuilt plugin invalidates
        for (const auto& [k, v] : p.params) text += k + "=" + v + ";";
        text += "}";
      }
    }
    text += "]";
  }
  return Sha256Hex(text + "|model=" + hashes.Of(model_file));
}

}  // namespace

ModelMap LoadModels(const RunConfig& config) {
  const TaskSpec& spec = config.env.task->spec();
  ModelMap models;
  for (const auto& set : config.model_sets) {
    std::set<std::string> stems;
    for (const auto& file : set.files) {
      if (!stems.insert(fs::path(file).stem().string()).second) {
        throw ConfigError(config.file + ": models." + set.name + ": two files share the name '" +
                          fs::path(file).stem().string() + "'; results are keyed by it");
      }
      if (!models.count(file)) models[file] = ActorCriticModel::Load(file, spec.obs_dim, spec.act_dim);
      for (const auto& policy : config.policies) {  // choose: q scores views with the model's q
        if (policy.mode == ChooseMode::kQ && !models[file]->has_q() &&
            std::find(policy.model_sets.begin(), policy.model_sets.end(), set.name) != policy.model_sets.end()) {
          throw ConfigError(config.file + ": policies." + policy.name + ": model " + file +
                            " has no q(obs, act) method; choose: q needs one");
        }
      }
    }
  }
  return models;
}

std::vector<Job> PlanJobs(const RunConfig& config, const SymmetrySet& symmetries, const ModelMap& models,
                          const std::string& jobs_dir, bool fresh) {
  const TaskSpec& spec = config.env.task->spec();
  FileHashes hashes;
  std::vector<Job> jobs;
  for (const auto& set : config.model_sets) {
    for (const auto& file : set.files) {
      for (const auto& policy : config.policies) {
        if (std::find(policy.model_sets.begin(), policy.model_sets.end(), set.name) == policy.model_sets.end()) {
          continue;
        }
        Job job;
        job.result.model_set = set.name;
        job.result.model_file = file;
        job.result.policy = policy.name;
        job.result.choose = policy.mode;
        job.result.candidate_labels = {"identity"};
        job.result.metric_names = spec.metrics;
        job.result.start_names = spec.StateNames();
        for (const auto& c : symmetries.CandidatesOf(policy)) job.result.candidate_labels.push_back(c.label);
        job.model = models.at(file).get();
        job.policy = &policy;
        job.fingerprint = Fingerprint(config, policy, symmetries, file, hashes);
        job.file = (fs::path(jobs_dir) / JobFileName(job.result)).string();
        if (!fresh) {
          auto previous = ReadJobCsv(job.file, job.fingerprint, spec.metrics, job.result.start_names);
          if (previous && static_cast<int>(previous->episodes.size()) == config.env.episodes) {
            job.result.episodes = std::move(previous->episodes);
            job.done = true;
          }
        }
        jobs.push_back(std::move(job));
      }
    }
  }
  return jobs;
}

}  // namespace symx
