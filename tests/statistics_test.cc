// The statistics against values computed independently: the check values of
// docs/statistics.md (numpy, scipy, statsmodels, rliable) and, inside the
// tests, exact enumeration (every bootstrap resample of a small sample, every
// sign assignment, every binomial outcome).
#include "symx/runtime/statistics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace symx::stats {
namespace {

TEST(Aggregates, CheckValues) {
  // rliable's own test: X has 4 runs of 2 tasks flattened; IQM, mean, median 1.5
  EXPECT_DOUBLE_EQ(Iqm({1, 2, 2, 2, 1, 1, 2, 1}), 1.5);
  EXPECT_DOUBLE_EQ(Mean({1, 2, 2, 2, 1, 1, 2, 1}), 1.5);
  EXPECT_DOUBLE_EQ(Iqm({1, 1, 2, 2, 3, 3}), 2.0);
  // trim_mean(0.25): k = floor(10/4) = 2, mean of the middle 6, no fractional weights
  EXPECT_NEAR(Iqm({0, 0, 0, 1, 1, 1, 2, 5, 9, 20}), 10.0 / 6, 1e-12);
  EXPECT_DOUBLE_EQ(Mean({0, 0, 0, 1, 1, 1, 2, 5, 9, 20}), 3.9);
  EXPECT_DOUBLE_EQ(Iqm({5, 1, 3}), 3.0) << "n < 4 trims nothing";
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 2.5);
  EXPECT_NEAR(Percentile({1, 2, 3, 4, 5}, 2.5), 1.1, 1e-12);
  EXPECT_NEAR(Percentile({5, 4, 3, 2, 1}, 97.5), 4.9, 1e-12);
  EXPECT_NEAR(ProbabilityOfImprovement({.5, .7, .7, .9}, {.5, .6, .7}), 8.5 / 12, 1e-12);
  EXPECT_NEAR(ProbabilityOfImprovement({1, 2, 1, 2}, {1, 2, 3}), 1.0 / 3, 1e-12);  // rliable's, per task
  EXPECT_DOUBLE_EQ(ProbabilityOfImprovement({3, 3}, {3, 3, 3}), 0.5) << "identical: one half";
}

// All 3^3 = 27 resamples of a 3-element sample are equally likely; the
// bootstrap distribution of the mean is known exactly, so its percentiles
// must come out within Monte-Carlo error of the enumerated ones.
TEST(Bootstrap, AgreesWithEveryResampleOfASmallSample) {
  const std::vector<double> x = {0.0, 3.0, 10.0};
  std::vector<double> means, iqms;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      for (int c = 0; c < 3; ++c) means.push_back((x[a] + x[b] + x[c]) / 3);
    }
  }
  // the exact distribution function of the mean: P(mean* <= v)
  std::sort(means.begin(), means.end());
  BootstrapOptions options;
  options.resamples = 20000;
  const Estimates e = EstimateWithIntervals(x, options, StreamSeed(0, "test"));
  EXPECT_DOUBLE_EQ(e.mean, 13.0 / 3);
  auto cdf = [&](double v) {
    return static_cast<double>(std::upper_bound(means.begin(), means.end(), v + 1e-12) - means.begin()) / 27;
  };
  // the lower bound sits where the exact CDF crosses 2.5 %, the upper where it crosses 97.5 %
  EXPECT_LE(cdf(e.mean_ci.lo - 1e-9), 0.025 + 0.01);
  EXPECT_GE(cdf(e.mean_ci.lo + 1e-9), 0.025 - 0.01);
  EXPECT_LE(cdf(e.mean_ci.hi - 1e-9), 0.975 + 0.01);
  EXPECT_GE(cdf(e.mean_ci.hi + 1e-9), 0.975 - 0.01);
  // the smallest mean (0) has probability 1/27 > 2.5 %: the lower bound is exactly 0
  EXPECT_DOUBLE_EQ(e.mean_ci.lo, 0.0);
  EXPECT_DOUBLE_EQ(e.mean_ci.hi, 10.0) << "P(all three draws are 10) = 1/27 > 2.5 %";
}

