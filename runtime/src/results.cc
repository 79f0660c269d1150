#include "symx/runtime/results.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "results_statistics.h"
#include "symx/common/csv.h"
#include "symx/common/text_util.h"

namespace symx {
namespace {

std::string Fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

template <typename T, typename F>
std::string JsonArray(const std::vector<T>& values, F&& f) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) out += (i ? ", " : "") + f(values[i]);
  return out + "]";
}

std::string WinsText(const JobResult& job, const EpisodeResult& e) {
  std::string out;
  for (std::size_t k = 0; k < e.wins.size(); ++k) {
    out += (k ? "|" : "") + job.candidate_labels[k] + ":" + std::to_string(e.wins[k]);
  }
  return out;
}

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, sep)) out.push_back(item);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

// min, quartiles and max, linear interpolation between order statistics (numpy's default)
std::vector<double> Quantiles(std::vector<double> v) {
  if (v.empty()) return {};
  std::sort(v.begin(), v.end());
  std::vector<double> out;
  for (double q : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    const double pos = q * (v.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(pos);
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    out.push_back(v[lo] + (pos - lo) * (v[hi] - v[lo]));
  }
  return out;
}

void MeanStd(const std::vector<double>& v, double* mean, double* stddev) {
  double m = 0, s = 0;
  for (double x : v) m += x;
  m /= std::max<std::size_t>(v.size(), 1);
  for (double x : v) s += (x - m) * (x - m);
  *mean = m;
  *stddev = std::sqrt(s / std::max<std::size_t>(v.size(), 1));
}

// "identity:0.62|reflect_y:0.38": the share of the episode's steps each view won
std::string ViewShareText(const JobResult& job, const EpisodeResult& e) {
  std::string out;
  for (std::size_t k = 0; k < e.wins.size(); ++k) {
    const double share = e.steps > 0 ? static_cast<double>(e.wins[k]) / e.steps : 0.0;
    out += (k ? "|" : "") + job.candidate_labels[k] + ":" + FormatG(share, 4);
  }
  return out;
}

// The columns: fixed ones around the task's metrics (widowx_reach: min_distance,
// final_distance), then what a user needs to look at one episode: its length,
// the step of first success, each view's share and the start state
// (widowx_reach: start_q1 .. start_q5, start_goal_x .. start_goal_z).
std::string EpisodeHeader(const std::vector<std::string>& metric_names, const std::vector<std::string>& start_names) {
  std::string out = "model_set,model,policy,episode,seed,return,";
  for (const auto& m : metric_names) out += m + ",";
  out += "success,wins,mean_value_gap,steps,first_success_step,view_share";
  for (const auto& s : start_names) out += ",start_" + s;
  return out;
}

// `digits`: 9 for episodes.csv, 17 for job files (exact: a resumed run reproduces every output)
std::string EpisodeRow(const JobResult& job, const EpisodeResult& e, int digits) {
  const std::string gap = std::isnan(e.mean_value_gap) ? "" : FormatG(e.mean_value_gap, digits);
  std::vector<std::string> fields = {job.model_set, job.model_file, job.policy, std::to_string(e.episode),
                                     std::to_string(e.seed), FormatG(e.episode_return, digits)};
  for (double m : e.metrics) fields.push_back(FormatG(m, digits));
  fields.insert(fields.end(), {e.success ? "1" : "0", WinsText(job, e), gap, std::to_string(e.steps),
                               e.first_success_step < 0 ? "" : std::to_string(e.first_success_step),
                               ViewShareText(job, e)});
  for (double s : e.start) fields.push_back(FormatG(s, digits));
  return CsvRow(fields);
}

}  // namespace

std::string JobFileName(const JobResult& job) {
  return job.model_set + "__" + std::filesystem::path(job.model_file).stem().string() + "__" +
         job.policy + ".csv";
}

std::string JobCsv(const JobResult& job, const std::string& fingerprint) {
  std::string out =
      "# fingerprint: " + fingerprint + "\n" + EpisodeHeader(job.metric_names, job.start_names) + "\n";
  for (const auto& e : job.episodes) out += EpisodeRow(job, e, 17) + "\n";
  return out;
}

