#include "symx/runtime/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

namespace symx::stats {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Uniform index in [0, n): mt19937_64's output is fixed by the standard; the
// reduction is ours (std::uniform_int_distribution differs between libraries),
// so a seed gives the same intervals on every platform.
class Draw {
 public:
  explicit Draw(uint64_t seed) : rng_(seed) {}
  // Lemire's multiply-shift with rejection: unbiased, without a division per draw
  std::size_t Index(std::size_t n) {
    const uint64_t range = n;
    unsigned __int128 m = static_cast<unsigned __int128>(rng_()) * range;
    uint64_t low = static_cast<uint64_t>(m);
    if (low < range) {
      const uint64_t threshold = (0 - range) % range;
      while (low < threshold) {
        m = static_cast<unsigned __int128>(rng_()) * range;
        low = static_cast<uint64_t>(m);
      }
    }
    return static_cast<std::size_t>(m >> 64);
  }
  // a resample of `sorted`, itself sorted: count the draws of each index,
  // then lay them out in order (O(n) instead of a sort per resample)
  void SortedResample(const std::vector<double>& sorted, std::vector<double>* out) {
    counts_.assign(sorted.size(), 0);
    for (std::size_t i = 0; i < sorted.size(); ++i) ++counts_[Index(sorted.size())];
    out->resize(sorted.size());
    double* o = out->data();
    for (std::size_t i = 0; i < sorted.size(); ++i) {
      for (std::size_t c = counts_[i]; c > 0; --c) *o++ = sorted[i];
    }
  }

 private:
  std::mt19937_64 rng_;
  std::vector<std::size_t> counts_;
};

uint64_t SplitMix(uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double SortedPercentile(const std::vector<double>& v, double q) {
  if (v.empty()) return kNaN;
  const double h = (v.size() - 1) * q / 100.0;
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - lo) * (v[hi] - v[lo]);
}

double SortedMedian(const std::vector<double>& v) { return SortedPercentile(v, 50); }

double SortedIqm(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  const std::size_t k = v.size() / 4;
  double sum = 0;
  for (std::size_t i = k; i < v.size() - k; ++i) sum += v[i];
  return sum / static_cast<double>(v.size() - 2 * k);
}

// numpy's linear percentile without a full sort: two selections
double SelectPercentile(std::vector<double>* v, double q) {
  const double h = (v->size() - 1) * q / 100.0;
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  std::nth_element(v->begin(), v->begin() + lo, v->end());
  const double at = (*v)[lo];
  const double next = lo + 1 < v->size() ? *std::min_element(v->begin() + lo + 1, v->end()) : at;
  return at + (h - lo) * (next - at);
}

Interval PercentileInterval(std::vector<double> values, double confidence) {
  if (values.empty()) return {kNaN, kNaN};
  const double tail = 50.0 * (1.0 - confidence);
  const double lo = SelectPercentile(&values, tail);
  return {lo, SelectPercentile(&values, 100.0 - tail)};
}

// U / (n_x n_y) for sorted x and y, in one merge walk
double SortedImprovement(const std::vector<double>& xs, const std::vector<double>& ys) {
  if (xs.empty() || ys.empty()) return kNaN;
  double u = 0;
  std::size_t below = 0, at_most = 0;  // ys[0..below) < v, ys[0..at_most) <= v
  for (double v : xs) {
    while (below < ys.size() && ys[below] < v) ++below;
    at_most = std::max(at_most, below);
    while (at_most < ys.size() && ys[at_most] <= v) ++at_most;
    u += static_cast<double>(below) + 0.5 * static_cast<double>(at_most - below);
  }
  return u / (static_cast<double>(xs.size()) * static_cast<double>(ys.size()));
}

// mid-ranks (1-based) of v, and the sizes of its tie groups
std::vector<double> MidRanks(const std::vector<double>& v, std::vector<int>* ties, std::vector<bool>* tie_is_zero) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> ranks(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double mid = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) ranks[order[k]] = mid;
    ties->push_back(static_cast<int>(j - i + 1));
    tie_is_zero->push_back(v[order[i]] == 0);
    i = j + 1;
  }
  return ranks;
}

