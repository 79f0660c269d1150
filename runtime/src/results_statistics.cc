#include "results_statistics.h"

#include <cmath>
#include <cstdio>
#include <map>

#include "symx/common/text_util.h"

namespace symx {
namespace {

std::string Json(const stats::Interval& ci) { return "[" + JsonNumber(ci.lo) + ", " + JsonNumber(ci.hi) + "]"; }

std::string JsonList(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + JsonNumber(v[i]);
  return out + "]";
}

std::string EstimatesJson(const stats::Estimates& e) {
  return "{\"mean\": " + JsonNumber(e.mean) + ", \"mean_ci\": " + Json(e.mean_ci) + ", \"median\": " +
         JsonNumber(e.median) + ", \"median_ci\": " + Json(e.median_ci) + ", \"iqm\": " + JsonNumber(e.iqm) +
         ", \"iqm_ci\": " + Json(e.iqm_ci) + "}";
}

std::string Signed(double v, const stats::Interval& ci) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%+.2f [%+.2f, %+.2f]", v, ci.lo, ci.hi);
  return buf;
}

}  // namespace

std::string PValue(double p) {
  if (std::isnan(p)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), p >= 0.001 ? "%.3f" : "%.1e", p);
  return buf;
}

std::string MetricComparisonJson(const MetricComparison& m) {
  return "{\"difference\": " + EstimatesJson(m.difference) +
         ", \"wilcoxon\": {\"statistic\": " + JsonNumber(m.wilcoxon.statistic) + ", \"r_plus\": " +
         JsonNumber(m.wilcoxon.r_plus) + ", \"nonzero\": " + std::to_string(m.wilcoxon.n) + ", \"method\": " +
         JsonString(stats::WilcoxonMethodName(m.wilcoxon.method)) + ", \"p\": " + JsonNumber(m.wilcoxon.p) +
         ", \"p_holm\": " + JsonNumber(m.wilcoxon_p_holm) + "}" +
         ", \"sign_test\": {\"positive\": " + std::to_string(m.sign.positive) + ", \"negative\": " +
         std::to_string(m.sign.negative) + ", \"p\": " + JsonNumber(m.sign.p) + ", \"p_holm\": " +
         JsonNumber(m.sign_p_holm) + "}" + ", \"probability_of_improvement\": " + JsonNumber(m.improvement.p) +
         ", \"probability_of_improvement_ci\": " + Json(m.improvement.ci) + "}";
}

void CompareMetric(const std::vector<double>& x, const std::vector<double>& y,
                   const stats::BootstrapOptions& options, const std::string& stream, MetricComparison* m) {
  const std::vector<double> d = stats::Differences(x, y);
  m->difference = stats::EstimateWithIntervals(d, options, stats::StreamSeed(options.seed, stream + "/difference"));
  m->wilcoxon = stats::Wilcoxon(d);
  m->sign = stats::SignTest(d);
  m->improvement = stats::ProbabilityOfImprovementWithInterval(
      x, y, options, stats::StreamSeed(options.seed, stream + "/improvement"));
}

void CompareUnpairedMetric(const std::vector<double>& x, const std::vector<double>& y,
                           const stats::BootstrapOptions& options, const std::string& stream,
                           UnpairedMetricComparison* m) {
  m->difference =
      stats::MeanDifferenceWithInterval(x, y, options, stats::StreamSeed(options.seed, stream + "/difference"));
  m->mann_whitney = stats::MannWhitney(x, y);
  m->improvement = stats::ProbabilityOfImprovementWithInterval(
      x, y, options, stats::StreamSeed(options.seed, stream + "/improvement"));
}

