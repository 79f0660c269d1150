// Results of a run (contract 4): per-job CSV files (which make runs
// resumable), one CSV row per episode, a JSON summary in the paper's terms,
// and the console table.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "symx/runtime/evaluator.h"
#include "symx/runtime/provenance.h"
#include "symx/runtime/statistics.h"

namespace symx {

// One job's episodes as CSV, headed by a fingerprint line so that a rerun
// reuses the file only if the job is the same.
std::string JobCsv(const JobResult& job, const std::string& fingerprint);
// Parses a JobCsv file of a task with these metrics and start state names;
// nullopt if missing, unreadable, another fingerprint or other columns.
std::optional<JobResult> ReadJobCsv(const std::string& path, const std::string& fingerprint,
                                    const std::vector<std::string>& metric_names,
                                    const std::vector<std::string>& start_names);

// Job files keep every number exactly (%.17g), so that a resumed run writes
// the same bytes as an uninterrupted one. Fields are quoted per RFC 4180.

// All episodes: model_set, model, policy, episode, seed, return, the task's
// metrics (widowx_reach: min_distance, final_distance), success, wins
// (label:steps|...), mean_value_gap, steps, first_success_step (empty:
// never), view_share (label:share|..., wins / steps), then start_<name> per
// entry of the start state (TaskSpec::StateNames()). For the average modes
// wins, mean_value_gap and view_share are empty: every view acted.
std::string EpisodesCsv(const std::vector<JobResult>& jobs);

// Per (model set, policy): the paper's numbers.
struct GroupSummary {
  std::string model_set, policy;
  std::vector<std::string> candidate_labels;
  ChooseMode choose = ChooseMode::kValue;
  int models = 0;
  double success_mean = 0, success_std = 0;  // % over models (population std)
  double return_mean = 0, return_std = 0;    // mean episode return, over models
  std::vector<std::string> model_files;
  std::vector<double> model_success;         // % per model
  std::vector<double> model_return;          // mean episode return per model
  std::vector<double> return_quantiles;      // of model_return: min, 25 %, median, 75 %, max
  int above_90 = 0;                          // models with success > 90 %
  // against the baseline policy on the same models (-1 if no baseline)
  int reward_improved = -1;                  // mean return > baseline's
  int success_at_least = -1;                 // success >= baseline's
  std::vector<double> win_fraction;          // share of steps won per candidate (empty when averaged)
  double mean_value_gap = 0;                 // NaN (JSON null) when averaged
  // over models, with percentile bootstrap intervals (docs/statistics.md)
  stats::Estimates success_stats, return_stats;
  stats::Profile success_profile;            // share of models above each success % (0..100)
};

// One metric of a policy against the baseline, paired by model file.
struct MetricComparison {
  stats::Estimates difference;               // of d = policy - baseline per model
  stats::WilcoxonResult wilcoxon;            // two-sided, zeros dropped, no continuity correction
  double wilcoxon_p_holm = 0;                // over the policies compared in the model set
  stats::SignResult sign;
  double sign_p_holm = 0;
  stats::Improvement improvement;            // P(policy > baseline), rliable's unpaired definition
};

struct Comparison {
  std::string model_set, policy, baseline;
  int paired_models = 0;
  MetricComparison success, reward;          // success % and mean episode return
};

struct RunSummary {
  std::string baseline;
  int episodes_per_job = 0;
  std::vector<GroupSummary> groups;
  stats::BootstrapOptions statistics;        // resamples, seed and confidence used
  std::vector<Comparison> comparisons;       // every policy but the baseline, per model set
  std::optional<Provenance> provenance;      // summary.json's last object, if set (symx run sets it)
};

// Each estimate draws from its own stream, StreamSeed(seed, "<set>/<policy>/<what>"),
// so adding a policy to a run leaves the other intervals as they were.
RunSummary Summarize(const std::vector<JobResult>& jobs, const std::string& baseline,
                     const stats::BootstrapOptions& statistics = {});
std::string SummaryJson(const RunSummary& summary);
std::string SummaryTable(const RunSummary& summary);

// Job file name: <set>__<model stem>__<policy>.csv
std::string JobFileName(const JobResult& job);

}  // namespace symx