TEST(Bootstrap, TwoRunsGiveTheWholeRangeAndTheSeedIsRecorded) {
  BootstrapOptions options;  // 2000 resamples, as the docs' check value
  const Estimates e = EstimateWithIntervals({0, 1}, options, StreamSeed(options.seed, "a"));
  EXPECT_DOUBLE_EQ(e.mean_ci.lo, 0.0);  // P(mean* = 0) = 1/4
  EXPECT_DOUBLE_EQ(e.mean_ci.hi, 1.0);
  // same seed and name: the same interval; another seed: other draws
  const std::vector<double> x = {1, 5, 2, 8, 3, 9, 4, 4, 7, 0};
  const Estimates a = EstimateWithIntervals(x, options, StreamSeed(0, "s/p"));
  const Estimates b = EstimateWithIntervals(x, options, StreamSeed(0, "s/p"));
  const Estimates c = EstimateWithIntervals(x, options, StreamSeed(1, "s/p"));
  EXPECT_EQ(a.iqm_ci.lo, b.iqm_ci.lo);
  EXPECT_EQ(a.iqm_ci.hi, b.iqm_ci.hi);
  EXPECT_TRUE(a.mean_ci.lo != c.mean_ci.lo || a.mean_ci.hi != c.mean_ci.hi || a.iqm_ci.lo != c.iqm_ci.lo);
  EXPECT_LE(a.iqm_ci.lo, a.iqm);
  EXPECT_GE(a.iqm_ci.hi, a.iqm);
}

// The share of a resample above a threshold is K / n with K ~ Binomial(n, share):
// with 4 of 10 above, P(K <= 0) = 0.6 %, P(K <= 1) = 4.6 %, P(K <= 6) = 94.5 %,
// P(K <= 7) = 98.8 %, so the 95 % band is [1/10, 7/10] (binomial enumeration below).
TEST(Bootstrap, ProfileBandsFollowTheBinomial) {
  const std::vector<double> x = {10, 20, 30, 40, 45, 55, 60, 70, 80, 20};
  double cdf[11], c = 0;
  for (int k = 0; k <= 10; ++k) {
    c += std::tgamma(11.0) / std::tgamma(k + 1.0) / std::tgamma(11.0 - k) * std::pow(0.4, k) * std::pow(0.6, 10 - k);
    cdf[k] = c;
  }
  int lo = 0, hi = 0;
  while (cdf[lo] < 0.025) ++lo;
  while (cdf[hi] < 0.975) ++hi;
  ASSERT_EQ(lo, 1);
  ASSERT_EQ(hi, 7);
  BootstrapOptions options;
  options.resamples = 20000;
  const Profile p = PerformanceProfile(x, {50, 100}, options, 11);
  EXPECT_DOUBLE_EQ(p.fraction[0], 0.4);
  EXPECT_DOUBLE_EQ(p.lo[0], lo / 10.0);
  EXPECT_DOUBLE_EQ(p.hi[0], hi / 10.0);
  EXPECT_DOUBLE_EQ(p.hi[1], 0.0) << "nothing is above 100";
}

TEST(Bootstrap, ProfileAndImprovementIntervals) {
  const std::vector<double> runs = {0.2, 0.9, 1.0, 1.3};
  const Profile p = PerformanceProfile(runs, {0.5, 1.0}, BootstrapOptions{}, 7);
  EXPECT_DOUBLE_EQ(p.fraction[0], 0.75);
  EXPECT_DOUBLE_EQ(p.fraction[1], 0.25) << "strictly above the threshold";
  EXPECT_LE(p.lo[0], 0.75);
  EXPECT_GE(p.hi[0], 0.75);
  EXPECT_DOUBLE_EQ(p.hi[0], 1.0);
  // x always above y: P = 1 in every resample
  const Improvement i = ProbabilityOfImprovementWithInterval({5, 6, 7}, {1, 2}, BootstrapOptions{}, 3);
  EXPECT_DOUBLE_EQ(i.p, 1.0);
  EXPECT_DOUBLE_EQ(i.ci.lo, 1.0);
  EXPECT_DOUBLE_EQ(i.ci.hi, 1.0);
}

