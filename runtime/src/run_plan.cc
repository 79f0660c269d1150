#include "run_plan.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <filesystem>
#include <mutex>
#include <set>

#include "run_schema.h"
#include "symx/common/sha256.h"
#include "symx/common/stop_signals.h"
#include "symx/common/text_util.h"
#include "symx/common/worker_pool.h"
#include "symx/runtime/results.h"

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
                        const ActorCriticModel& model, const std::string& model_file, FileHashes& hashes) {
  EnvConfig env = config.env;
  env.batch = env.batch > 0 ? std::min(env.batch, env.episodes) : env.episodes;  // as evaluated
  std::string text = std::string(kResultsVersion) + "|task=" + env.task->spec().name;
  for (const auto& [key, value] : env.task->Options()) text += "|" + key + "=" + value;  // exact text
  SchemaFingerprint fields;  // episodes, seed, batch (run_schema.h)
  VisitEnvFields(fields, env);
  text += "|steps=" + std::to_string(env.task->spec().episode_steps) + fields.text +
          "|choose=" + ChooseModeName(policy.mode);
  // what the model computes, not what was asked (a TorchScript model stays exact); exact
  // adds nothing, so the jobs of runs before `numerics` existed are reused
  if (model.numerics() == Numerics::kFast) text += "|numerics=fast";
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
  // every distinct file, in config order, loaded on config.threads workers
  std::vector<std::string> files;
  std::map<std::string, std::size_t> index_of;
  for (const auto& set : config.model_sets) {
    for (const auto& file : set.files) {
      if (index_of.emplace(file, files.size()).second) files.push_back(file);
    }
  }
  Numerics numerics = Numerics::kExact;
  ParseNumerics(config.numerics, &numerics);  // checked when read
  std::vector<std::unique_ptr<ActorCriticModel>> loaded(files.size());
  std::vector<std::exception_ptr> failed(files.size());
  std::atomic<std::size_t> next{0}, first_failure{files.size()};
  std::atomic<bool> no_stop{false};
  auto load = [&](int) {
    for (std::size_t i = next.fetch_add(1); i < files.size() && i < first_failure.load(); i = next.fetch_add(1)) {
      try {
        loaded[i] = ActorCriticModel::Load(files[i], spec.obs_dim, spec.act_dim, spec.name, ModelEngine::kAuto,
                                           numerics);
      } catch (...) {
        failed[i] = std::current_exception();
        for (std::size_t f = first_failure.load(); i < f && !first_failure.compare_exchange_weak(f, i);) {
        }
      }
    }
  };
  WorkerPool(std::max(1, std::min<int>(config.threads, static_cast<int>(files.size()))), &no_stop, load).Join();

  // the checks in config order, so the first error is the one a sequential load would meet
  ModelMap models;
  for (const auto& set : config.model_sets) {
    std::set<std::string> stems;
    for (const auto& file : set.files) {
      if (!stems.insert(fs::path(file).stem().string()).second) {
        throw ConfigError(config.file + ": models." + set.name + ": two files share the name '" +
                          fs::path(file).stem().string() + "'; results are keyed by it");
      }
      const std::size_t i = index_of.at(file);
      if (failed[i]) std::rethrow_exception(failed[i]);
      if (loaded[i]) models[file] = std::move(loaded[i]);
      for (const auto& policy : config.policies) {  // choose: q scores views with the model's q
        if (policy.mode == ChooseMode::kQ && !models.at(file)->has_q() &&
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
        job.fingerprint = Fingerprint(config, policy, symmetries, *job.model, file, hashes);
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

void ApplyRunOptions(const RunOptions& options, RunConfig& config) {
  if (!options.output.empty()) {
    config.output = fs::absolute(options.output).lexically_normal().string();
    const std::string problem = OutputFolderProblem(options.output, config.output, config.dir);
    if (!problem.empty()) throw ConfigError("--output: " + problem);
  }
  if (options.threads > 0) config.threads = options.threads;
  if (!options.figures) config.figures = false;
  if (options.has_seed) config.env.seed = options.seed;
  if (!options.numerics.empty()) {
    Numerics parsed;
    if (!ParseNumerics(options.numerics, &parsed)) {
      throw ConfigError("--numerics " + options.numerics + ": expected exact or fast");
    }
    config.numerics = options.numerics;
  }
  if (options.episodes > 0) {
    config.env.episodes = options.episodes;
    if (config.env.batch == 0 && options.episodes > kMaxBatch) {
      throw ConfigError("--episodes " + std::to_string(options.episodes) + ": more than " +
                        std::to_string(kMaxBatch) + " episodes at once; set env.batch in " + config.file);
    }
  }
  if (options.policies.empty()) return;
  std::vector<PolicyConfig> kept;
  for (const std::string& name : options.policies) {
    for (const auto& k : kept) {
      if (k.name == name) throw ConfigError(config.file + ": --policy " + name + ": given twice");
    }
    auto it = std::find_if(config.policies.begin(), config.policies.end(),
                           [&](const PolicyConfig& p) { return p.name == name; });
    if (it == config.policies.end()) {
      std::vector<std::string> names;
      for (const auto& p : config.policies) names.push_back(p.name);
      throw ConfigError(config.file + ": --policy " + name + ": no such policy (have: " + JoinNames(names) + ")");
    }
    kept.push_back(*it);
  }
  config.policies = std::move(kept);
  // the summary compares with the baseline only if it ran; else with none
  bool baseline_kept = false;
  for (const auto& p : config.policies) baseline_kept = baseline_kept || p.name == config.baseline;
  if (!baseline_kept) config.baseline.clear();
}


std::string PlanDigest(const std::vector<Job>& jobs) {
  std::string text = std::to_string(jobs.size());
  for (const auto& job : jobs) text += "|" + job.fingerprint + " " + fs::path(job.file).filename().string();
  return Sha256Hex(text);
}

std::string RankHello(const std::vector<Job>& jobs, const std::string& host) {
  const MachineInfo m = ThisMachine();
  return PlanDigest(jobs) + "\n" + OneLine(host) + "\n" + OneLine(m.cpu) + "\n" + OneLine(m.kernels) + "\n" +
         OneLine(m.blas);
}

bool ParseRankHello(const std::string& hello, std::string* digest, std::string* host, MachineInfo* machine) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t end; (end = hello.find('\n', start)) != std::string::npos; start = end + 1) {
    parts.push_back(hello.substr(start, end - start));
  }
  parts.push_back(hello.substr(start));
  if (parts.size() != 5) return false;
  *digest = parts[0];
  *host = parts[1];
  *machine = MachineInfo{parts[2], parts[3], parts[4]};
  return true;
}

void EvaluateOneJob(Job& job, const RunConfig& config, const SymmetrySet& symmetries, std::atomic<int64_t>& steps) {
  const TaskSpec& spec = config.env.task->spec();
  const SymmetrySet instances = symmetries.Instantiate();
  SymmetryPolicy policy(instances.CandidatesOf(*job.policy), job.policy->mode, spec.obs_dim, spec.act_dim,
                        spec.action_low, spec.action_high);
  policy.set_name(job.policy->name);
  job.result.episodes = EvaluateJob(*job.model, policy, config.env, &StopRequested(), &steps);
}

}  // namespace symx
