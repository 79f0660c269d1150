// Each model's gradient norm, sqrt(sum_j g[m][j]^2), with the bits of
// grads.mul(grads).sum(1, true).sqrt_() in LibTorch 1.13 on one thread, but
// without the squared M x P temporary that expression writes and reads back
// (~6% of a training step, perf; docs/performance.md). ATen's float sum over a
// contiguous row (SumKernel.cpp: vectorized_inner_sum -> row_sum ->
// multi_row_sum) adds 8-float vectors into four interleaved accumulators in a
// cascade of four levels, then the leftover vectors, the accumulators, the
// scalar tail and the eight lanes in a fixed order; this replays that order
// with each square computed where it is loaded. A probe against this
// process's LibTorch decides, once, whether it is used (a2c_update.cc).
#pragma once

#include <cstdint>

namespace symx {

// norm[m] for the M contiguous rows of P >= 8 floats at g (ATen sums a row of
// fewer than 8 in scalars, in another order). AVX2 only.
void GradNorms(const float* g, int64_t M, int64_t P, float* norm);

// Whether GradNorms gives LibTorch's bits in this process (sizes that reach
// every branch of the cascade), once; false without AVX2 or where LibTorch runs
// more than one thread (its reduction then splits), checked by the caller.
bool GradNormsAgreeWithLibTorch();

}  // namespace symx