std::string UnpairedMetricComparisonJson(const UnpairedMetricComparison& m) {
  return "{\"difference\": {\"mean\": " + JsonNumber(m.difference.mean) + ", \"mean_ci\": " +
         Json(m.difference.ci) + "}, \"mann_whitney\": {\"u\": " + JsonNumber(m.mann_whitney.u) +
         ", \"method\": " + JsonString(m.mann_whitney.exact ? "exact" : "asymptotic") + ", \"p\": " +
         JsonNumber(m.mann_whitney.p) + ", \"p_holm\": " + JsonNumber(m.mann_whitney_p_holm) +
         "}, \"probability_of_improvement\": " + JsonNumber(m.improvement.p) +
         ", \"probability_of_improvement_ci\": " + Json(m.improvement.ci) + "}";
}

// Holm over the comparisons of the same model set, for each metric and test separately
void AdjustHolm(std::vector<Comparison>* comparisons) {
  std::map<std::string, std::vector<Comparison*>> families;
  for (Comparison& c : *comparisons) families[c.model_set].push_back(&c);
  for (auto& [set, family] : families) {
    for (MetricComparison Comparison::*metric : {&Comparison::success, &Comparison::reward}) {
      std::vector<double> w, sign;
      for (const Comparison* c : family) {
        w.push_back((c->*metric).wilcoxon.p);
        sign.push_back((c->*metric).sign.p);
      }
      const std::vector<double> w_holm = stats::Holm(w), sign_holm = stats::Holm(sign);
      for (std::size_t i = 0; i < family.size(); ++i) {
        (family[i]->*metric).wilcoxon_p_holm = w_holm[i];
        (family[i]->*metric).sign_p_holm = sign_holm[i];
      }
    }
  }
}

void AddStatistics(RunSummary* s) {
  const stats::BootstrapOptions& options = s->statistics;
  std::vector<double> thresholds;
  for (int t = 0; t <= 100; ++t) thresholds.push_back(t);
  std::map<std::pair<std::string, std::string>, const GroupSummary*> by_name;
  for (GroupSummary& g : s->groups) {
    const std::string stream = g.model_set + "/" + g.policy;
    g.success_stats = stats::EstimateWithIntervals(g.model_success, options,
                                                   stats::StreamSeed(options.seed, stream + "/success"));
    g.return_stats = stats::EstimateWithIntervals(g.model_return, options,
                                                  stats::StreamSeed(options.seed, stream + "/return"));
    g.success_profile = stats::PerformanceProfile(g.model_success, thresholds, options,
                                                  stats::StreamSeed(options.seed, stream + "/profile"));
    by_name[{g.model_set, g.policy}] = &g;
  }
  s->comparisons.clear();
  if (s->baseline.empty()) return;
  for (const GroupSummary& g : s->groups) {
    auto base = by_name.find({g.model_set, s->baseline});
    if (g.policy == s->baseline || base == by_name.end()) continue;
    // pair by model file; models the baseline did not run are left out
    std::map<std::string, std::size_t> base_index;
    for (std::size_t m = 0; m < base->second->model_files.size(); ++m) base_index[base->second->model_files[m]] = m;
    std::vector<double> xs, ys, xr, yr;
    for (std::size_t m = 0; m < g.model_files.size(); ++m) {
      auto it = base_index.find(g.model_files[m]);
      if (it == base_index.end()) continue;
      xs.push_back(g.model_success[m]);
      ys.push_back(base->second->model_success[it->second]);
      xr.push_back(g.model_return[m]);
      yr.push_back(base->second->model_return[it->second]);
    }
    Comparison c{g.model_set, g.policy, s->baseline, static_cast<int>(xs.size()), {}, {}};
    const std::string stream = g.model_set + "/" + g.policy + "/vs/" + s->baseline;
    CompareMetric(xs, ys, options, stream + "/success", &c.success);
    CompareMetric(xr, yr, options, stream + "/return", &c.reward);
    s->comparisons.push_back(std::move(c));
  }
  AdjustHolm(&s->comparisons);
}

std::string GroupStatisticsJson(const GroupSummary& g) {
  const stats::Profile& p = g.success_profile;
  return "      \"success_percent_statistics\": " + EstimatesJson(g.success_stats) + ",\n" +
         "      \"return_statistics\": " + EstimatesJson(g.return_stats) + ",\n" +
         "      \"success_profile\": {\"threshold_percent\": " + JsonList(p.thresholds) +
         ", \"fraction_above\": " + JsonList(p.fraction) + ", \"ci_low\": " + JsonList(p.lo) +
         ", \"ci_high\": " + JsonList(p.hi) + "},\n";
}

