// Planning `symx run`: which jobs (model set x model x policy) a config asks
// for, the fingerprint that decides whether a finished job file is reused,
// and the models loaded once for all of them. Internal to runtime/.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "symx/runtime/evaluator.h"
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
// for choose: q, that it has a q method).
// Two files of a set sharing a stem are a ConfigError (results are keyed by it).
ModelMap LoadModels(const RunConfig& config);

// The jobs in order; finished ones (same fingerprint, every episode) come back
// from jobs_dir unless `fresh`.
std::vector<Job> PlanJobs(const RunConfig& config, const SymmetrySet& symmetries, const ModelMap& models,
                          const std::string& jobs_dir, bool fresh);

}  // namespace symx
