// Statistics for results across many models (rliable's methods, Agarwal et
// al. 2021, plus paired tests); formulas and sources in docs/statistics.md.
// No dependencies; everything is deterministic given the seed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace symx::stats {

double Mean(const std::vector<double>& x);
double Median(std::vector<double> x);
// Interquartile mean = scipy.stats.trim_mean(x, 0.25) as rliable uses it:
// sort, k = floor(n / 4), mean of sorted[k .. n-k-1] (no fractional weights).
double Iqm(std::vector<double> x);
// numpy.percentile's linear rule on any order of x; q in [0, 100].
double Percentile(std::vector<double> x, double q);

// P(X > Y) = U / (n_x n_y), ties counting one half (rliable, one task).
double ProbabilityOfImprovement(const std::vector<double>& x, const std::vector<double>& y);

struct Interval {
  double lo = 0, hi = 0;
};

struct BootstrapOptions {
  int resamples = 2000;
  uint64_t seed = 0;
  double confidence = 0.95;  // percentile interval at (1-c)/2 and (1+c)/2
};

// A stable stream for one named estimate: the same (seed, name) gives the
// same draws whatever else a run computes.
uint64_t StreamSeed(uint64_t seed, const std::string& name);

// Percentile bootstrap intervals of mean, median and IQM of x, all from the
// same resamples (x resampled with replacement, n of n).
struct Estimates {
  double mean = 0, median = 0, iqm = 0;
  Interval mean_ci, median_ci, iqm_ci;
};
Estimates EstimateWithIntervals(const std::vector<double>& x, const BootstrapOptions& options,
                                uint64_t stream);

// P(X > Y) with the interval from resampling X and Y independently.
struct Improvement {
  double p = 0.5;
  Interval ci;
};
Improvement ProbabilityOfImprovementWithInterval(const std::vector<double>& x, const std::vector<double>& y,
                                                 const BootstrapOptions& options, uint64_t stream);

// Independent samples: mean(x) - mean(y) with the percentile interval from
// resampling x and y independently (each n of n).
struct MeanDifference {
  double mean = 0;
  Interval ci;
};
MeanDifference MeanDifferenceWithInterval(const std::vector<double>& x, const std::vector<double>& y,
                                          const BootstrapOptions& options, uint64_t stream);

// Mann-Whitney U test of x against y, two-sided, as scipy.stats.mannwhitneyu
// (method "auto", use_continuity=True): exact when there are no ties and
// min(n_x, n_y) <= 8, else the normal approximation with the tie correction.
struct MannWhitneyResult {
  double u = 0;       // U of x: pairs with x > y, ties counting one half
  double p = 1;       // NaN when a sample is empty
  bool exact = false;
};
MannWhitneyResult MannWhitney(const std::vector<double>& x, const std::vector<double>& y);

// Score distribution F(t) = share of x > t (strict) at each threshold, with
// pointwise percentile bands from resampling x.
struct Profile {
  std::vector<double> thresholds, fraction, lo, hi;
};
Profile PerformanceProfile(const std::vector<double>& x, const std::vector<double>& thresholds,
                           const BootstrapOptions& options, uint64_t stream);

// Wilcoxon signed-rank test, two-sided, as scipy >= 1.15 computes it.
enum class ZeroMethod { kWilcox, kPratt, kZsplit };
enum class WilcoxonMethod { kAuto, kExact, kAsymptotic, kFlips };
struct WilcoxonResult {
  double statistic = 0;  // min(R+, R-)
  double r_plus = 0;
  double p = 1;          // NaN when every difference is zero
  int n = 0;             // differences used (zeros dropped under wilcox)
  WilcoxonMethod method = WilcoxonMethod::kAuto;  // the one used
};
WilcoxonResult Wilcoxon(const std::vector<double>& d, ZeroMethod zero_method = ZeroMethod::kWilcox,
                        bool correction = false, WilcoxonMethod method = WilcoxonMethod::kAuto);
const char* WilcoxonMethodName(WilcoxonMethod method);

// Exact two-sided sign test (scipy binomtest, p = 1/2) on the nonzero d.
struct SignResult {
  int positive = 0, negative = 0;
  double p = 1;
};
SignResult SignTest(const std::vector<double>& d);

// Holm's step-down adjustment, results in input order. NaN p-values are
// left out of the family and stay NaN.
std::vector<double> Holm(const std::vector<double>& p);

// Differences with float noise rounded away (12 significant digits), as
// scipy advises before ranking.
std::vector<double> Differences(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace symx::stats
