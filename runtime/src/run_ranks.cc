#include "run_ranks.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <vector>

#include "symx/common/mpi_jobs.h"
#include "symx/common/text_util.h"
#include "symx/runtime/results.h"
#include "symx/runtime/run_config.h"
#include "symx/runtime/symmetry_set.h"
#include "run_plan.h"

namespace symx {
namespace fs = std::filesystem;

int RunOtherRank(MpiWorld& world, const std::string& config_path, const RunOptions& options) {
  char host[256] = "?";
  gethostname(host, sizeof host - 1);
  const std::string me = std::string(host);
  RunConfig config;
  std::unique_ptr<SymmetrySet> symmetries;
  ModelMap models;
  std::vector<Job> jobs;
  std::string setup_error;
  try {
    config = LoadRunConfig(config_path);
    ApplyRunOptions(options, config);
    UseSingleThreadedTorch();
    const TaskSpec& spec = config.env.task->spec();
    symmetries = std::make_unique<SymmetrySet>(SymmetrySet::Load(config, spec.obs_dim, spec.act_dim));
    models = LoadModels(config);
    // fresh: rank 0 alone knows which jobs are done; the folder is only named here
    jobs = PlanJobs(config, *symmetries, models, (fs::path(config.output) / "jobs").string(), true);
  } catch (const std::exception& e) {
    setup_error = "on " + me + ": " + OneLine(e.what());
  }
  auto work = [&](int index, const std::string&, std::string* csv) {
    if (index < 0 || static_cast<std::size_t>(index) >= jobs.size()) {
      throw std::runtime_error("on " + me + ": rank 0 asked for job " + std::to_string(index) + " of " +
                               std::to_string(jobs.size()) + " planned here (is the config the same on every node?)");
    }
    Job& job = jobs[static_cast<std::size_t>(index)];
    std::atomic<int64_t> steps{0};
    try {
      EvaluateOneJob(job, config, *symmetries, steps);
    } catch (const Interrupted&) {
      return false;
    } catch (const std::exception& e) {
      throw std::runtime_error("job " + job.result.model_set + "/" + fs::path(job.result.model_file).stem().string() +
                               "/" + job.result.policy + " (on " + me + "): " + e.what());
    }
    *csv = JobCsv(job.result, job.fingerprint);
    job.result.episodes.clear();  // rank 0 keeps them
    return true;
  };
  return WorkForRankZero(world, setup_error.empty() ? config.threads : 1, work, setup_error, RankHello(jobs, me));
}

}  // namespace symx
