// The statistics part of a run's summary (docs/statistics.md): computed once
// after the last episode, written into summary.json and the console table.
#pragma once

#include <string>
#include <vector>

#include "symx/runtime/results.h"

namespace symx {

// Fills every group's estimates and profile, and the comparisons with the baseline.
void AddStatistics(RunSummary* summary);

// One metric of x against y, paired by index (x[i] and y[i] are the same model):
// d = x - y with bootstrap intervals, Wilcoxon, sign test, P(x > y). `stream`
// names the estimate (StreamSeed). The Holm fields are left to AdjustHolm.
void CompareMetric(const std::vector<double>& x, const std::vector<double>& y,
                   const stats::BootstrapOptions& options, const std::string& stream, MetricComparison* m);
// One metric of two independent samples of per-model scores (symx compare of
// folders with no common model file): mean(x) - mean(y) with an interval
// resampling x and y independently, Mann-Whitney U, P(x > y) with its
// interval. The Holm field is left to the caller.
struct UnpairedMetricComparison {
  stats::MeanDifference difference;
  stats::MannWhitneyResult mann_whitney;
  double mann_whitney_p_holm = 0;
  stats::Improvement improvement;
};
void CompareUnpairedMetric(const std::vector<double>& x, const std::vector<double>& y,
                           const stats::BootstrapOptions& options, const std::string& stream,
                           UnpairedMetricComparison* m);
// {"difference": {"mean", "mean_ci"}, "mann_whitney": ..., "probability_of_improvement": ...}
std::string UnpairedMetricComparisonJson(const UnpairedMetricComparison& m);
// Holm's adjustment over the comparisons that share a model_set, per metric and test.
void AdjustHolm(std::vector<Comparison>* comparisons);
// {"difference": ..., "wilcoxon": ..., "sign_test": ..., "probability_of_improvement": ...}
std::string MetricComparisonJson(const MetricComparison& m);
// "0.041", "5.0e-14", "-" for NaN
std::string PValue(double p);

// summary.json: the group's fields (each line "      \"key\": value,\n")
std::string GroupStatisticsJson(const GroupSummary& g);
// summary.json: the top-level "statistics" and "comparisons" fields, each line ending ",\n"
std::string RunStatisticsJson(const RunSummary& s);

// "IQM [lo, hi]" in a fixed width, for the console table
std::string IntervalCell(double value, const stats::Interval& ci);
// the console block of comparisons against the baseline ("" if there are none)
std::string ComparisonTable(const RunSummary& s);

}  // namespace symx