namespace {

// a job file's number; throws (caught below: the file is not reused) if it is not one
double JobNumber(const std::string& text) {
  const std::optional<double> value = ParseDouble(text);
  if (!value) throw std::invalid_argument("not a number: " + text);
  return *value;
}

}  // namespace

std::optional<JobResult> ReadJobCsv(const std::string& path, const std::string& fingerprint,
                                    const std::vector<std::string>& metric_names,
                                    const std::vector<std::string>& start_names) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::string line;
  if (!std::getline(in, line) || line != "# fingerprint: " + fingerprint) return std::nullopt;
  if (!std::getline(in, line) || line != EpisodeHeader(metric_names, start_names)) return std::nullopt;
  const std::size_t metrics = metric_names.size(), columns = 12 + metrics + start_names.size();
  std::stringstream rest;
  rest << in.rdbuf();
  const auto rows = ParseCsv(rest.str());
  if (!rows) return std::nullopt;
  JobResult job;
  job.metric_names = metric_names;
  job.start_names = start_names;
  try {
    for (const auto& f : *rows) {
      if (f.size() != columns) return std::nullopt;
      job.model_set = f[0];
      job.model_file = f[1];
      job.policy = f[2];
      EpisodeResult e;
      e.episode = std::stoi(f[3]);
      e.seed = std::stoull(f[4]);
      e.episode_return = JobNumber(f[5]);
      for (std::size_t m = 0; m < metrics; ++m) e.metrics.push_back(JobNumber(f[6 + m]));
      const std::size_t rest = 6 + metrics;  // success, wins, mean_value_gap
      e.success = f[rest] == "1";
      std::vector<std::string> labels;
      if (!f[rest + 1].empty()) {
        for (const auto& w : Split(f[rest + 1], '|')) {
          const auto colon = w.rfind(':');
          if (colon == std::string::npos) return std::nullopt;
          labels.push_back(w.substr(0, colon));
          e.wins.push_back(std::stoi(w.substr(colon + 1)));
        }
      }
      job.candidate_labels = labels;
      e.mean_value_gap = f[rest + 2].empty() ? std::nan("") : JobNumber(f[rest + 2]);
      e.steps = std::stoi(f[rest + 3]);
      e.first_success_step = f[rest + 4].empty() ? -1 : std::stoi(f[rest + 4]);
      // rest + 5, view_share, follows from wins and steps
      for (std::size_t s = 0; s < start_names.size(); ++s) e.start.push_back(JobNumber(f[rest + 6 + s]));
      job.episodes.push_back(std::move(e));
    }
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (job.episodes.empty()) return std::nullopt;
  return job;
}

std::string EpisodesCsv(const std::vector<JobResult>& jobs) {
  // every job of a run evaluates the same task
  const JobResult empty;
  const JobResult& shape = jobs.empty() ? empty : jobs.front();
  std::string out = EpisodeHeader(shape.metric_names, shape.start_names) + "\n";
  for (const auto& job : jobs) {
    for (const auto& e : job.episodes) out += EpisodeRow(job, e, 9) + "\n";
  }
  return out;
}

