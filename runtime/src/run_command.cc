// `symx run CONFIG`: planning the jobs (run_plan.cc), running them on worker
// threads (and, under mpirun, on the other ranks: run_ranks.cc), and
// reporting the results.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "symx/common/atomic_file.h"
#include "symx/runtime/commands.h"
#include "symx/runtime/evaluator.h"
#include "symx/runtime/figures.h"
#include "symx/runtime/model.h"
#include "symx/common/output_lock.h"
#include "symx/runtime/results.h"
#include "symx/runtime/run_config.h"
#include "symx/common/stop_signals.h"
#include "symx/runtime/symmetry_set.h"
#include "symx/common/text_util.h"
#include "symx/common/worker_pool.h"
#include "symx/common/mpi_jobs.h"
#include "run_plan.h"
#include "run_ranks.h"

namespace symx {
namespace fs = std::filesystem;

namespace {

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
  if (options.episodes > 0) out += " --episodes " + std::to_string(options.episodes);
  if (options.has_seed) out += " --seed " + std::to_string(options.seed);
  for (const auto& p : options.policies) out += " --policy " + ShellWord(p);
  if (!options.progress) out += " --no-progress";
  if (!options.figures) out += " --no-figures";
  return out + " " + ShellWord(config_path);
}

void RemoveIfFile(const fs::path& path) {
  std::error_code ec;
  if (fs::is_regular_file(fs::symlink_status(path, ec)) || fs::is_symlink(fs::symlink_status(path, ec))) {
    fs::remove(path, ec);
  }
}

// What running the jobs left: the first error (empty if none), how many jobs
// are done (resumed ones included), control steps and seconds.
struct Execution {
  std::string first_error;
  int finished = 0;
  int64_t steps = 0;
  double seconds = 0;
  std::vector<RankMachine> other_ranks;  // under MPI: each other rank's machine (its hello)
};

// One job of this process: its episodes (run_plan.cc), then its job file.
// The job's file goes to `writer`, which writes, flushes and renames it on its
// own thread (the worker goes on to its next job).
void RunOneJob(Job& job, const RunConfig& config, const SymmetrySet& symmetries, std::atomic<int64_t>& steps,
               BackgroundWriter& writer) {
  EvaluateOneJob(job, config, symmetries, steps);
  writer.Write(job.file, JobCsv(job.result, job.fingerprint));
  job.done = true;
}

// Runs the unfinished jobs on config.threads workers; each job writes its job
// file when it ends. Stops at the first error or a signal (StopRequested).
// Under mpirun (rank 0 of a distributed world) the other ranks take jobs from
// the same queue and send their job files here, written as if run here.
Execution ExecuteJobs(std::vector<Job>& jobs, const RunConfig& config, const SymmetrySet& symmetries,
                      bool progress, MpiWorld& world, std::atomic<bool>& served) {
  const TaskSpec& spec = config.env.task->spec();
  int resumed = 0;
  for (const auto& job : jobs) resumed += job.done;
  const int to_run = static_cast<int>(jobs.size()) - resumed;
  const int64_t job_steps = static_cast<int64_t>(config.env.episodes) * spec.episode_steps;
  ProgressLine line("run", "steps", to_run * job_steps, progress);
  std::atomic<int64_t>& steps = line.done();
  std::atomic<std::size_t> next{0};
  std::atomic<int> finished{resumed};
  line.set_note([&] { return "jobs " + std::to_string(finished.load()) + "/" + std::to_string(jobs.size()); });
  std::mutex error_mutex;
  std::string first_error;
  auto fail = [&](const std::string& error) {
    std::lock_guard<std::mutex> lock(error_mutex);
    if (first_error.empty()) first_error = error;
    StopRequested().store(true);
  };
  auto job_name = [](const Job& job) {
    return "job " + job.result.model_set + "/" + fs::path(job.result.model_file).stem().string() + "/" +
           job.result.policy;
  };
  // the next unfinished job, for any rank; -1 when none is left or stopping
  auto take = [&]() -> int {
    while (!StopRequested().load()) {
      const std::size_t i = next.fetch_add(1);
      if (i >= jobs.size()) return -1;
      if (!jobs[i].done) return static_cast<int>(i);
    }
    return -1;
  };
  RankZeroJobs remote;
  remote.take = [&](int* index, std::string*) { return (*index = take()) >= 0; };
  remote.result = [&](int rank, int index, const std::string& csv) {
    Job& job = jobs.at(static_cast<std::size_t>(index));
    WriteFileAtomically(job.file, csv);  // then read back as a resumed run would
    auto got = ReadJobCsv(job.file, job.fingerprint, spec.metrics, job.result.start_names);
    if (!got || static_cast<int>(got->episodes.size()) != config.env.episodes) {
      RemoveIfFile(job.file);
      throw std::runtime_error(job_name(job) + ": its result differs from rank 0's plan (rank " +
                               std::to_string(rank) + " has other model or plugin files, or another symx)");
    }
    job.result.episodes = std::move(got->episodes);
    job.done = true;
    finished.fetch_add(1);
    steps.fetch_add(job_steps);
  };
  remote.error = [&](int rank, const std::string& error) { fail("rank " + std::to_string(rank) + ": " + error); };
  std::mutex ranks_mutex;
  std::vector<RankMachine> other_ranks;
  remote.hello = [&, digest = PlanDigest(jobs)](int rank, const std::string& hello) {
    RankMachine said;
    std::string plan;
    if (!ParseRankHello(hello, &plan, &said.host, &said.machine) || plan != digest) {
      throw std::runtime_error("its jobs differ from rank 0's (other model or plugin files, another config, "
                               "another symx on that node, or numerics: fast where its CPU has no native engine)");
    }
    said.rank = rank;
    std::lock_guard<std::mutex> lock(ranks_mutex);
    other_ranks.push_back(std::move(said));
  };
  // every job file in place before this returns (its destructor waits), also after a stop
  BackgroundWriter writer([&](const std::string& error) { fail(error); });
  const auto start = std::chrono::steady_clock::now();
  const int serving = world.distributed() ? 1 : 0;  // worker 0 answers the other ranks
  auto worker = [&](int index) {
    if (index < serving) {
      served = true;
      ServeJobs(world, remote);
      return;
    }
    for (int i = take(); i >= 0; i = take()) {
      try {
        RunOneJob(jobs[i], config, symmetries, steps, writer);
        finished.fetch_add(1);
      } catch (const Interrupted&) {
        return;
      } catch (const std::exception& e) {
        fail(job_name(jobs[i]) + ": " + e.what());
        return;
      }
    }
  };
  WorkerPool pool(serving + std::min(config.threads, std::max(to_run, 0)), &StopRequested(), worker);
  pool.Join(&line);
  writer.Finish();
  std::lock_guard<std::mutex> lock(error_mutex);
  std::sort(other_ranks.begin(), other_ranks.end(),
            [](const RankMachine& a, const RankMachine& b) { return a.rank < b.rank; });
  return {first_error, finished.load(), steps.load(),
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), std::move(other_ranks)};
}