double NormalTwoSided(double z) { return std::erfc(std::fabs(z) / std::sqrt(2.0)); }

}  // namespace

double Mean(const std::vector<double>& x) {
  if (x.empty()) return kNaN;
  double sum = 0;
  for (double v : x) sum += v;
  return sum / static_cast<double>(x.size());
}

double Median(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  return SortedMedian(x);
}

double Iqm(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  return SortedIqm(x);
}

double Percentile(std::vector<double> x, double q) {
  std::sort(x.begin(), x.end());
  return SortedPercentile(x, q);
}

double ProbabilityOfImprovement(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> xs = x, ys = y;
  std::sort(xs.begin(), xs.end());
  std::sort(ys.begin(), ys.end());
  return SortedImprovement(xs, ys);
}

uint64_t StreamSeed(uint64_t seed, const std::string& name) {
  uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a
  for (unsigned char c : name) h = (h ^ c) * 0x100000001b3ULL;
  return SplitMix(seed ^ SplitMix(h));
}

Estimates EstimateWithIntervals(const std::vector<double>& x, const BootstrapOptions& options, uint64_t stream) {
  Estimates e;
  std::vector<double> sorted = x;
  std::sort(sorted.begin(), sorted.end());
  e.mean = Mean(x);
  e.median = SortedMedian(sorted);
  e.iqm = SortedIqm(sorted);
  if (x.empty() || options.resamples < 1) {
    e.mean_ci = e.median_ci = e.iqm_ci = {kNaN, kNaN};
    return e;
  }
  Draw draw(stream);
  std::vector<double> means, medians, iqms, sample;
  for (int b = 0; b < options.resamples; ++b) {
    draw.SortedResample(sorted, &sample);
    means.push_back(Mean(sample));
    medians.push_back(SortedMedian(sample));
    iqms.push_back(SortedIqm(sample));
  }
  e.mean_ci = PercentileInterval(std::move(means), options.confidence);
  e.median_ci = PercentileInterval(std::move(medians), options.confidence);
  e.iqm_ci = PercentileInterval(std::move(iqms), options.confidence);
  return e;
}

Improvement ProbabilityOfImprovementWithInterval(const std::vector<double>& x, const std::vector<double>& y,
                                                 const BootstrapOptions& options, uint64_t stream) {
  Improvement r;
  r.p = ProbabilityOfImprovement(x, y);
  if (x.empty() || y.empty() || options.resamples < 1) {
    r.ci = {kNaN, kNaN};
    return r;
  }
  Draw draw(stream);
  std::vector<double> values, xs, ys, x_sorted = x, y_sorted = y;
  std::sort(x_sorted.begin(), x_sorted.end());
  std::sort(y_sorted.begin(), y_sorted.end());
  for (int b = 0; b < options.resamples; ++b) {
    draw.SortedResample(x_sorted, &xs);
    draw.SortedResample(y_sorted, &ys);
    values.push_back(SortedImprovement(xs, ys));
  }
  r.ci = PercentileInterval(std::move(values), options.confidence);
  return r;
}

MeanDifference MeanDifferenceWithInterval(const std::vector<double>& x, const std::vector<double>& y,
                                          const BootstrapOptions& options, uint64_t stream) {
  MeanDifference r;
  r.mean = Mean(x) - Mean(y);
  if (x.empty() || y.empty() || options.resamples < 1) {
    r.ci = {kNaN, kNaN};
    return r;
  }
  Draw draw(stream);
  std::vector<double> values, xs, ys, x_sorted = x, y_sorted = y;
  std::sort(x_sorted.begin(), x_sorted.end());
  std::sort(y_sorted.begin(), y_sorted.end());
  for (int b = 0; b < options.resamples; ++b) {
    draw.SortedResample(x_sorted, &xs);
    draw.SortedResample(y_sorted, &ys);
    values.push_back(Mean(xs) - Mean(ys));
  }
  r.ci = PercentileInterval(std::move(values), options.confidence);
  return r;
}