RunSummary Summarize(const std::vector<JobResult>& jobs, const std::string& baseline,
                     const stats::BootstrapOptions& statistics) {
  RunSummary summary;
  summary.baseline = baseline;
  summary.statistics = statistics;
  // groups in first-seen order; per group, per model file
  std::map<std::pair<std::string, std::string>, std::size_t> index;
  std::map<std::tuple<std::string, std::string, std::string>, std::pair<double, double>> per_model;
  for (const auto& job : jobs) {
    const auto key = std::make_pair(job.model_set, job.policy);
    if (!index.count(key)) {
      index[key] = summary.groups.size();
      GroupSummary g;
      g.model_set = job.model_set;
      g.policy = job.policy;
      g.candidate_labels = job.candidate_labels;
      g.choose = job.choose;
      if (ChoosesOneView(g.choose)) g.win_fraction.assign(job.candidate_labels.size(), 0.0);
      summary.groups.push_back(std::move(g));
    }
    GroupSummary& g = summary.groups[index[key]];
    double successes = 0, returns = 0, gap = 0;
    for (const auto& e : job.episodes) {
      successes += e.success;
      returns += e.episode_return;
      gap += e.mean_value_gap;
      for (std::size_t k = 0; k < e.wins.size() && k < g.win_fraction.size(); ++k) g.win_fraction[k] += e.wins[k];
    }
    const double n = static_cast<double>(job.episodes.size());
    summary.episodes_per_job = static_cast<int>(job.episodes.size());
    g.model_files.push_back(job.model_file);
    g.model_success.push_back(100.0 * successes / n);
    g.model_return.push_back(returns / n);
    g.mean_value_gap += gap / n;
    per_model[{job.model_set, job.policy, job.model_file}] = {100.0 * successes / n, returns / n};
  }
  for (auto& g : summary.groups) {
    g.models = static_cast<int>(g.model_files.size());
    MeanStd(g.model_success, &g.success_mean, &g.success_std);
    MeanStd(g.model_return, &g.return_mean, &g.return_std);
    g.return_quantiles = Quantiles(g.model_return);
    g.mean_value_gap = ChoosesOneView(g.choose) ? g.mean_value_gap / std::max(g.models, 1)
                                                      : std::nan("");  // no view chose alone
    double steps = 0;
    for (double w : g.win_fraction) steps += w;
    for (double& w : g.win_fraction) w = steps > 0 ? w / steps : 0;
    for (double s : g.model_success) g.above_90 += s > 90.0;
    if (baseline.empty() || g.policy == baseline) continue;  // nothing to compare the baseline with
    int improved = 0, at_least = 0, compared = 0;
    for (int m = 0; m < g.models; ++m) {
      auto it = per_model.find({g.model_set, baseline, g.model_files[m]});
      if (it == per_model.end()) continue;
      ++compared;
      improved += g.model_return[m] > it->second.second;
      at_least += g.model_success[m] >= it->second.first;
    }
    if (compared == g.models) {
      g.reward_improved = improved;
      g.success_at_least = at_least;
    }
  }
  AddStatistics(&summary);
  return summary;
}

std::string SummaryJson(const RunSummary& s) {
  std::string out = "{\n  \"baseline\": " + JsonString(s.baseline) + ",\n  \"episodes_per_model\": " +
                    std::to_string(s.episodes_per_job) + ",\n" + RunStatisticsJson(s) + "  \"groups\": [\n";
  for (std::size_t i = 0; i < s.groups.size(); ++i) {
    const GroupSummary& g = s.groups[i];
    out += "    {\n";
    out += "      \"model_set\": " + JsonString(g.model_set) + ",\n";
    out += "      \"policy\": " + JsonString(g.policy) + ",\n";
    out += "      \"models\": " + std::to_string(g.models) + ",\n";
    out += "      \"choose\": " + JsonString(ChooseModeName(g.choose)) + ",\n";
    out += "      \"success_mean_percent\": " + JsonNumber(g.success_mean) + ",\n";
    out += "      \"success_std_percent\": " + JsonNumber(g.success_std) + ",\n";
    out += "      \"return_mean\": " + JsonNumber(g.return_mean) + ",\n";
    out += "      \"return_std\": " + JsonNumber(g.return_std) + ",\n";
    out += "      \"return_quantiles_min_q1_median_q3_max\": " + JsonArray(g.return_quantiles, JsonNumber) + ",\n";
    out += "      \"models_above_90_percent\": " + std::to_string(g.above_90) + ",\n";
    out += "      \"models_reward_improved_vs_baseline\": " +
           (g.reward_improved < 0 ? std::string("null") : std::to_string(g.reward_improved)) + ",\n";
    out += "      \"models_success_at_least_baseline\": " +
           (g.success_at_least < 0 ? std::string("null") : std::to_string(g.success_at_least)) + ",\n";
    out += "      \"mean_value_gap\": " + JsonNumber(g.mean_value_gap) + ",\n";
    out += "      \"candidates\": " + JsonArray(g.candidate_labels, JsonString) + ",\n";
    // null for the average modes: every view acted, none won
    out += "      \"win_fraction\": " +
           (ChoosesOneView(g.choose) ? JsonArray(g.win_fraction, JsonNumber) : std::string("null")) + ",\n";
    out += GroupStatisticsJson(g);
    out += "      \"model_files\": " + JsonArray(g.model_files, JsonString) + ",\n";
    out += "      \"model_success_percent\": " + JsonArray(g.model_success, JsonNumber) + ",\n";
    out += "      \"model_mean_return\": " + JsonArray(g.model_return, JsonNumber) + "\n";
    out += i + 1 < s.groups.size() ? "    },\n" : "    }\n";
  }
  if (!s.provenance) return out + "  ]\n}\n";
  return out + "  ],\n  \"provenance\": " + ProvenanceJson(*s.provenance, "  ") + "\n}\n";
}

