// Eigen 3.4's own vectorised tanh (Eigen::internal::ptanh on AVX's Packet8f,
// with FMA), the reference native_kernels::FastTanh must equal bit for bit.
// This file alone is compiled with -mavx2 -mfma (tests/CMakeLists.txt), and
// no other file of its test binary includes Eigen, so no Eigen function built
// for AVX2 can stand in for another's; call it only on a CPU with AVX2 and FMA.
#include "eigen_tanh_avx2.h"

#include <Eigen/Core>

namespace symx::testing {

void EigenTanhAvx2(const float* in, float* out, int64_t n) {
  static_assert(EIGEN_WORLD_VERSION == 3 && EIGEN_MAJOR_VERSION == 4, "the tanh of Eigen 3.4");
  using Eigen::internal::Packet8f;
  for (int64_t i = 0; i + 8 <= n; i += 8) {
    Eigen::internal::pstoreu(out + i, Eigen::internal::ptanh(Eigen::internal::ploadu<Packet8f>(in + i)));
  }
}

}  // namespace symx::testing