MannWhitneyResult MannWhitney(const std::vector<double>& x, const std::vector<double>& y) {
  MannWhitneyResult r;
  if (x.empty() || y.empty()) {
    r.p = kNaN;
    return r;
  }
  std::vector<double> xs = x, ys = y;
  std::sort(xs.begin(), xs.end());
  std::sort(ys.begin(), ys.end());
  const double nx = static_cast<double>(x.size()), ny = static_cast<double>(y.size());
  r.u = SortedImprovement(xs, ys) * nx * ny;
  // exact U is a sum of halves: round away the float noise of the division above
  r.u = std::round(2 * r.u) / 2;
  std::vector<double> all = x;
  all.insert(all.end(), y.begin(), y.end());
  std::vector<int> ties;
  std::vector<bool> unused;
  MidRanks(all, &ties, &unused);
  const bool has_ties = std::any_of(ties.begin(), ties.end(), [](int t) { return t > 1; });
  const double u_big = std::max(r.u, nx * ny - r.u);  // scipy tests the larger U
  if (!has_ties && std::min(x.size(), y.size()) <= 8) {
    // counts of U over all C(m+n, m) arrangements: the coefficients of the
    // Gaussian binomial prod_{i=1..m} (1 - q^(n+i)) / (1 - q^i)
    const std::size_t m = std::min(x.size(), y.size()), n = std::max(x.size(), y.size());
    std::vector<double> c(m * n + 1, 0.0);
    c[0] = 1;
    for (std::size_t i = 1; i <= m; ++i) {
      for (std::size_t k = c.size() - 1; k >= n + i; --k) c[k] -= c[k - n - i];
      for (std::size_t k = i; k < c.size(); ++k) c[k] += c[k - i];
    }
    double total = 0, upper = 0;
    for (std::size_t k = 0; k < c.size(); ++k) {
      total += c[k];
      if (static_cast<double>(k) >= u_big) upper += c[k];
    }
    r.exact = true;
    r.p = std::min(1.0, 2 * upper / total);
    return r;
  }
  const double n = nx + ny;
  double tie_term = 0;
  for (int t : ties) tie_term += static_cast<double>(t) * t * t - t;
  const double var = nx * ny / 12 * ((n + 1) - tie_term / (n * (n - 1)));
  if (!(var > 0)) return r;  // every value tied: p = 1
  const double z = (u_big - nx * ny / 2 - 0.5) / std::sqrt(var);
  r.p = std::min(1.0, std::erfc(z / std::sqrt(2.0)));
  return r;
}

Profile PerformanceProfile(const std::vector<double>& x, const std::vector<double>& thresholds,
                           const BootstrapOptions& options, uint64_t stream) {
  Profile p;
  p.thresholds = thresholds;
  auto fractions = [&](const std::vector<double>& sorted, std::vector<double>* out) {
    out->clear();
    std::size_t at_most = 0;  // walks up with ascending thresholds
    for (std::size_t t = 0; t < thresholds.size(); ++t) {
      if (t > 0 && thresholds[t] < thresholds[t - 1]) at_most = 0;
      while (at_most < sorted.size() && sorted[at_most] <= thresholds[t]) ++at_most;
      out->push_back(sorted.empty() ? kNaN
                                    : static_cast<double>(sorted.size() - at_most) / static_cast<double>(sorted.size()));
    }
  };
  std::vector<double> sorted = x;
  std::sort(sorted.begin(), sorted.end());
  fractions(sorted, &p.fraction);
  if (x.empty() || options.resamples < 1) {
    p.lo.assign(thresholds.size(), kNaN);
    p.hi.assign(thresholds.size(), kNaN);
    return p;
  }
  // each resample's fraction is k / n: keep a histogram of k per threshold and
  // read the percentiles off it (no sort of the resamples)
  const std::size_t n = x.size();
  std::vector<std::vector<int>> histogram(thresholds.size(), std::vector<int>(n + 1, 0));
  Draw draw(stream);
  std::vector<double> sample;
  for (int b = 0; b < options.resamples; ++b) {
    draw.SortedResample(sorted, &sample);
    std::size_t at_most = 0;
    for (std::size_t t = 0; t < thresholds.size(); ++t) {
      if (t > 0 && thresholds[t] < thresholds[t - 1]) at_most = 0;
      while (at_most < n && sample[at_most] <= thresholds[t]) ++at_most;
      ++histogram[t][n - at_most];
    }
  }
  // the value of rank r (0-based) among the sorted resamples
  auto ranked = [&](const std::vector<int>& h, std::size_t r) {
    std::size_t seen = 0;
    for (std::size_t k = 0; k <= n; ++k) {
      seen += static_cast<std::size_t>(h[k]);
      if (seen > r) return static_cast<double>(k) / static_cast<double>(n);
    }
    return 1.0;
  };
  auto percentile = [&](const std::vector<int>& h, double q) {
    const double pos = (options.resamples - 1) * q / 100.0;
    const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
    const double a = ranked(h, lo), b = ranked(h, std::min<std::size_t>(lo + 1, options.resamples - 1));
    return a + (pos - lo) * (b - a);
  };
  const double tail = 50.0 * (1.0 - options.confidence);
  for (const auto& h : histogram) {
    p.lo.push_back(percentile(h, tail));
    p.hi.push_back(percentile(h, 100.0 - tail));
  }
  return p;
}

