// Planning `symx run`: the command line's overrides, which jobs (model set x
// model x policy) a config asks for, the fingerprint that decides whether a
// finished job file is reused, the models loaded once for all of them, and
// one job's episodes (for every rank, run_command.cc and run_ranks.cc).
// Internal to runtime/.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "symx/runtime/commands.h"
#include "symx/runtime/evaluator.h"
#include "symx/common/machine.h"
#include "symx/runtime/model.h"
#include "symx/runtime/run_config.h"
#include "symx/runtime/symmetry_set.h"

namespace symx {

struct Job {
  JobResult result;  // identity fields filled when planned; episodes once run (or read back)
  const ActorCriticModel* model = nullptr;
  const PolicyConfig* policy = nullptr;
  std::string fingerprint;
  std::string file;  // jobs/<set>__<model>__<policy>.csv
  bool done = false;
};

using ModelMap = std::map<std::string, std::unique_ptr<ActorCriticModel>>;

// Every model of every set, loaded and checked once against the task's sizes (and
// for choose: q, that it has a q method), on config.threads threads; the error
// is the first in config order, as if loaded one by one.
// Two files of a set sharing a stem are a ConfigError (results are keyed by it).
ModelMap LoadModels(const RunConfig& config);

// The jobs in order; finished ones (same fingerprint, every episode) come back
// from jobs_dir unless `fresh`.
std::vector<Job> PlanJobs(const RunConfig& config, const SymmetrySet& symmetries, const ModelMap& models,
                          const std::string& jobs_dir, bool fresh);

// The command line's overrides of the config: output folder, threads,
// figures, and a subset of its policies (the baseline kept only if it runs).
void ApplyRunOptions(const RunOptions& options, RunConfig& config);

// Every job's fingerprint and file, in order, as one hash: ranks whose digests
// differ would compute other results (other config, model or plugin files).
std::string PlanDigest(const std::vector<Job>& jobs);

// What a rank says to rank 0 before it asks for a job: its plan's digest, its
// host and its machine (symx/common/machine.h), one per line.
std::string RankHello(const std::vector<Job>& jobs, const std::string& host);
// The parts of a hello; false where it is not RankHello's form (another symx).
bool ParseRankHello(const std::string& hello, std::string* digest, std::string* host, MachineInfo* machine);

// One job's episodes into job.result: its own plugin instances (results never
// depend on which thread or rank ran what before). Throws Interrupted on a
// signal (StopRequested).
void EvaluateOneJob(Job& job, const RunConfig& config, const SymmetrySet& symmetries, std::atomic<int64_t>& steps);

}  // namespace symx
