// Eigen 3.4's vectorised float tanh in its AVX2+FMA build (eigen_tanh_avx2.cc).
#pragma once

#include <cstdint>

namespace symx::testing {

// out[i] = Eigen's ptanh(in[i]) for the whole vectors of 8 in [0, n). Only on
// a CPU with AVX2 and FMA.
void EigenTanhAvx2(const float* in, float* out, int64_t n);

}  // namespace symx::testing