// The folder's top level describes one run: config, episodes and summary are
// first written to temporaries (a full disk here leaves the previous set
// whole), then the previous summary and figures go and the new set is renamed
// in, summary last. Prints the table; draws the figures if asked.
void ReportResults(const RunConfig& config, std::vector<Job>& jobs, const Execution& run, const ModelMap& models) {
  const fs::path out(config.output);
  std::vector<JobResult> results;
  for (auto& job : jobs) results.push_back(std::move(job.result));
  RunSummary summary = Summarize(results, config.baseline, config.statistics);
  // every model and plugin library of the run, hashed again as they are now
  std::vector<std::string> model_files, plugin_files;
  for (const auto& r : results) model_files.push_back(r.model_file);
  for (const auto& p : config.plugins) plugin_files.push_back(p.library);
  summary.provenance = MakeProvenance(model_files, plugin_files, run.seconds);
  summary.provenance->other_ranks = run.other_ranks;
  for (const auto& [file, model] : models) {
    ++(std::string(model->engine()) == "native" ? summary.provenance->native_models
                                                : summary.provenance->torchscript_models);
    if (model->numerics() == Numerics::kFast) ++summary.provenance->fast_models;
  }
  FileSet set;
  set.Add((out / "config.resolved.yaml").string(), ResolvedConfigYaml(config));
  set.Add((out / "episodes.csv").string(), EpisodesCsv(results));
  set.Add((out / "summary.json").string(), SummaryJson(summary));
  RemoveIfFile(out / "summary.json");
  for (const std::string& figure : FigureFiles()) RemoveIfFile(out / figure);
  set.Commit();
  std::printf("%s", SummaryTable(summary).c_str());
  std::printf("symx run: %.2f s, %.0f control steps/s; results in %s\n", run.seconds,
              run.seconds > 0 ? run.steps / run.seconds : 0.0, config.output.c_str());
  if (!config.figures) return;
  std::string message;
  if (DrawFigures(config.output, &message)) {
    std::printf("symx run: figures: %s\n", message.c_str());
  } else {
    std::fprintf(stderr, "symx run: warning: no figures drawn: %s\n", message.c_str());
  }
}

