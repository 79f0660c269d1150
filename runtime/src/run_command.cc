#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "symx/runtime/atomic_file.h"
#include "symx/runtime/commands.h"
#include "symx/runtime/evaluator.h"
#include "symx/runtime/figures.h"
#include "symx/runtime/model.h"
#include "symx/runtime/output_lock.h"
#include "symx/runtime/results.h"
#include "symx/runtime/run_config.h"
#include "symx/runtime/sha256.h"
#include "symx/runtime/stop_signals.h"
#include "symx/runtime/symmetry_set.h"
#include "symx/runtime/text_util.h"
#include "symx/runtime/worker_pool.h"

namespace symx {
namespace fs = std::filesystem;

namespace {

struct Job {
  JobResult result;  // identity fields filled before running
  const ActorCriticModel* model = nullptr;
  const PolicyConfig* policy = nullptr;
  std::string fingerprint;
  std::string file;
  bool done = false;
};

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
constexpr const char* kResultsVersion = "symx-results-3";
std::string Fingerprint(const RunConfig& config, const PolicyConfig& policy, const SymmetrySet& set,
                        const std::string& model_file, FileHashes& hashes) {
  const EnvConfig& env = config.env;
  const int batch = env.batch > 0 ? std::min(env.batch, env.episodes) : env.episodes;  // as evaluated
  std::string text = std::string(kResultsVersion) + "|task=" + env.task->spec().name;
  for (const auto& [key, value] : env.task->Options()) text += "|" + key + "=" + value;  // exact text
  text += "|steps=" + std::to_string(env.task->spec().episode_steps) +
          "|episodes=" + std::to_string(env.episodes) + "|seed=" + std::to_string(env.seed) +
          "|batch=" + std::to_string(batch) + "|choose=" + ChooseModeName(policy.mode);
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

// a word for a POSIX shell: quoted unless plainly safe
std::string ShellWord(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "0123456789_-+=./,:@%") == std::string::npos) {
    return word;
  }
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// the command that resumes this run: the same options, without --fresh
std::string ResumeCommand(const std::string& config_path, const RunOptions& options) {
  std::string out = "symx run";
  if (!options.output.empty()) out += " --output " + ShellWord(options.output);
  if (options.threads > 0) out += " --threads " + std::to_string(options.threads);
  for (const auto& p : options.policies) out += " --policy " + ShellWord(p);
  if (!options.progress) out += " --no-progress";
  if (!options.figures) out += " --no-figures";
  return out + " " + ShellWord(config_path);
}

void ShowProgress(const std::atomic<int64_t>& steps, int64_t total_steps, int jobs_done, int jobs,
                  double seconds) {
  const double pct = total_steps ? 100.0 * steps.load() / total_steps : 100.0;
  std::fprintf(stderr, "\r  %5.1f%%  jobs %d/%d  %.1f s  %.0fk steps/s   ", pct, jobs_done, jobs, seconds,
               seconds > 0 ? steps.load() / seconds / 1000.0 : 0.0);
  std::fflush(stderr);
}

void RemoveIfFile(const fs::path& path) {
  std::error_code ec;
  if (fs::is_regular_file(fs::symlink_status(path, ec)) || fs::is_symlink(fs::symlink_status(path, ec))) {
    fs::remove(path, ec);
  }
}

}  // namespace

int RunCommand(const std::string& config_path, const RunOptions& options) {
  // from the start: a signal while models load stops the run before any job (exit 130)
  const StopOnSignals signals;
  try {
    RunConfig config = LoadRunConfig(config_path);
    if (!options.output.empty()) {
      config.output = fs::absolute(options.output).lexically_normal().string();
      const std::string problem = OutputFolderProblem(options.output, config.output, config.dir);
      if (!problem.empty()) throw ConfigError("--output: " + problem);
    }
    if (options.threads > 0) config.threads = options.threads;
    if (!options.figures) config.figures = false;
    if (!options.policies.empty()) {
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
    UseSingleThreadedTorch();

    // one run per results folder at a time; held until this function returns
    const OutputLock lock(config.output);
    const fs::path out(config.output);
    const std::string jobs_dir = (out / "jobs").string();
    fs::create_directories(jobs_dir);
    RemoveStaleTempFiles(config.output);  // left by a killed run
    RemoveStaleTempFiles(jobs_dir);

    // libraries are opened once; each job makes its own plugin instances (they may keep state)
    const TaskSpec& spec = config.env.task->spec();
    const SymmetrySet symmetries = SymmetrySet::Load(config, spec.obs_dim, spec.act_dim);
    // the resolved config names the library files that were opened, so it reads back anywhere
    for (auto& p : config.plugins) p.library = symmetries.Get(p.name).library().path();
    std::map<std::string, std::unique_ptr<ActorCriticModel>> models;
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

    // jobs: model set x model x policy; finished ones come from an earlier run
    FileHashes hashes;
    std::vector<Job> jobs;
    for (const auto& set : config.model_sets) {
      for (const auto& file : set.files) {
        for (const auto& policy : config.policies) {
          if (std::find(policy.model_sets.begin(), policy.model_sets.end(), set.name) ==
              policy.model_sets.end()) {
            continue;
          }
          Job job;
          job.result.model_set = set.name;
          job.result.model_file = file;
          job.result.policy = policy.name;
          job.result.choose = policy.mode;
          job.result.candidate_labels = {"identity"};
          job.result.metric_names = spec.metrics;
          for (const auto& c : symmetries.CandidatesOf(policy)) job.result.candidate_labels.push_back(c.label);
          job.model = models[file].get();
          job.policy = &policy;
          job.fingerprint = Fingerprint(config, policy, symmetries, file, hashes);
          job.file = (fs::path(jobs_dir) / JobFileName(job.result)).string();
          if (!options.fresh) {
            auto previous = ReadJobCsv(job.file, job.fingerprint, spec.metrics);
            if (previous && static_cast<int>(previous->episodes.size()) == config.env.episodes) {
              job.result.episodes = std::move(previous->episodes);
              job.done = true;
            }
          }
          jobs.push_back(std::move(job));
        }
      }
    }

    int resumed = 0;
    for (const auto& job : jobs) resumed += job.done;
    const int64_t steps_per_job = static_cast<int64_t>(config.env.episodes) * spec.episode_steps;
    std::printf("symx run: %zu jobs (%zu models, %zu policies, %d episodes each)%s\n", jobs.size(),
                models.size(), config.policies.size(), config.env.episodes,
                resumed ? (", " + std::to_string(resumed) + " already done").c_str() : "");
    std::fflush(stdout);

    // run the rest across the worker threads
    std::atomic<std::size_t> next{0};
    std::atomic<int64_t> steps{0};
    std::atomic<int> finished{resumed};
    std::mutex error_mutex;
    std::string first_error;
    const auto start = std::chrono::steady_clock::now();
    auto worker = [&](int) {
      while (!StopRequested().load()) {
        const std::size_t i = next.fetch_add(1);
        if (i >= jobs.size()) return;
        Job& job = jobs[i];
        if (job.done) continue;
        try {
          // this job's own plugin instances: results never depend on which thread ran what before
          const SymmetrySet instances = symmetries.Instantiate();
          SymmetryPolicy policy(instances.CandidatesOf(*job.policy), job.policy->mode, spec.obs_dim, spec.act_dim,
                                spec.action_low, spec.action_high);
          policy.set_name(job.policy->name);
          job.result.episodes = EvaluateJob(*job.model, policy, config.env, &StopRequested(), &steps);
          WriteFileAtomically(job.file, JobCsv(job.result, job.fingerprint));
          job.done = true;
          finished.fetch_add(1);
        } catch (const Interrupted&) {
          return;
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (first_error.empty()) {
            first_error = "job " + job.result.model_set + "/" + fs::path(job.result.model_file).stem().string() +
                          "/" + job.result.policy + ": " + e.what();
          }
          StopRequested().store(true);
          return;
        }
      }
    };
    const int to_run = static_cast<int>(jobs.size()) - resumed;
    WorkerPool pool(std::min(config.threads, std::max(to_run, 0)), &StopRequested(), worker);
    const bool show = options.progress && ::isatty(STDERR_FILENO);
    const int64_t total_steps = static_cast<int64_t>(to_run) * steps_per_job;
    while (show && finished.load() < static_cast<int>(jobs.size()) && !StopRequested().load()) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ShowProgress(steps, total_steps, finished.load(), static_cast<int>(jobs.size()), s);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    pool.Join();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (show) std::fprintf(stderr, "\r%80s\r", "");

    if (!first_error.empty()) {
      std::fprintf(stderr, "symx run: %s\n", first_error.c_str());
      return 1;
    }
    if (finished.load() < static_cast<int>(jobs.size())) {
      std::fprintf(stderr, "symx run: interrupted; %d of %zu jobs finished and kept in %s; resume with: %s\n",
                   finished.load(), jobs.size(), jobs_dir.c_str(), ResumeCommand(config_path, options).c_str());
      return kExitInterrupted;
    }

    // The folder's top level describes one run: config, episodes and summary
    // are first written to temporaries (a full disk here leaves the previous
    // set whole), then the previous summary and figures go and the new set is
    // renamed in, summary last.
    std::vector<JobResult> results;
    for (auto& job : jobs) results.push_back(std::move(job.result));
    const RunSummary summary = Summarize(results, config.baseline, config.statistics);
    FileSet set;
    set.Add((out / "config.resolved.yaml").string(), ResolvedConfigYaml(config));
    set.Add((out / "episodes.csv").string(), EpisodesCsv(results));
    set.Add((out / "summary.json").string(), SummaryJson(summary));
    RemoveIfFile(out / "summary.json");
    for (const std::string& figure : FigureFiles()) RemoveIfFile(out / figure);
    set.Commit();
    std::printf("%s", SummaryTable(summary).c_str());
    std::printf("symx run: %.2f s, %.0f control steps/s; results in %s\n", seconds,
                seconds > 0 ? steps.load() / seconds : 0.0, config.output.c_str());
    if (config.figures) {
      std::string message;
      if (DrawFigures(config.output, &message)) {
        std::printf("symx run: figures: %s\n", message.c_str());
      } else {
        std::fprintf(stderr, "symx run: warning: no figures drawn: %s\n", message.c_str());
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "symx run: %s\n", OneLine(e.what()).c_str());
    return 1;
  }
}

}  // namespace symx