std::string RunStatisticsJson(const RunSummary& s) {
  const stats::BootstrapOptions& o = s.statistics;
  std::string out = "  \"statistics\": {\"resamples\": " + std::to_string(o.resamples) + ", \"seed\": " +
                    std::to_string(o.seed) + ", \"confidence\": " + JsonNumber(o.confidence) +
                    ", \"interval\": \"percentile bootstrap over models (rliable), stratified by model set\"" +
                    ", \"iqm\": \"scipy.stats.trim_mean(x, 0.25)\"" +
                    ", \"wilcoxon\": \"two-sided, zero_method wilcox, no continuity correction, method auto "
                    "(scipy >= 1.15)\", \"holm\": \"over the policies compared with the baseline in a model "
                    "set\"},\n";
  out += "  \"comparisons\": [";
  for (std::size_t i = 0; i < s.comparisons.size(); ++i) {
    const Comparison& c = s.comparisons[i];
    out += std::string(i ? "," : "") + "\n    {\"model_set\": " + JsonString(c.model_set) + ", \"policy\": " +
           JsonString(c.policy) + ", \"baseline\": " + JsonString(c.baseline) + ", \"paired_models\": " +
           std::to_string(c.paired_models) + ",\n     \"success_percent\": " + MetricComparisonJson(c.success) +
           ",\n     \"return\": " + MetricComparisonJson(c.reward) + "}";
  }
  return out + (s.comparisons.empty() ? "],\n" : "\n  ],\n");
}

std::string IntervalCell(double value, const stats::Interval& ci) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%6.2f [%6.2f, %6.2f]", value, ci.lo, ci.hi);
  return buf;
}

std::string ComparisonTable(const RunSummary& s) {
  if (s.comparisons.empty()) return "";
  const stats::BootstrapOptions& o = s.statistics;
  char line[512];
  std::snprintf(line, sizeof(line),
                "\nagainst %s, paired by model: mean difference with %g %% percentile bootstrap CI (%d resamples, "
                "seed %llu);\nWilcoxon signed-rank and sign test, two-sided, zeros dropped, p (Holm over the "
                "policies of a model set); P(better) = P(policy > %s)\n",
                s.baseline.c_str(), 100 * o.confidence, o.resamples, static_cast<unsigned long long>(o.seed),
                s.baseline.c_str());
  std::string out = line;
  std::snprintf(line, sizeof(line), "%-16s %-28s %-8s %4s  %-28s  %-18s  %-18s  %s\n", "models", "policy", "metric",
                "n", "mean difference [CI]", "Wilcoxon p (Holm)", "sign p (Holm)", "P(better) [CI]");
  out += line;
  for (const Comparison& c : s.comparisons) {
    for (const auto& [name, m] : {std::pair<const char*, const MetricComparison*>{"success", &c.success},
                                  {"return", &c.reward}}) {
      char poi[64];
      std::snprintf(poi, sizeof(poi), "%.2f [%.2f, %.2f]", m->improvement.p, m->improvement.ci.lo,
                    m->improvement.ci.hi);
      const std::string w = PValue(m->wilcoxon.p) + " (" + PValue(m->wilcoxon_p_holm) + ")";
      const std::string sg = PValue(m->sign.p) + " (" + PValue(m->sign_p_holm) + ")";
      std::snprintf(line, sizeof(line), "%-16s %-28s %-8s %4d  %-28s  %-18s  %-18s  %s\n", c.model_set.c_str(),
                    c.policy.c_str(), name, c.paired_models,
                    Signed(m->difference.mean, m->difference.mean_ci).c_str(), w.c_str(), sg.c_str(), poi);
      out += line;
    }
  }
  return out;
}

}  // namespace symx