std::string SummaryTable(const RunSummary& s) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof(line), "%-16s %-28s %4s  %-20s  %-24s  %-18s  %5s  %-9s  %-10s  %s\n", "models",
                "policy", "n", "success % mean+-std", "success % IQM [CI]", "return mean+-std", ">90%", "reward up",
                "success >=", "steps won per candidate");
  out += line;
  for (const auto& g : s.groups) {
    std::string wins = ChoosesOneView(g.choose) ? "" : "all views averaged";
    for (std::size_t k = 0; k < g.win_fraction.size(); ++k) {
      wins += (k ? " " : "") + g.candidate_labels[k] + " " + Fmt("%.1f%%", 100.0 * g.win_fraction[k]);
    }
    const std::string up = g.reward_improved < 0 || g.policy == s.baseline
                               ? "-" : std::to_string(g.reward_improved) + "/" + std::to_string(g.models);
    const std::string ge = g.success_at_least < 0 || g.policy == s.baseline
                               ? "-" : std::to_string(g.success_at_least) + "/" + std::to_string(g.models);
    std::snprintf(line, sizeof(line), "%-16s %-28s %4d  %8.2f +- %-8.2f  %-24s  %7.2f +- %-7.2f  %5d  %-9s  %-10s  %s\n",
                  g.model_set.c_str(), g.policy.c_str(), g.models, g.success_mean, g.success_std,
                  IntervalCell(g.success_stats.iqm, g.success_stats.iqm_ci).c_str(), g.return_mean, g.return_std,
                  g.above_90, up.c_str(), ge.c_str(), wins.c_str());
    out += line;
  }
  // the distribution of the models' mean reward (the paper's Fig. 3)
  std::snprintf(line, sizeof(line), "\n%-16s %-28s  %-53s  %s\n", "models", "policy",
                "mean reward per model: min / 25% / median / 75% / max", "IQM [CI]");
  out += line;
  for (const auto& g : s.groups) {
    const auto& q = g.return_quantiles;
    if (q.size() != 5) continue;
    std::snprintf(line, sizeof(line), "%-16s %-28s  %7.2f / %7.2f / %7.2f / %7.2f / %7.2f  %s\n", g.model_set.c_str(),
                  g.policy.c_str(), q[0], q[1], q[2], q[3], q[4],
                  IntervalCell(g.return_stats.iqm, g.return_stats.iqm_ci).c_str());
    out += line;
  }
  const stats::BootstrapOptions& o = s.statistics;
  std::snprintf(line, sizeof(line),
                "IQM: mean of the middle 50 %% of models; [CI]: %g %% percentile bootstrap over models, %d "
                "resamples, seed %llu\n",
                100 * o.confidence, o.resamples, static_cast<unsigned long long>(o.seed));
  out += line;
  out += ComparisonTable(s);
  return out;
}

}  // namespace symx
