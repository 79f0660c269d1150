// native_kernels::Tanh's AVX-512 form, Sleef's algorithm replayed with its
// float pairs in double (common/src/sleef_tanh_replica.h), against Sleef's
// own functions called here: its AVX-512 build and the AVX2 build LibTorch
// 1.13 calls, bit for bit on every one of the 2^32 floats (every 7th under
// the sanitizers); the limits it needs, seen to matter; and its probe.
// ctest runs the binary again as sleef_tanh_replica_test.avx2: Sleef's AVX2
// form, and no replica.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <immintrin.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "sleef_tanh_replica.h"
#include "symx/common/cpu_isa.h"
#include "float_bits.h"
#include "symx/common/native_kernels.h"

namespace symx {
namespace {

namespace nk = native_kernels;
using Tanh8 = __m256 (*)(__m256);

#if defined(__SANITIZE_ADDRESS__)
constexpr uint64_t kStride = 7;
#else
constexpr uint64_t kStride = 1;
#endif

using testing::Bits;
using testing::FromBits;

void* Sleef(const char* name) {
  void* library = ::dlopen("libsleef.so.3", RTLD_NOW);
  return library == nullptr ? nullptr : ::dlsym(library, name);
}

__attribute__((target("avx512f"))) void Sleef16(nk::detail::Tanh16 f, const float* x, float* y, int64_t n) {
  for (int64_t i = 0; i + 16 <= n; i += 16) _mm512_storeu_ps(y + i, f(_mm512_loadu_ps(x + i)));
}
__attribute__((target("avx2,fma"))) void Sleef8(Tanh8 f, const float* x, float* y, int64_t n) {
  for (int64_t i = 0; i + 8 <= n; i += 8) _mm256_storeu_ps(y + i, f(_mm256_loadu_ps(x + i)));
}

bool ReplicaHere() { return nk::Missing().empty() && cpu_isa::Avx512(); }

struct Mismatch {
  int64_t count = 0;
  uint32_t first = 0;
  std::string with;
};

// the bit patterns [begin, end) every kStride, through nk::Tanh and both Sleefs
Mismatch CompareRange(uint64_t begin, uint64_t end, nk::detail::Tanh16 sleef16, Tanh8 sleef8) {
  constexpr int64_t kChunk = 1 << 16;
  std::vector<float> x(kChunk), ours(kChunk), theirs16(kChunk), theirs8(kChunk);
  Mismatch m;
  for (uint64_t next = begin; next < end;) {
    int64_t n = 0;
    for (; n < kChunk && next < end; ++n, next += kStride) x[n] = FromBits(static_cast<uint32_t>(next));
    for (int64_t i = n; i < (n + 15) / 16 * 16; ++i) x[i] = 0.0f;
    const int64_t whole = (n + 15) / 16 * 16;
    std::memcpy(ours.data(), x.data(), whole * sizeof(float));
    nk::Tanh(ours.data(), whole);
    Sleef16(sleef16, x.data(), theirs16.data(), whole);
    Sleef8(sleef8, x.data(), theirs8.data(), whole);
    for (int64_t i = 0; i < n; ++i) {
      for (const auto& [theirs, name] : {std::pair{&theirs16, "Sleef_tanhf16_u10avx512f"},
                                         std::pair{&theirs8, "Sleef_tanhf8_u10avx2"}}) {
        if (Bits(ours[i]) != Bits((*theirs)[i]) && m.count++ == 0) {
          m.first = Bits(x[i]);
          m.with = name;
        }
      }
    }
  }
  return m;
}

TEST(SleefTanhReplica, GivesSleefsBitsOnEveryFloat) {
  if (!ReplicaHere()) GTEST_SKIP() << "no AVX-512 native kernels here: " << nk::Missing();
  ASSERT_EQ(nk::TanhForm(), "sleef-avx512-replica") << "the probe refused the replica for this Sleef";
  const auto sleef16 = reinterpret_cast<nk::detail::Tanh16>(Sleef("Sleef_tanhf16_u10avx512f"));
  const auto sleef8 = reinterpret_cast<Tanh8>(Sleef("Sleef_tanhf8_u10avx2"));
  ASSERT_NE(sleef16, nullptr);
  ASSERT_NE(sleef8, nullptr);
  constexpr uint64_t kAll = uint64_t{1} << 32, kHalf = kAll / 2;  // kStride divides neither: both halves start at 0 mod it
  Mismatch low, high;
  std::thread other([&] { high = CompareRange(kHalf - kHalf % kStride + kStride * (kHalf % kStride != 0), kAll,
                                              sleef16, sleef8); });
  low = CompareRange(0, kHalf, sleef16, sleef8);
  other.join();
  for (const Mismatch& m : {low, high}) {
    EXPECT_EQ(m.count, 0) << "first at x = " << FromBits(m.first) << " (0x" << std::hex << m.first << std::dec
                          << "), against " << m.with;
  }
}

// Without the band around the rounding midpoints (or with one 32 times
// narrower), or with tanh(|x| < 2^-10) replayed too, the replica gives other
// bits than Sleef's: the band matters on [2^-12, 2^-9), the tiny limit on
// [2^-24, 2^-23), where Sleef's d - 1/d has lost bits to cancellation.
TEST(SleefTanhReplica, NeedsItsBandAndItsTinyLimit) {
  if (!ReplicaHere()) GTEST_SKIP() << "no AVX-512 native kernels here: " << nk::Missing();
  const auto sleef16 = reinterpret_cast<nk::detail::Tanh16>(Sleef("Sleef_tanhf16_u10avx512f"));
  ASSERT_NE(sleef16, nullptr);
  auto mismatches = [&](float from, float to, nk::detail::ReplicaLimits limits) {
    std::vector<float> x;
    for (uint32_t b = Bits(from); b < Bits(to); b += kStride) x.push_back(FromBits(b));
    x.resize(x.size() / 16 * 16);
    std::vector<float> sleef(x.size()), y = x;
    Sleef16(sleef16, x.data(), sleef.data(), static_cast<int64_t>(x.size()));
    nk::detail::SleefTanhReplica512(sleef16, y.data(), static_cast<int64_t>(y.size()), limits);
    int64_t count = 0;
    for (std::size_t i = 0; i < x.size(); ++i) count += Bits(y[i]) != Bits(sleef[i]);
    return count;
  };
  const nk::detail::ReplicaLimits ours;
  EXPECT_EQ(mismatches(0x1p-12f, 0x1p-9f, ours), 0);
  EXPECT_GT(mismatches(0x1p-12f, 0x1p-9f, {0, ours.tiny}), 0);
  if (kStride == 1) {
    EXPECT_GT(mismatches(0x1p-12f, 0x1p-9f, {ours.band / 32, ours.tiny}), 0);
  }
  EXPECT_EQ(mismatches(0x1p-24f, 0x1p-23f, ours), 0);
  EXPECT_GT(mismatches(0x1p-24f, 0x1p-23f, {ours.band, 0.0f}), 1000);
}

// the edges: signed zeros, infinities, NaN (Sleef's all-ones), the 8.664339742
// cut to 1, and every length 0..40 (a zero-padded tail) as in a long array
TEST(SleefTanhReplica, EdgesAndShortArraysAreSleefs) {
  if (nk::Missing() != "") GTEST_SKIP() << "no native kernels here: " << nk::Missing();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> edges = {0.0f, -0.0f, inf, -inf, std::numeric_limits<float>::quiet_NaN(),
                              -std::numeric_limits<float>::quiet_NaN(), 8.664339742f, std::nextafter(8.664339742f, 9.0f),
                              -8.664339742f, 0x1p-10f, std::nextafter(0x1p-10f, 0.0f), 1e-30f, 1e30f,
                              std::numeric_limits<float>::denorm_min(), 0.5f, -2.0f};
  std::vector<float> ours = edges, sleef = edges;
  nk::Tanh(ours.data(), static_cast<int64_t>(ours.size()));
  nk::SleefTanh(sleef.data(), static_cast<int64_t>(sleef.size()));
  for (std::size_t i = 0; i < edges.size(); ++i) {
    EXPECT_EQ(Bits(ours[i]), Bits(sleef[i])) << "tanh(" << edges[i] << ")";
  }
  EXPECT_EQ(Bits(ours[4]), 0xFFFFFFFFu) << "Sleef's NaN: all bits set";
  EXPECT_EQ(Bits(ours[1]), Bits(-0.0f));
  EXPECT_EQ(ours[7], 1.0f);
  std::vector<float> all(64);
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = -3.0f + 0.097f * static_cast<float>(i);
  std::vector<float> whole = all;
  nk::Tanh(whole.data(), static_cast<int64_t>(whole.size()));
  for (int64_t n = 0; n <= 40; ++n) {
    std::vector<float> part(all.begin() + 3, all.begin() + 3 + n);
    nk::Tanh(part.data(), n);
    for (int64_t i = 0; i < n; ++i) ASSERT_EQ(Bits(part[i]), Bits(whole[3 + i])) << "n " << n << ", i " << i;
  }
}

// The probe accepts this process's Sleef and refuses a tanh that differs
// from it in one ulp on a few inputs (another Sleef version would).
nk::detail::Tanh16 real_sleef = nullptr;
__attribute__((target("avx512f"))) __m512 NudgedSleef(__m512 x) {
  const __m512 y = real_sleef(x);
  const __mmask16 some = _mm512_cmp_ps_mask(x, _mm512_set1_ps(0.3f), _CMP_GT_OQ) &
                         _mm512_cmp_ps_mask(x, _mm512_set1_ps(0.31f), _CMP_LT_OQ);
  return _mm512_castsi512_ps(_mm512_mask_add_epi32(_mm512_castps_si512(y), some, _mm512_castps_si512(y),
                                                   _mm512_set1_epi32(1)));
}

TEST(SleefTanhReplica, ProbeRefusesAnotherTanh) {
  if (!ReplicaHere()) GTEST_SKIP() << "no AVX-512 native kernels here: " << nk::Missing();
  real_sleef = reinterpret_cast<nk::detail::Tanh16>(Sleef("Sleef_tanhf16_u10avx512f"));
  ASSERT_NE(real_sleef, nullptr);
  EXPECT_TRUE(nk::detail::SleefTanhReplicaAgrees(real_sleef));
  EXPECT_FALSE(nk::detail::SleefTanhReplicaAgrees(&NudgedSleef));
}

// Which form runs, by the cap: the replica only where AVX-512 is allowed
TEST(SleefTanhReplica, FormFollowsTheCpuCap) {
  if (nk::Missing() != "") GTEST_SKIP() << "no native kernels here: " << nk::Missing();
  EXPECT_EQ(nk::TanhForm(), cpu_isa::Avx512() ? "sleef-avx512-replica" : "sleef-avx2");
}

}  // namespace
}  // namespace symx
