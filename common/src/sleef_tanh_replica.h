// Sleef's 1-ulp float tanh (3.5.1, Debian 12's libsleef3; the one ATen's tanh_
// calls), faster and with the same bits: native_kernels::Tanh's AVX-512 form.
// common/src only; docs/performance.md, "Sleef's bits, 1.3x faster".
#pragma once

#include <immintrin.h>

#include <cstdint>

namespace symx::native_kernels::detail {

using Tanh16 = __m512 (*)(__m512);

// How far from a float rounding midpoint (in 2^-29 of a float ulp: the bits a
// double's mantissa has beyond a float's) the double value must lie to be
// rounded here, and the |x| below which Sleef's own double-float cancellation
// decides; lanes outside either are Sleef's (see the .cc). Smaller values are
// for the test that shows why they are needed.
struct ReplicaLimits {
  int64_t band = int64_t{1} << 17;
  float tiny = 0.0009765625f;  // 2^-10
};

// x[0..n) = Sleef's tanh(x) in place: each 16 floats through Sleef's
// algorithm with its double-float arithmetic in double, the vector handed to
// `sleef` (Sleef_tanhf16_u10avx512f) where a lane's rounding is not certain.
// A short tail is zero-padded, as ATen's vml map does. AVX-512F only.
void SleefTanhReplica512(Tanh16 sleef, float* x, int64_t n, ReplicaLimits limits = {});

// Whether the replica gives `sleef`'s bits on 2^16 floats spread over every
// exponent and sign, and the edges of its ranges: false for another Sleef than
// the one it replays (then native_kernels::Tanh calls `sleef` itself).
bool SleefTanhReplicaAgrees(Tanh16 sleef);

}  // namespace symx::native_kernels::detail