// R+ of d under each zero method, by definition (independent of the code under test)
double RPlus(const std::vector<double>& d, ZeroMethod zm) {
  std::vector<double> keep;
  for (double v : d) {
    if (v != 0 || zm != ZeroMethod::kWilcox) keep.push_back(v);
  }
  double r = 0;
  for (double v : keep) {
    // mid-rank of |v| = (#smaller) + (#equal + 1) / 2
    double smaller = 0, equal = 0;
    for (double w : keep) {
      smaller += std::fabs(w) < std::fabs(v);
      equal += std::fabs(w) == std::fabs(v);
    }
    const double rank = smaller + (equal + 1) / 2;
    if (v > 0) r += rank;
    if (v == 0 && zm == ZeroMethod::kZsplit) r += rank / 2;
  }
  return r;
}

// the two-sided p of the permutation distribution over all 2^n sign flips
double FlipP(const std::vector<double>& d, ZeroMethod zm) {
  const double observed = RPlus(d, zm);
  const int n = static_cast<int>(d.size());
  double le = 0, ge = 0;
  for (int mask = 0; mask < (1 << n); ++mask) {
    std::vector<double> f = d;
    for (int i = 0; i < n; ++i) {
      if (mask >> i & 1) f[i] = -f[i];
    }
    const double t = RPlus(f, zm);
    le += t <= observed + 1e-9;
    ge += t >= observed - 1e-9;
  }
  return std::min(1.0, 2 * std::min(le, ge) / (1 << n));
}

TEST(Wilcoxon, ExactWithoutTiesMatchesEverySignFlip) {
  const std::vector<double> d = {6, 8, 14, 16, 23, 24, 28, 29, 41, -48, 49, 56, 60, -67, 75};
  const WilcoxonResult w = Wilcoxon(d);
  EXPECT_EQ(w.method, WilcoxonMethod::kExact);
  EXPECT_DOUBLE_EQ(w.statistic, 24);
  EXPECT_DOUBLE_EQ(w.r_plus, 96);
  EXPECT_NEAR(w.p, 0.041259765625, 1e-15);
  EXPECT_NEAR(w.p, FlipP(d, ZeroMethod::kWilcox), 1e-12);  // 2^15 sign flips
  EXPECT_NEAR(Wilcoxon(d, ZeroMethod::kWilcox, false, WilcoxonMethod::kAsymptotic).p, 0.04088813291186, 1e-12);
  EXPECT_NEAR(Wilcoxon(d, ZeroMethod::kWilcox, true, WilcoxonMethod::kAsymptotic).p, 0.04377232376304, 1e-12);
  // the exact pmf against all sign flips on other small samples
  for (const std::vector<double>& s : {std::vector<double>{1, -2, 3}, {-1, -2, -3, -4, 5},
                                       {0.5, 1.5, -2.5, 3.5, 4.5, -5.5, 6.5, 7.5, 8.5, -9.5, 10.5}}) {
    EXPECT_NEAR(Wilcoxon(s).p, FlipP(s, ZeroMethod::kWilcox), 1e-12);
  }
}

TEST(Wilcoxon, TiesAndZerosUnderEachZeroMethod) {
  const std::vector<double> d = {0, 0, 1, -1, 2, 2, 2, -3, 4, 5};
  struct Case {
    ZeroMethod zm;
    double t, asym, cc, flips;
  };
  for (const Case& c : {Case{ZeroMethod::kWilcox, 7.5, 0.139036938555, 0.158852937891, 0.15625},
                        Case{ZeroMethod::kPratt, 11.5, 0.135545449694, 0.149551339119, 0.140625},
                        Case{ZeroMethod::kZsplit, 13, 0.137870192803, 0.151970858344, 0.140625}}) {
    const WilcoxonResult w = Wilcoxon(d, c.zm);
    EXPECT_EQ(w.method, WilcoxonMethod::kFlips);
    EXPECT_DOUBLE_EQ(w.statistic, c.t);
    EXPECT_NEAR(w.p, c.flips, 1e-12);
    EXPECT_NEAR(w.p, FlipP(d, c.zm), 1e-12);
    EXPECT_NEAR(Wilcoxon(d, c.zm, false, WilcoxonMethod::kAsymptotic).p, c.asym, 1e-11);
    EXPECT_NEAR(Wilcoxon(d, c.zm, true, WilcoxonMethod::kAsymptotic).p, c.cc, 1e-11);
  }
}

