// native_kernels::FastTanh (numerics: fast): Eigen 3.4's tanh, bit for bit,
// in the form this CPU runs (ctest runs the binary again as
// fast_tanh_test.avx2 for the AVX2 form on an AVX-512 CPU), and how far it is
// from tanh. Inputs: every 61st float bit pattern (70 million, all exponents
// and signs) and the edges (zeros, infinities, NaN, the clamp, 4e-4).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "eigen_tanh_avx2.h"
#include "float_bits.h"
#include "symx/common/native_kernels.h"

namespace symx {
namespace {

namespace nk = native_kernels;

constexpr int64_t kChunk = 1 << 20;  // floats per pass
constexpr uint64_t kStride = 61;     // bit patterns apart

using testing::Bits;
using testing::FromBits;

// the sampled floats, one chunk after the other; false after the last
bool NextChunk(uint64_t* next, std::vector<float>* x) {
  x->clear();
  for (; *next < (uint64_t{1} << 32) && static_cast<int64_t>(x->size()) < kChunk; *next += kStride) {
    x->push_back(FromBits(static_cast<uint32_t>(*next)));
  }
  return !x->empty();
}

std::vector<float> Edges() {
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> e = {0.0f, -0.0f, inf, -inf, std::numeric_limits<float>::quiet_NaN(),
                          std::numeric_limits<float>::denorm_min(), -std::numeric_limits<float>::denorm_min(),
                          std::numeric_limits<float>::min(), std::numeric_limits<float>::max(),
                          -std::numeric_limits<float>::max(), 7.99881172180175781f, -7.99881172180175781f,
                          0.0004f, -0.0004f, std::nextafter(0.0004f, 0.0f), std::nextafter(0.0004f, 1.0f),
                          1.0f, -1.0f, 20.0f, -20.0f};
  while (e.size() % 16 != 0) e.push_back(0.5f);
  return e;
}

bool Skip() {
  if (nk::Missing().empty() && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return false;
  return true;
}

TEST(FastTanh, IsEigensOwnTanhBitForBit) {
  if (Skip()) GTEST_SKIP() << "no native kernels here: " << nk::Missing();
  uint64_t next = 0;
  std::vector<float> x, ours, eigen;
  int64_t compared = 0;
  auto compare = [&](const std::vector<float>& in) {
    ours = in;
    nk::FastTanh(ours.data(), static_cast<int64_t>(ours.size()));
    eigen.assign(in.size(), 0.0f);
    const int64_t whole = static_cast<int64_t>(in.size()) / 8 * 8;
    testing::EigenTanhAvx2(in.data(), eigen.data(), whole);
    for (int64_t i = 0; i < whole; ++i) {
      // NaN in, NaN out (Eigen's payload may differ); else the same bits
      if (std::isnan(in[i])) {
        ASSERT_TRUE(std::isnan(ours[i])) << "tanh(NaN)";
        continue;
      }
      ASSERT_EQ(Bits(ours[i]), Bits(eigen[i])) << "tanh(" << in[i] << ") = " << ours[i] << ", Eigen's " << eigen[i];
    }
    compared += whole;
  };
  compare(Edges());
  while (NextChunk(&next, &x)) compare(x);
  EXPECT_GT(compared, int64_t{70000000});
}

// at most 5 ulp (Eigen's rational function; measured over all 2^32 floats:
// 4.90 ulp, at 5.126) and 3e-7 relative from tanh in double; odd; within [-1, 1]
TEST(FastTanh, IsWithinFiveUlpOfTanh) {
  if (Skip()) GTEST_SKIP() << "no native kernels here: " << nk::Missing();
  uint64_t next = 0;
  std::vector<float> x, y;
  double worst_ulp = 0, worst_relative = 0;
  while (NextChunk(&next, &x)) {
    y = x;
    nk::FastTanh(y.data(), static_cast<int64_t>(y.size()));
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (std::isnan(x[i])) {
        ASSERT_TRUE(std::isnan(y[i]));
        continue;
      }
      const double t = std::tanh(static_cast<double>(x[i]));
      const float tf = static_cast<float>(t);
      const double ulp = tf == 0.0f ? std::numeric_limits<float>::denorm_min()
                                    : std::nextafter(std::fabs(tf), 2.0f) - std::fabs(tf);
      worst_ulp = std::max(worst_ulp, std::fabs(y[i] - t) / ulp);
      if (t != 0) worst_relative = std::max(worst_relative, std::fabs(y[i] - t) / std::fabs(t));
      ASSERT_LE(std::fabs(y[i]), 1.0f) << x[i];
    }
    std::vector<float> neg(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) neg[i] = -x[i];
    nk::FastTanh(neg.data(), static_cast<int64_t>(neg.size()));
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!std::isnan(x[i])) {
        ASSERT_EQ(neg[i], -y[i]) << "tanh(-x) = -tanh(x) at " << x[i];
      }
    }
  }
  EXPECT_LE(worst_ulp, 5.0);
  EXPECT_LE(worst_relative, 3e-7);
  EXPECT_GT(worst_ulp, 1.0);  // and it is not Sleef's 1-ulp tanh
}

// a short array (a tail that is no whole vector) gives each element what a long one does
TEST(FastTanh, EveryLengthGivesTheSameElements) {
  if (Skip()) GTEST_SKIP() << "no native kernels here: " << nk::Missing();
  std::vector<float> all(64);
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = -3.0f + 0.097f * static_cast<float>(i);
  std::vector<float> whole = all;
  nk::FastTanh(whole.data(), static_cast<int64_t>(whole.size()));
  for (int64_t n = 0; n <= 40; ++n) {
    std::vector<float> part(all.begin() + 3, all.begin() + 3 + n);
    nk::FastTanh(part.data(), n);
    for (int64_t i = 0; i < n; ++i) ASSERT_EQ(Bits(part[i]), Bits(whole[3 + i])) << "n " << n << ", i " << i;
  }
}

}  // namespace
}  // namespace symx