const char* WilcoxonMethodName(WilcoxonMethod method) {
  switch (method) {
    case WilcoxonMethod::kExact: return "exact";
    case WilcoxonMethod::kAsymptotic: return "asymptotic";
    case WilcoxonMethod::kFlips: return "sign flips";
    case WilcoxonMethod::kAuto: break;
  }
  return "auto";
}

WilcoxonResult Wilcoxon(const std::vector<double>& d_in, ZeroMethod zero_method, bool correction,
                        WilcoxonMethod method) {
  WilcoxonResult r;
  std::vector<double> d;
  for (double v : d_in) {
    if (v != 0 || zero_method != ZeroMethod::kWilcox) d.push_back(v);
  }
  const std::size_t zeros = d_in.size() - std::count_if(d_in.begin(), d_in.end(), [](double v) { return v != 0; });
  r.n = static_cast<int>(d.size());
  if (zeros == d_in.size() && zero_method != ZeroMethod::kZsplit) {
    r.p = kNaN;
    return r;
  }
  std::vector<double> abs_d;
  for (double v : d) abs_d.push_back(std::fabs(v));
  std::vector<int> ties;
  std::vector<bool> tie_is_zero;
  const std::vector<double> ranks = MidRanks(abs_d, &ties, &tie_is_zero);
  // R+ of the differences with signs `positive` (zeros never positive)
  double zero_half = 0, total = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d[i] == 0 && zero_method == ZeroMethod::kZsplit) zero_half += 0.5 * ranks[i];
    if (d[i] != 0 || zero_method == ZeroMethod::kZsplit) total += ranks[i];
  }
  double r_plus = zero_half;
  for (std::size_t i = 0; i < d.size(); ++i) r_plus += d[i] > 0 ? ranks[i] : 0;
  r.r_plus = r_plus;
  r.statistic = std::min(r_plus, total - r_plus);

  bool has_ties = false;
  for (int t : ties) has_ties = has_ties || t > 1;
  if (method == WilcoxonMethod::kAuto) {
    if (d_in.size() > 50) {
      method = WilcoxonMethod::kAsymptotic;
    } else if (!has_ties && zeros == 0) {
      method = WilcoxonMethod::kExact;
    } else {
      method = d_in.size() <= 13 ? WilcoxonMethod::kFlips : WilcoxonMethod::kAsymptotic;
    }
  }
  r.method = method;
  const std::size_t n = d.size();
  if (method == WilcoxonMethod::kExact) {
    // pmf of R+ under H0: c_k = (c_{k-1} + c_{k-1} shifted by k) / 2
    std::vector<double> c(n * (n + 1) / 2 + 1, 0.0);
    c[0] = 1;
    for (std::size_t k = 1; k <= n; ++k) {
      for (std::size_t s = k * (k + 1) / 2; s >= k; --s) c[s] = 0.5 * (c[s] + c[s - k]);
      for (std::size_t s = 0; s < k && s < c.size(); ++s) c[s] *= 0.5;
    }
    const double lo = std::floor(r_plus), hi = std::ceil(r_plus);
    double upper = 0, lower = 0;
    for (std::size_t s = 0; s < c.size(); ++s) {
      if (static_cast<double>(s) >= lo) upper += c[s];
      if (static_cast<double>(s) <= hi) lower += c[s];
    }
    r.p = std::min(1.0, 2 * std::min(upper, lower));
  } else if (method == WilcoxonMethod::kFlips) {
    // every sign assignment of the original differences (zeros too, as scipy)
    const std::size_t flips = std::size_t{1} << d_in.size();
    const double tol = 100 * std::numeric_limits<double>::epsilon() * std::fabs(r_plus);
    std::vector<double> nonzero_ranks;
    for (std::size_t i = 0; i < n; ++i) {
      if (d[i] != 0) nonzero_ranks.push_back(ranks[i]);
    }
    const std::size_t nz = nonzero_ranks.size();
    double le = 0, ge = 0;
    for (std::size_t mask = 0; mask < flips; ++mask) {
      double t = zero_half;
      for (std::size_t i = 0; i < nz; ++i) t += (mask >> i) & 1 ? nonzero_ranks[i] : 0;
      le += t <= r_plus + tol;
      ge += t >= r_plus - tol;
    }
    r.p = std::min(1.0, 2 * std::min(le, ge) / static_cast<double>(flips));
  } else {
    const double nn = static_cast<double>(n);
    double mean = nn * (nn + 1) / 4, bracket = nn * (nn + 1) * (2 * nn + 1);
    if (zero_method == ZeroMethod::kPratt) {
      const double z0 = static_cast<double>(zeros);
      mean -= z0 * (z0 + 1) / 4;
      bracket -= z0 * (z0 + 1) * (2 * z0 + 1);
    }
    for (std::size_t g = 0; g < ties.size(); ++g) {
      if (zero_method == ZeroMethod::kPratt && tie_is_zero[g]) continue;
      const double t = ties[g];
      bracket -= (t * t * t - t) / 2;
    }
    const double sigma = std::sqrt(bracket / 24);
    double z = sigma > 0 ? (r_plus - mean) / sigma : 0;
    if (correction && sigma > 0) z -= (z > 0 ? 1 : z < 0 ? -1 : 0) * 0.5 / sigma;
    r.p = NormalTwoSided(z);
  }
  return r;
}

