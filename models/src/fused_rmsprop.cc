// Compiled with -ffp-contract=off (models/CMakeLists.txt): every FMA here is
// an explicit one, so each form computes exactly what it says.
#include "fused_rmsprop.h"

#include <ATen/ATen.h>
#include <immintrin.h>

#include <algorithm>
#include <cmath>

#include "symx/common/cpu_isa.h"

namespace symx {
namespace {

struct Constants {
  float epsilon_norm, max_norm, alpha, one_minus_alpha, eps, neg_lr;
};

// The Scalars as ATen's float kernels see them: each cast to float once.
Constants ToFloat(const RmspropStep& s) {
  return {static_cast<float>(1e-6),        static_cast<float>(s.max_grad_norm),
          static_cast<float>(s.alpha),     static_cast<float>(1.0 - s.alpha),
          static_cast<float>(s.eps),       static_cast<float>(-s.learning_rate)};
}

// clamp_max(max_norm / (norm + 1e-6), 1) in ATen's order; NaN stays NaN
float Coefficient(float norm, const Constants& k) {
  const float c = (1.0f / (norm + k.epsilon_norm)) * k.max_norm;
  return std::isnan(c) ? c : std::min(c, 1.0f);
}

// One element: g, sq, p updated in place; `fma`: addcmul's last multiply
// and add fused.
inline void Element(float c, const Constants& k, bool fma, float& g, float& sq, float& p) {
  g = g * c;
  sq = sq * k.alpha;
  sq = fma ? std::fma(k.one_minus_alpha * g, g, sq) : sq + (k.one_minus_alpha * g) * g;
  p = p + (k.neg_lr * g) / (std::sqrt(sq) + k.eps);
}

// Where row m of an [M, P] update lies in ATen's flat loop: elements before
// `body` are in its vectorised part, the rest in its scalar tail.
struct RowSpan {
  float *g, *sq, *p;
  int64_t body;
};
inline RowSpan Row(float* g, float* sq, float* p, int64_t m, int64_t M, int64_t P) {
  const int64_t n = M * P, vector_end = n - n % 16;  // ATen's vectorised loop: 2 x 8 floats a step
  const int64_t row = m * P;
  return {g + row, sq + row, p + row, std::clamp<int64_t>(vector_end - row, 0, P)};
}

// Elements j.. of the row that the vector instructions left: as ATen's vector loop rounds them
// up to the body's end, then as its scalar tail.
inline void Rest(const RowSpan& r, int64_t j, int64_t P, float c, const Constants& k, bool vector_fma,
                 bool tail_fma) {
  for (; j < r.body; ++j) Element(c, k, vector_fma, r.g[j], r.sq[j], r.p[j]);
  for (; j < P; ++j) Element(c, k, tail_fma, r.g[j], r.sq[j], r.p[j]);
}

// 8 elements of the vectorised loop, in AVX2
__attribute__((target("avx2,fma"), always_inline)) inline void Eight(float* gr, float* sr, float* pr, __m256 cv,
                                                                     const Constants& k, bool vector_fma) {
  const __m256 alpha = _mm256_set1_ps(k.alpha), oma = _mm256_set1_ps(k.one_minus_alpha);
  const __m256 eps = _mm256_set1_ps(k.eps), neg_lr = _mm256_set1_ps(k.neg_lr);
  const __m256 gv = _mm256_mul_ps(_mm256_loadu_ps(gr), cv);
  __m256 sv = _mm256_mul_ps(_mm256_loadu_ps(sr), alpha);
  const __m256 t = _mm256_mul_ps(oma, gv);
  sv = vector_fma ? _mm256_fmadd_ps(t, gv, sv) : _mm256_add_ps(sv, _mm256_mul_ps(t, gv));
  const __m256 step = _mm256_div_ps(_mm256_mul_ps(neg_lr, gv), _mm256_add_ps(_mm256_sqrt_ps(sv), eps));
  _mm256_storeu_ps(gr, gv);
  _mm256_storeu_ps(sr, sv);
  _mm256_storeu_ps(pr, _mm256_add_ps(_mm256_loadu_ps(pr), step));
}

__attribute__((target("avx2,fma"))) void Rows(const float* norm, float* g, float* sq, float* p, int64_t M,
                                              int64_t P, const Constants& k, bool vector_fma, bool tail_fma) {
  for (int64_t m = 0; m < M; ++m) {
    const float c = Coefficient(norm[m], k);
    const __m256 cv = _mm256_set1_ps(c);
    const RowSpan r = Row(g, sq, p, m, M, P);
    int64_t j = 0;
    for (; j + 8 <= r.body; j += 8) Eight(r.g + j, r.sq + j, r.p + j, cv, k, vector_fma);
    Rest(r, j, P, c, k, vector_fma, tail_fma);
  }
}

// The same element for element with 16 lanes an instruction where the CPU has
// AVX-512 (each lane's multiply, FMA, square root, add and divide round as in
// 8 lanes; where an element goes, vector loop or tail, is the same): ~2x.
__attribute__((target("avx512f,avx2,fma"))) void Rows512(const float* norm, float* g, float* sq, float* p, int64_t M,
                                                        int64_t P, const Constants& k, bool vector_fma,
                                                        bool tail_fma) {
  const __m512 alpha = _mm512_set1_ps(k.alpha), oma = _mm512_set1_ps(k.one_minus_alpha);
  const __m512 eps = _mm512_set1_ps(k.eps), neg_lr = _mm512_set1_ps(k.neg_lr);
  for (int64_t m = 0; m < M; ++m) {
    const float c = Coefficient(norm[m], k);
    const __m512 cv = _mm512_set1_ps(c);
    const RowSpan r = Row(g, sq, p, m, M, P);
    int64_t j = 0;
    for (; j + 16 <= r.body; j += 16) {
      const __m512 gv = _mm512_mul_ps(_mm512_loadu_ps(r.g + j), cv);
      __m512 sv = _mm512_mul_ps(_mm512_loadu_ps(r.sq + j), alpha);
      const __m512 t = _mm512_mul_ps(oma, gv);
      sv = vector_fma ? _mm512_fmadd_ps(t, gv, sv) : _mm512_add_ps(sv, _mm512_mul_ps(t, gv));
      // (maskz with every lane: _mm512_sqrt_ps's undefined pass-through draws a false GCC 12 warning)
      const __m512 root = _mm512_maskz_sqrt_ps(static_cast<__mmask16>(0xFFFF), sv);
      const __m512 step = _mm512_div_ps(_mm512_mul_ps(neg_lr, gv), _mm512_add_ps(root, eps));
      _mm512_storeu_ps(r.g + j, gv);
      _mm512_storeu_ps(r.sq + j, sv);
      _mm512_storeu_ps(r.p + j, _mm512_add_ps(_mm512_loadu_ps(r.p + j), step));
    }
    for (; j + 8 <= r.body; j += 8) Eight(r.g + j, r.sq + j, r.p + j, _mm256_set1_ps(c), k, vector_fma);
    Rest(r, j, P, c, k, vector_fma, tail_fma);
  }
}

// A deterministic spread of values; `positive` for square averages.
at::Tensor ProbeValues(int64_t rows, int64_t cols, float scale, bool positive) {
  at::Tensor t = at::arange(rows * cols, at::kFloat).mul_(0.61803f).sin_().mul_(scale).view({rows, cols});
  return positive ? t.abs_().add_(1e-4f) : t;
}

}  // namespace

const FusedRmsprop* FusedRmsprop::ForThisLibTorch() {
  // the forms to try, the likeliest first: the AVX2 kernel with FMA
  // contraction in both loops, then in neither, then mixed
  static const FusedRmsprop forms[4] = {FusedRmsprop(true, true), FusedRmsprop(false, false),
                                        FusedRmsprop(true, false), FusedRmsprop(false, true)};
  static const FusedRmsprop* form = []() -> const FusedRmsprop* {
    if (!cpu_isa::Avx2() || !__builtin_cpu_supports("fma")) return nullptr;
    // 3 rows of 37: the flat tail (111 % 16 = 15 elements) starts inside the last row
    const RmspropStep step{0.5, 0.99, 1e-5, 7e-4};
    const at::Tensor g0 = ProbeValues(3, 37, 0.8f, false), sq0 = ProbeValues(3, 37, 0.01f, true);
    const at::Tensor p0 = ProbeValues(3, 37, 0.3f, false);
    const at::Tensor norm = g0.mul(g0).sum(1, true).sqrt_();
    at::Tensor g_ops = g0.clone(), sq_ops = sq0.clone(), p_ops = p0.clone();
    ClipAndRmspropOps(g_ops, sq_ops, p_ops, norm, step);
    for (const FusedRmsprop& candidate : forms) {
      at::Tensor g = g0.clone(), sq = sq0.clone(), p = p0.clone();
      candidate.Apply(norm.data_ptr<float>(), g.data_ptr<float>(), sq.data_ptr<float>(), p.data_ptr<float>(), 3, 37,
                      step);
      if (at::equal(g, g_ops) && at::equal(sq, sq_ops) && at::equal(p, p_ops)) return &candidate;
    }
    return nullptr;
  }();
  return form;
}

void FusedRmsprop::Apply(const float* norm, float* g, float* sq, float* p, int64_t M, int64_t P,
                         const RmspropStep& s) const {
  static const bool avx512 = cpu_isa::Avx512();
  (avx512 ? Rows512 : Rows)(norm, g, sq, p, M, P, ToFloat(s), vector_fma_, tail_fma_);
}

// clip_grad_norm_ and torch.optim.RMSprop as LibTorch ops (the reference)
void ClipAndRmspropOps(at::Tensor& grads, at::Tensor& square_avg, at::Tensor& params, const at::Tensor& norm,
                       const RmspropStep& s) {
  at::Tensor coef = at::clamp_max(norm.add(1e-6).reciprocal_().mul_(s.max_grad_norm), 1.0);
  grads.mul_(coef);
  square_avg.mul_(s.alpha).addcmul_(grads, grads, 1.0 - s.alpha);
  params.addcdiv_(grads, square_avg.sqrt().add_(s.eps), -s.learning_rate);
}

}  // namespace symx