TEST(Wilcoxon, LargeSamplesAreAsymptoticAndAllZerosHaveNoP) {
  std::vector<double> d;
  for (int i = 0; i < 60; ++i) d.push_back(i % 3 == 0 ? -10 : 10 * (i % 5));  // ties and zeros
  EXPECT_EQ(Wilcoxon(d).method, WilcoxonMethod::kAsymptotic);
  EXPECT_TRUE(std::isnan(Wilcoxon({0, 0, 0}).p));
  EXPECT_TRUE(std::isnan(Wilcoxon({0, 0, 0}, ZeroMethod::kPratt).p));
}

TEST(SignTest, MatchesTheBinomialByEnumeration) {
  EXPECT_NEAR(SignTest({1, 1, 1, 1, 1, 1, 1, 1, -1, -1, 0, 0, 0}).p, 0.109375, 1e-12);
  // two-sided p for every k of n = 12 against the enumerated binomial
  for (int k = 0; k <= 12; ++k) {
    std::vector<double> d(12, -1.0);
    for (int i = 0; i < k; ++i) d[i] = 1;
    double lower = 0, upper = 0;
    for (int mask = 0; mask < (1 << 12); ++mask) {
      const int ones = __builtin_popcount(mask);
      lower += ones <= k;
      upper += ones >= k;
    }
    EXPECT_NEAR(SignTest(d).p, std::min(1.0, 2 * std::min(lower, upper) / 4096), 1e-12) << k;
  }
  EXPECT_DOUBLE_EQ(SignTest({0, 0}).p, 1.0);
}

// Every way of drawing x's m values out of the pooled m + n is equally likely
// under H0: enumerate the C(m+n, m) subsets for U's exact distribution.
std::vector<double> EveryU(const std::vector<double>& pooled, std::size_t m) {
  std::vector<double> us;
  const std::size_t n = pooled.size();
  for (unsigned mask = 0; mask < (1u << n); ++mask) {
    if (static_cast<std::size_t>(__builtin_popcount(mask)) != m) continue;
    double u = 0;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < n; ++j) {
        if ((mask >> i & 1) && !(mask >> j & 1)) u += pooled[i] > pooled[j] ? 1 : pooled[i] == pooled[j] ? 0.5 : 0;
      }
    }
    us.push_back(u);
  }
  return us;
}

TEST(MannWhitney, ScipyCheckValues) {
  // scipy.stats.mannwhitneyu's documented example: U = 17, exact p = 1/9
  const MannWhitneyResult r = MannWhitney({19, 22, 16, 29, 24}, {20, 11, 17, 12});
  EXPECT_EQ(r.u, 17.0);
  EXPECT_TRUE(r.exact);
  EXPECT_NEAR(r.p, 1.0 / 9, 1e-12);
  EXPECT_EQ(MannWhitney({20, 11, 17, 12}, {19, 22, 16, 29, 24}).u, 3.0);  // n_x n_y - U
  EXPECT_NEAR(MannWhitney({20, 11, 17, 12}, {19, 22, 16, 29, 24}).p, 1.0 / 9, 1e-12);
  EXPECT_TRUE(std::isnan(MannWhitney({}, {1, 2}).p));
  EXPECT_EQ(MannWhitney({3, 3}, {3, 3, 3}).p, 1.0) << "every value tied";
}

TEST(MannWhitney, ExactAgreesWithEnumeration) {
  // n = 4 against 5, no ties: p = 2 P(U >= max(U, 20 - U)) over the 126 subsets
  const std::vector<double> x = {1.5, 4, 7, 9}, y = {2, 3, 5, 6, 8};
  std::vector<double> pooled = x;
  pooled.insert(pooled.end(), y.begin(), y.end());
  const std::vector<double> every = EveryU(pooled, x.size());
  ASSERT_EQ(every.size(), 126u);
  const MannWhitneyResult r = MannWhitney(x, y);
  EXPECT_EQ(r.u, 11.0);  // y values below: 0 for 1.5, 2 for 4, 4 for 7, 5 for 9
  const double big = std::max(r.u, 20 - r.u);
  const double upper = std::count_if(every.begin(), every.end(), [&](double u) { return u >= big; });
  EXPECT_TRUE(r.exact);
  EXPECT_NEAR(r.p, std::min(1.0, 2 * upper / 126), 1e-12);
  // the most extreme arrangement: p = 2 / C(9, 4)
  EXPECT_NEAR(MannWhitney({10, 11, 12, 13}, {1, 2, 3, 4, 5}).p, 2.0 / 126, 1e-12);
  EXPECT_EQ(MannWhitney({10, 11, 12, 13}, {1, 2, 3, 4, 5}).u, 20.0);
}