SignResult SignTest(const std::vector<double>& d) {
  SignResult r;
  for (double v : d) {
    r.positive += v > 0;
    r.negative += v < 0;
  }
  const int n = r.positive + r.negative;
  if (n == 0) return r;  // p = 1: nothing to test
  // P(B <= k) for B ~ Bin(n, 1/2), k the smaller count (the tails are symmetric)
  const int k = std::min(r.positive, r.negative);
  double tail = 0;
  for (int i = 0; i <= k; ++i) {
    tail += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) - n * std::log(2.0));
  }
  r.p = std::min(1.0, 2 * tail);
  return r;
}

std::vector<double> Holm(const std::vector<double>& p) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!std::isnan(p[i])) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  std::vector<double> adjusted(p.size(), kNaN);
  const double m = static_cast<double>(order.size());
  double running = 0;
  for (std::size_t j = 0; j < order.size(); ++j) {
    running = std::max(running, (m - static_cast<double>(j)) * p[order[j]]);
    adjusted[order[j]] = std::min(1.0, running);
  }
  return adjusted;
}

std::vector<double> Differences(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> d;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    double v = x[i] - y[i];
    const double scale = std::max(std::fabs(x[i]), std::fabs(y[i]));
    if (std::fabs(v) <= 1e-12 * scale) {
      v = 0;
    } else if (std::isfinite(v)) {
      // divide by an exact power of ten, so that 39.999999999999996 becomes 40 exactly
      const double digits = 11 - std::floor(std::log10(std::fabs(v)));
      v = digits >= 0 ? std::round(v * std::pow(10.0, digits)) / std::pow(10.0, digits)
                      : std::round(v / std::pow(10.0, -digits)) * std::pow(10.0, -digits);
    }
    d.push_back(v);
  }
  return d;
}

}  // namespace symx::stats