// Models the native engine does not compute ran on the TorchScript
// interpreter (1.3-1.5x slower a control step): say how many and why (the first one's),
// after the results, so that a failed run still ends in its one error line.
void PrintInterpretedModels(const ModelMap& models) {
  std::size_t interpreted = 0;
  const ActorCriticModel* first = nullptr;
  for (const auto& [file, model] : models) {
    if (std::string(model->engine()) == "native") continue;
    if (interpreted++ == 0) first = model.get();
  }
  if (first == nullptr) return;
  std::fflush(stdout);  // after the table and the figures' line, also in a pipe
  std::fprintf(stderr, "symx run: note: %zu of %zu models ran on the TorchScript interpreter, not the native engine "
               "(slower); %s: %s\n", interpreted, models.size(), first->path().c_str(), first->engine_reason().c_str());
}

}  // namespace

int RunCommand(const std::string& config_path, const RunOptions& options) {
  // from the start: a signal while models load stops the run before any job (exit 130)
  const StopOnSignals signals;
  bool quiet = false;
  const std::string missing = options.single_process ? std::string() : MpiWorld::MissingMpi(&quiet);
  if (!missing.empty()) {
    if (!quiet) std::fprintf(stderr, "symx run: %s\n", missing.c_str());
    return 1;
  }
  std::unique_ptr<MpiWorld> world;
  try {
    world = std::make_unique<MpiWorld>(!options.single_process);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "symx run: %s\n", OneLine(e.what()).c_str());
    return 1;
  }
  if (world->rank() > 0) return RunOtherRank(*world, config_path, options);  // run_ranks.cc
  std::atomic<bool> served{false};  // the other ranks were started (else they wait to be ended)
  try {
    RunConfig config = LoadRunConfig(config_path);
    ApplyRunOptions(options, config);
    UseSingleThreadedTorch();

    // one run per results folder at a time; held until this function returns
    const OutputLock lock(config.output);
    const std::string jobs_dir = (fs::path(config.output) / "jobs").string();
    fs::create_directories(jobs_dir);
    RemoveStaleTempFiles(config.output);  // left by a killed run
    RemoveStaleTempFiles(jobs_dir);

    // libraries are opened once; each job makes its own plugin instances (they may keep state)
    const TaskSpec& spec = config.env.task->spec();
    const SymmetrySet symmetries = SymmetrySet::Load(config, spec.obs_dim, spec.act_dim);
    // the resolved config names the library files that were opened, so it reads back anywhere
    for (auto& p : config.plugins) p.library = symmetries.Get(p.name).library().path();
    const ModelMap models = LoadModels(config);
    std::vector<Job> jobs = PlanJobs(config, symmetries, models, jobs_dir, options.fresh);

    int resumed = 0;
    for (const auto& job : jobs) resumed += job.done;
    const std::string ranks = world->distributed() ? " on " + std::to_string(world->size()) + " ranks" : "";
    std::printf("symx run: %zu jobs (%zu models, %zu policies, %d episodes each)%s%s\n", jobs.size(),
                models.size(), config.policies.size(), config.env.episodes, ranks.c_str(),
                resumed ? (", " + std::to_string(resumed) + " already done").c_str() : "");
    std::fflush(stdout);
    const std::string binding = world->BindingWarning(config.threads);
    if (!binding.empty()) std::fprintf(stderr, "symx run: %s\n", binding.c_str());

    const Execution run = ExecuteJobs(jobs, config, symmetries, options.progress, *world, served);
    if (!run.first_error.empty()) {
      std::fprintf(stderr, "symx run: %s\n", OneLine(run.first_error).c_str());
      return 1;
    }
    if (run.finished < static_cast<int>(jobs.size())) {
      std::fprintf(stderr, "symx run: interrupted; %d of %zu jobs finished and kept in %s; resume with: %s\n",
                   run.finished, jobs.size(), jobs_dir.c_str(),
                   ((world->distributed() ? "mpirun -n " + std::to_string(world->size()) + " " : std::string()) +
                    ResumeCommand(config_path, options)).c_str());
      return kExitInterrupted;
    }
    ReportResults(config, jobs, run, models);
    PrintInterpretedModels(models);
    return 0;
  } catch (const std::exception& e) {
    if (world->distributed() && !served) EndBeforeStart(*world);
    std::fprintf(stderr, "symx run: %s\n", OneLine(e.what()).c_str());
    return 1;
  }
}

}  // namespace symx