TEST(MannWhitney, TieCorrectedNormalApproximationHasTheEnumeratedVariance) {
  // ties (as success % of models have): the normal approximation, whose mean
  // and variance must be those of U over every subset of the pooled values
  const std::vector<double> x = {100, 100, 50, 50, 0, 100}, y = {0, 0, 50, 100, 0, 50, 0};
  std::vector<double> pooled = x;
  pooled.insert(pooled.end(), y.begin(), y.end());
  const std::vector<double> every = EveryU(pooled, x.size());
  double mean = 0, var = 0;
  for (double u : every) mean += u / every.size();
  for (double u : every) var += (u - mean) * (u - mean) / every.size();
  const MannWhitneyResult r = MannWhitney(x, y);
  EXPECT_FALSE(r.exact);
  EXPECT_EQ(r.u, ProbabilityOfImprovement(x, y) * 42);
  const double z = (std::max(r.u, 42 - r.u) - mean - 0.5) / std::sqrt(var);
  EXPECT_NEAR(r.p, std::erfc(z / std::sqrt(2.0)), 1e-12);
  // both samples over 8, no ties: asymptotic as well
  EXPECT_FALSE(MannWhitney({1, 2, 3, 4, 5, 6, 7, 8, 9}, {10, 11, 12, 13, 14, 15, 16, 17, 18}).exact);
}

TEST(MeanDifference, IntervalFromIndependentResamples) {
  const BootstrapOptions o{2000, 7, 0.95};
  const std::vector<double> x = {10, 20, 30, 40}, y = {0, 5, 10};
  const MeanDifference d = MeanDifferenceWithInterval(x, y, o, 1);
  EXPECT_DOUBLE_EQ(d.mean, 25 - 5);
  EXPECT_LT(d.ci.lo, d.mean);
  EXPECT_GT(d.ci.hi, d.mean);
  // the resampled difference lies within [min x - max y, max x - min y]
  EXPECT_GE(d.ci.lo, 10 - 10);
  EXPECT_LE(d.ci.hi, 40 - 0);
  const MeanDifference again = MeanDifferenceWithInterval(x, y, o, 1);
  EXPECT_EQ(again.ci.lo, d.ci.lo);
  EXPECT_EQ(again.ci.hi, d.ci.hi);
  const MeanDifference constant = MeanDifferenceWithInterval({3, 3, 3}, {1, 1}, o, 2);
  EXPECT_EQ(constant.ci.lo, 2.0);
  EXPECT_EQ(constant.ci.hi, 2.0);
  EXPECT_TRUE(std::isnan(MeanDifferenceWithInterval({}, {1}, o, 1).ci.lo));
}

TEST(Holm, CheckValuesAndNaNLeftOut) {
  const std::vector<double> a = Holm({0.01, 0.04, 0.03, 0.005});
  const std::vector<double> want_a = {0.03, 0.06, 0.06, 0.02};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(a[i], want_a[i], 1e-12);
  const std::vector<double> b = Holm({0.02, 0.02, 0.5, 0.001});
  const std::vector<double> want_b = {0.06, 0.06, 0.5, 0.004};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(b[i], want_b[i], 1e-12);
  const std::vector<double> c = Holm({0.01, std::nan(""), 0.04});
  EXPECT_NEAR(c[0], 0.02, 1e-12);
  EXPECT_TRUE(std::isnan(c[1]));
  EXPECT_NEAR(c[2], 0.04, 1e-12);
}

TEST(Differences, FloatNoiseIsRoundedAway) {
  // 100 * 7 / 10 - 100 * 3 / 10 is not 40 in floating point; the rank ties depend on it
  const std::vector<double> d = Differences({100.0 * 7 / 10, 0.1 + 0.2, 5}, {100.0 * 3 / 10, 0.3, 5});
  EXPECT_EQ(d[0], 40.0);
  EXPECT_EQ(d[1], 0.0);
  EXPECT_EQ(d[2], 0.0);
  EXPECT_EQ(Differences({1.0 / 3}, {0})[0], 0.333333333333);
}

}  // namespace
}  // namespace symx::stats
