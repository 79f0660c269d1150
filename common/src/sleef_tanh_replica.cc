#include "sleef_tanh_replica.h"

#include <climits>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

// Sleef 3.5.1's xtanhf (src/libm/sleefsimdsp.c, Boost Software License 1.0):
//   y = |x|; d = expk2f(y) (e^y as a float pair); tanh = (d - 1/d) / (d + 1/d)
//   in float-pair arithmetic, rounded to float; 1 where |x| > 8.664339742;
//   the sign of x; all bits set for NaN.
// expk2f reduces y = q ln2 + s in floats (q = rint(y / ln2), ln2 split into
// L2U + L2L), evaluates a float polynomial u(s.x) and then, in float pairs,
// expm1(s) = s + s^2 (1/2 + s (C6 + s u)) and e^y = 2^q (1 + expm1(s)).
// Its float steps (q, s.x, u) are replayed here bit for bit; its float pairs
// (about 48 bits) become doubles (53), so the double value v lies within about
// 2^-45 of Sleef's float pair, and v rounded to float is Sleef's result unless
// v is near a midpoint between two floats: such lanes, and |x| < 2^-10 (where
// Sleef's d - 1/d loses bits to cancellation), go to Sleef itself. Measured
// over all 2^32 floats (tests/sleef_tanh_replica_test.cc): the same bits, and
// with limits {band 2^16, tiny 2^-10} already; the defaults are twice that.
// By the band's width (2^-11 of all floats) and N(0, 2)'s mass below 2^-10
// (4e-4), about 1.4% of 16-float vectors of N(0, 2) floats go to Sleef.
// Built with -ffp-contract=off: Sleef's float multiply-then-add steps must not
// become FMAs.

// GCC 12's AVX-512 intrinsics (cvtps_pd, rcp14_pd, extractf64x4 ...) warn of
// their own undefined pass-through source once inlined
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace symx::native_kernels::detail {
namespace {

constexpr float kRecipLn2 = 1.442695040888963407359924681001892137426645954152985934135449406931f;
constexpr float kL2U = 0.693145751953125f;  // ln 2's upper bits: q * kL2U is exact
constexpr float kL2L = 1.428606765330187045e-06f;
constexpr float kC6 = 0.166666659414234244790680580464e+0f;
constexpr float kBig = 8.664339742f;  // Sleef's: above it, 1

// Eight lanes in double, from Sleef's s (s1 + ql, exactly), its polynomial u
// and 4^q; the float result, and the lanes near a rounding midpoint.
__attribute__((target("avx512f"))) inline __mmask8 EightInDouble(__m256 s1, __m256 ql, __m256 u, __m256 four_q_f,
                                                                 int64_t band, __m256* out) {
  const __m512d s = _mm512_add_pd(_mm512_cvtps_pd(s1), _mm512_cvtps_pd(ql));
  __m512d t = _mm512_fmadd_pd(s, _mm512_cvtps_pd(u), _mm512_set1_pd(static_cast<double>(kC6)));
  t = _mm512_fmadd_pd(s, t, _mm512_set1_pd(0.5));
  t = _mm512_fmadd_pd(_mm512_mul_pd(s, s), t, s);                // expm1(s)
  const __m512d w = _mm512_fmadd_pd(t, t, _mm512_add_pd(t, t));  // (1 + t)^2 - 1, no cancellation
  const __m512d four_q = _mm512_cvtps_pd(four_q_f);
  // n = d^2 - 1 = 4^q (1+t)^2 - 1; tanh = (d - 1/d) / (d + 1/d) = n / (n + 2)
  const __m512d n = _mm512_fmadd_pd(four_q, w, _mm512_sub_pd(four_q, _mm512_set1_pd(1.0)));
  const __m512d den = _mm512_add_pd(n, _mm512_set1_pd(2.0));
  __m512d r = _mm512_rcp14_pd(den);  // 2^-14, then 2^-28 after one Newton step
  r = _mm512_fmadd_pd(r, _mm512_fnmadd_pd(den, r, _mm512_set1_pd(1.0)), r);
  __m512d v = _mm512_mul_pd(n, r);
  v = _mm512_fmadd_pd(r, _mm512_fnmadd_pd(den, v, n), v);  // the quotient's residual: ~2^-56
  *out = _mm512_cvtpd_ps(v);
  // the 29 mantissa bits a float drops, within `band` of half of them
  const __m512i dropped = _mm512_and_si512(_mm512_castpd_si512(v), _mm512_set1_epi64((int64_t{1} << 29) - 1));
  return _mm512_cmplt_epu64_mask(_mm512_sub_epi64(dropped, _mm512_set1_epi64((int64_t{1} << 28) - band)),
                                 _mm512_set1_epi64(2 * band));
}

__attribute__((target("avx512f"))) inline __m256 High(__m512 v) {
  return _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(v), 1));
}

