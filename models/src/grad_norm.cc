#include "grad_norm.h"

#include <immintrin.h>
#include <ATen/ATen.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "symx/common/cpu_isa.h"

// Built with -ffp-contract=off: each square is rounded before it is added, as
// ATen's mul then sum round it.

namespace symx {
namespace {

// ATen's utils::CeilLog2
int64_t CeilLog2(int64_t x) { return x <= 2 ? 1 : 64 - __builtin_clzll(static_cast<uint64_t>(x) - 1); }

__attribute__((target("avx2"))) inline __m256 Square(const float* p) {
  const __m256 v = _mm256_loadu_ps(p);
  return _mm256_mul_ps(v, v);
}

// multi_row_sum's step: the first level's four accumulators, each its vector of the row's next 32 floats
__attribute__((target("avx2"))) inline void AddRow(__m256 (&first)[4], const float* base) {
  for (int k = 0; k < 4; ++k) first[k] = _mm256_add_ps(first[k], Square(base + k * 8));
}

// sum_j x[j]^2 over one row of n floats, in ATen 1.13's order for a float
// row_sum of 8-lane vectors (vec_size = n / 8 of them) with ilp 4, then the
// scalar tail, then the lanes
__attribute__((target("avx2"))) float RowSumOfSquares(const float* x, int64_t n) {
  constexpr int64_t kLanes = 8, kIlp = 4, kLevels = 4;
  const int64_t vec_size = n / kLanes;
  const int64_t size = vec_size / kIlp;  // multi_row_sum's rows: kIlp vectors each
  const int64_t level_power = std::max(int64_t{4}, CeilLog2(size) / kLevels);
  const int64_t level_step = int64_t{1} << level_power, level_mask = level_step - 1;
  __m256 acc[kLevels][kIlp];
  for (auto& level : acc) {
    for (__m256& a : level) a = _mm256_setzero_ps();
  }
  int64_t i = 0;
  while (i + level_step <= size) {
    for (int64_t j = 0; j < level_step; ++j, ++i) AddRow(acc[0], x + i * kIlp * kLanes);
    for (int64_t j = 1; j < kLevels; ++j) {
      for (int64_t k = 0; k < kIlp; ++k) {
        acc[j][k] = _mm256_add_ps(acc[j][k], acc[j - 1][k]);
        acc[j - 1][k] = _mm256_setzero_ps();
      }
      if ((i & (level_mask << (j * level_power))) != 0) break;
    }
  }
  for (; i < size; ++i) AddRow(acc[0], x + i * kIlp * kLanes);
  for (int64_t j = 1; j < kLevels; ++j) {
    for (int64_t k = 0; k < kIlp; ++k) acc[0][k] = _mm256_add_ps(acc[0][k], acc[j][k]);
  }
  // row_sum: the vectors after the last whole group of kIlp, then the partial sums in order
  for (int64_t v = size * kIlp; v < vec_size; ++v) acc[0][0] = _mm256_add_ps(acc[0][0], Square(x + v * kLanes));
  for (int64_t k = 1; k < kIlp; ++k) acc[0][0] = _mm256_add_ps(acc[0][0], acc[0][k]);
  // vectorized_inner_sum: the scalar tail first, then the eight lanes
  float total = 0.0f;
  for (int64_t k = vec_size * kLanes; k < n; ++k) {
    const float square = x[k] * x[k];
    total += square;
  }
  alignas(32) float lanes[kLanes];
  _mm256_store_ps(lanes, acc[0][0]);
  for (float lane : lanes) total += lane;
  return total;
}

}  // namespace

void GradNorms(const float* g, int64_t M, int64_t P, float* norm) {
  for (int64_t m = 0; m < M; ++m) norm[m] = std::sqrt(RowSumOfSquares(g + m * P, P));
}

bool GradNormsAgreeWithLibTorch() {
  static const bool agrees = [] {
    if (!cpu_isa::Avx2()) return false;
    // every branch: rows shorter than a vector (ATen then sums scalars: not ours, so P >= 8 only
    // where the caller uses it), leftover vectors and scalars, and more than one cascade step
    for (const int64_t P : {8, 9, 31, 33, 100, 257, 1000, 4133, 10999}) {
      const int64_t M = 3;
      const at::Tensor g = at::arange(M * P, at::kFloat).mul_(0.7311f).sin_().mul_(at::arange(M * P, at::kFloat).mul_(1e-3f))
                               .view({M, P});
      const at::Tensor expected = g.mul(g).sum(1, true).sqrt_().contiguous();
      std::vector<float> ours(M);
      GradNorms(g.data_ptr<float>(), M, P, ours.data());
      if (!at::equal(at::from_blob(ours.data(), {M, 1}, at::kFloat), expected)) return false;
    }
    return true;
  }();
  return agrees;
}

}  // namespace symx
