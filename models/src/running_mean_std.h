// SB3's RunningMeanStd (VecNormalize's statistics): float64, the count starts
// at 1e-4, merged batch by batch with the parallel-variance formula.
#pragma once

#include <vector>

namespace symx {

// Running mean and variance of `dim` numbers.
struct RunningMeanStd {
  std::vector<double> mean, var;
  double count = 1e-4;
  explicit RunningMeanStd(int dim = 1) : mean(dim, 0.0), var(dim, 1.0) {}

  // rows x dim values, row-major, with row stride `stride` (in elements)
  template <typename T>
  void Update(const T* data, int rows, int stride) {
    const int dim = static_cast<int>(mean.size());
    const double n = rows;
    for (int k = 0; k < dim; ++k) {
      double s = 0.0;
      for (int r = 0; r < rows; ++r) s += data[r * stride + k];
      const double batch_mean = s / n;
      double v = 0.0;
      for (int r = 0; r < rows; ++r) {
        const double d = data[r * stride + k] - batch_mean;
        v += d * d;
      }
      const double batch_var = v / n;
      const double delta = batch_mean - mean[k];
      const double tot = count + n;
      mean[k] += delta * n / tot;
      const double m2 = var[k] * count + batch_var * n + delta * delta * count * n / tot;
      var[k] = m2 / tot;
    }
    count += n;
  }
};

}  // namespace symx