__attribute__((target("avx512f"))) inline __m512 Replica16(__m512 x, Tanh16 sleef, const ReplicaLimits& limits) {
  const __m512 y = _mm512_abs_ps(x);
  const __m512 q = _mm512_roundscale_ps(_mm512_mul_ps(y, _mm512_set1_ps(kRecipLn2)),
                                        _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  const __m512 ql = _mm512_mul_ps(q, _mm512_set1_ps(-kL2L));
  const __m512 s1 = _mm512_fnmadd_ps(q, _mm512_set1_ps(kL2U), y);  // exact, as Sleef's y + q * -L2U
  const __m512 sx = _mm512_add_ps(s1, ql);                          // Sleef's s.x
  __m512 u = _mm512_fmadd_ps(_mm512_set1_ps(0.1980960224e-3f), sx, _mm512_set1_ps(0.1394256484e-2f));
  u = _mm512_fmadd_ps(u, sx, _mm512_set1_ps(0.8333456703e-2f));
  u = _mm512_fmadd_ps(u, sx, _mm512_set1_ps(0.4166637361e-1f));
  const __m512 four_q = _mm512_scalef_ps(_mm512_set1_ps(1.0f), _mm512_add_ps(q, q));  // q <= 13 here: exact
  __m256 lo, hi;
  const __mmask8 near_lo = EightInDouble(_mm512_castps512_ps256(s1), _mm512_castps512_ps256(ql),
                                         _mm512_castps512_ps256(u), _mm512_castps512_ps256(four_q), limits.band, &lo);
  const __mmask8 near_hi = EightInDouble(High(s1), High(ql), High(u), High(four_q), limits.band, &hi);
  const __m512 f = _mm512_castpd_ps(
      _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_castps_pd(lo)), _mm256_castps_pd(hi), 1));
  const __mmask16 big = _mm512_cmp_ps_mask(y, _mm512_set1_ps(kBig), _CMP_GT_OQ);
  // NaN or |x| < tiny: not (y >= tiny)
  const __mmask16 sleefs = _mm512_cmp_ps_mask(y, _mm512_set1_ps(limits.tiny), _CMP_NGE_UQ) |
                           (static_cast<__mmask16>((near_hi << 8) | near_lo) & ~big);
  if (sleefs != 0) return sleef(x);
  const __m512 r = _mm512_mask_blend_ps(big, f, _mm512_set1_ps(1.0f));
  // y >= 0: OR-ing x's sign is Sleef's mulsign (integer forms: AVX-512F has no float AND)
  const __m512i sign = _mm512_and_si512(_mm512_castps_si512(x), _mm512_set1_epi32(INT32_MIN));
  return _mm512_castsi512_ps(_mm512_or_si512(_mm512_castps_si512(r), sign));
}

float FromBits(uint32_t u) {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

}  // namespace

__attribute__((target("avx512f"))) void SleefTanhReplica512(Tanh16 sleef, float* x, int64_t n,
                                                            ReplicaLimits limits) {
  int64_t i = 0;
  for (; i + 16 <= n; i += 16) _mm512_storeu_ps(x + i, Replica16(_mm512_loadu_ps(x + i), sleef, limits));
  if (i < n) {
    alignas(64) float tail[16] = {};
    std::memcpy(tail, x + i, (n - i) * sizeof(float));
    _mm512_store_ps(tail, Replica16(_mm512_load_ps(tail), sleef, limits));
    std::memcpy(x + i, tail, (n - i) * sizeof(float));
  }
}

__attribute__((target("avx512f"))) bool SleefTanhReplicaAgrees(Tanh16 sleef) {
  std::vector<float> x;
  for (uint64_t bits = 12345; bits < (uint64_t{1} << 32); bits += 65521) x.push_back(FromBits(bits));
  const ReplicaLimits limits;
  for (float edge : {0.0f, limits.tiny, kBig, 1.0f, 0.5f, 2.0f, 9.0f, 20.0f, std::numeric_limits<float>::infinity(),
                     std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::denorm_min()}) {
    for (float e : {edge, std::nextafter(edge, 0.0f), std::nextafter(edge, 100.0f)}) {
      x.push_back(e);
      x.push_back(-e);
    }
  }
  std::vector<float> mine = x;
  SleefTanhReplica512(sleef, mine.data(), static_cast<int64_t>(mine.size()));
  for (size_t i = 0; i + 16 <= x.size(); i += 16) _mm512_storeu_ps(&x[i], sleef(_mm512_loadu_ps(&x[i])));
  for (size_t i = x.size() / 16 * 16; i < x.size(); ++i) {
    alignas(64) float one[16] = {x[i]};
    _mm512_store_ps(one, sleef(_mm512_load_ps(one)));
    x[i] = one[0];
  }
  return std::memcmp(mine.data(), x.data(), x.size() * sizeof(float)) == 0;
}

}  // namespace symx::native_kernels::detail
