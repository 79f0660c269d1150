#include "symx/common/native_kernels.h"

#include <dlfcn.h>
#include <immintrin.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <utility>

#include "sleef_tanh_replica.h"
#include "symx/common/cpu_isa.h"

namespace symx::native_kernels {
namespace {

// Fortran BLAS, as LibTorch calls it (ATen's cpublas::gemm -> sgemm_)
using Sgemm = void (*)(const char* transa, const char* transb, const int* m, const int* n, const int* k,
                       const float* alpha, const float* a, const int* lda, const float* b, const int* ldb,
                       const float* beta, float* c, const int* ldc);
using Tanh16 = __m512 (*)(__m512);
using Tanh8 = __m256 (*)(__m256);

// A symbol of the libraries LibTorch itself is linked with: from the global
// scope, or (in a library loaded RTLD_LOCAL, as Python loads extensions and
// symx loads its TorchScript engine) from the already loaded library by name;
// else (no LibTorch in this process: symx run on native models) the library
// of that name, which LibTorch, loaded later, then shares.
void* Symbol(const char* name, const char* library) {
  if (void* sym = ::dlsym(RTLD_DEFAULT, name)) return sym;
  void* handle = ::dlopen(library, RTLD_NOW | RTLD_NOLOAD);
  if (handle == nullptr) handle = ::dlopen(library, RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) return nullptr;
  return ::dlsym(handle, name);  // the handle stays open: the library stays for the process
}

struct Kernels {
  Sgemm sgemm = nullptr;
  Tanh16 tanh16 = nullptr;  // AVX-512 build of Sleef's 1-ulp tanh, where the CPU has AVX-512
  Tanh8 tanh8 = nullptr;    // else its AVX2 build (the one LibTorch 1.13 calls)
  bool replica = false;     // tanh16 replayed faster (sleef_tanh_replica.h): it agrees here
  void (*set_threads)(int) = nullptr;  // OpenBLAS's thread count, where the BLAS is OpenBLAS
  // openblas_get_config()'s text, read once: it writes a static buffer (strcpy, then strcat),
  // so two threads asking at once tore it (seen in two ensembles' sidecars)
  std::string config;
  std::string missing;
};

const Kernels& Get() {
  static const Kernels k = [] {
    Kernels out;
    out.sgemm = reinterpret_cast<Sgemm>(Symbol("sgemm_", "libblas.so.3"));
    for (const char* name : {"openblas_set_num_threads", "goto_set_num_threads"}) {
      if (out.sgemm != nullptr && out.set_threads == nullptr) {
        out.set_threads = reinterpret_cast<void (*)(int)>(Symbol(name, "libblas.so.3"));
      }
    }
    if (out.sgemm != nullptr) {
      using Config = const char* (*)();
      if (auto config = reinterpret_cast<Config>(Symbol("openblas_get_config", "libblas.so.3"))) {
        if (const char* text = config()) out.config = text;
      }
    }
    if (cpu_isa::Avx512()) {
      out.tanh16 = reinterpret_cast<Tanh16>(Symbol("Sleef_tanhf16_u10avx512f", "libsleef.so.3"));
      out.replica = out.tanh16 != nullptr && detail::SleefTanhReplicaAgrees(out.tanh16);
    }
    if (out.tanh16 == nullptr && cpu_isa::Avx2() && __builtin_cpu_supports("fma")) {
      out.tanh8 = reinterpret_cast<Tanh8>(Symbol("Sleef_tanhf8_u10avx2", "libsleef.so.3"));
    }
    if (out.sgemm == nullptr) out.missing = "no BLAS sgemm_ (libblas.so.3) in this process";
    if (!cpu_isa::Avx2()) {
      out.missing = __builtin_cpu_supports("avx2") ? "SYMX_CPU_ISA=baseline: no AVX2 kernels" : "no AVX2 on this CPU";
    } else if (out.tanh16 == nullptr && out.tanh8 == nullptr) {
      out.missing = "no Sleef AVX2 or AVX-512 tanh (libsleef.so.3) in this process, or no FMA";
    }
    return out;
  }();
  return k;
}

// f over x[0..n) in vectors, a short tail zero-padded (f: Sleef's function, or a
// functor the compiler inlines)
template <typename F>
__attribute__((target("avx512f"))) void Tanh512(F f, float* x, int64_t n) {
  int64_t i = 0;
  for (; i + 16 <= n; i += 16) _mm512_storeu_ps(x + i, f(_mm512_loadu_ps(x + i)));
  if (i < n) {
    alignas(64) float tail[16] = {};
    std::memcpy(tail, x + i, (n - i) * sizeof(float));
    _mm512_store_ps(tail, f(_mm512_load_ps(tail)));
    std::memcpy(x + i, tail, (n - i) * sizeof(float));
  }
}

template <typename F>
__attribute__((target("avx2,fma"))) void Tanh256(F f, float* x, int64_t n) {
  int64_t i = 0;
  for (; i + 8 <= n; i += 8) _mm256_storeu_ps(x + i, f(_mm256_loadu_ps(x + i)));
  if (i < n) {
    alignas(32) float tail[8] = {};
    std::memcpy(tail, x + i, (n - i) * sizeof(float));
    _mm256_store_ps(tail, f(_mm256_load_ps(tail)));
    std::memcpy(x + i, tail, (n - i) * sizeof(float));
  }
}

// Eigen 3.4's tanh for float packets (Eigen/src/Core/MathFunctionsImpl.h,
// generic_fast_tanh_float, MPL-2.0; the one Eigen's and TensorFlow's CPU
// kernels use): a [13/6] rational function of x clamped to +-7.99881, x itself
// below 4e-4; Eigen's FMA-build clamp and its pmadd, pmul and pdiv, operation
// for operation. Its AVX-512 and AVX2 forms are the same operations, so they
// give the same bits; NaN stays NaN, as in Eigen.
struct EigenTanhCoefficients {
  static constexpr float kClamp = 7.99881172180175781f;
  static constexpr float kAlpha[7] = {4.89352455891786e-03f,  6.37261928875436e-04f, 1.48572235717979e-05f,
                                      5.12229709037114e-08f,  -8.60467152213735e-11f, 2.00018790482477e-13f,
                                      -2.76076847742355e-16f};
  static constexpr float kBeta[4] = {4.89352518554385e-03f, 2.26843463243900e-03f, 1.18534705686654e-04f,
                                     1.19825839466702e-06f};
};

struct EigenTanh16 {
  __attribute__((target("avx512f"))) __m512 operator()(__m512 a) const {
    using E = EigenTanhCoefficients;
    // (maskz forms: GCC 12's _mm512_min_ps warns of its own undefined source)
    const __m512 x = _mm512_maskz_max_ps(0xFFFF, _mm512_maskz_min_ps(0xFFFF, a, _mm512_set1_ps(E::kClamp)),
                                         _mm512_set1_ps(-E::kClamp));
    const __m512 x2 = _mm512_mul_ps(x, x);
    __m512 p = _mm512_fmadd_ps(x2, _mm512_set1_ps(E::kAlpha[6]), _mm512_set1_ps(E::kAlpha[5]));
    for (int i = 4; i >= 0; --i) p = _mm512_fmadd_ps(x2, p, _mm512_set1_ps(E::kAlpha[i]));
    p = _mm512_mul_ps(x, p);
    __m512 q = _mm512_fmadd_ps(x2, _mm512_set1_ps(E::kBeta[3]), _mm512_set1_ps(E::kBeta[2]));
    q = _mm512_fmadd_ps(x2, q, _mm512_set1_ps(E::kBeta[1]));
    q = _mm512_fmadd_ps(x2, q, _mm512_set1_ps(E::kBeta[0]));
    const __mmask16 keep = _mm512_cmp_ps_mask(_mm512_abs_ps(a), _mm512_set1_ps(0.0004f), _CMP_LT_OQ) |
                           _mm512_cmp_ps_mask(a, a, _CMP_UNORD_Q);
    return _mm512_mask_blend_ps(keep, _mm512_div_ps(p, q), a);
  }
};

struct EigenTanh8 {
  __attribute__((target("avx2,fma"))) __m256 operator()(__m256 a) const {
    using E = EigenTanhCoefficients;
    const __m256 x = _mm256_max_ps(_mm256_min_ps(a, _mm256_set1_ps(E::kClamp)), _mm256_set1_ps(-E::kClamp));
    const __m256 x2 = _mm256_mul_ps(x, x);
    __m256 p = _mm256_fmadd_ps(x2, _mm256_set1_ps(E::kAlpha[6]), _mm256_set1_ps(E::kAlpha[5]));
    for (int i = 4; i >= 0; --i) p = _mm256_fmadd_ps(x2, p, _mm256_set1_ps(E::kAlpha[i]));
    p = _mm256_mul_ps(x, p);
    __m256 q = _mm256_fmadd_ps(x2, _mm256_set1_ps(E::kBeta[3]), _mm256_set1_ps(E::kBeta[2]));
    q = _mm256_fmadd_ps(x2, q, _mm256_set1_ps(E::kBeta[1]));
    q = _mm256_fmadd_ps(x2, q, _mm256_set1_ps(E::kBeta[0]));
    const __m256 abs = _mm256_andnot_ps(_mm256_set1_ps(-0.0f), a);
    const __m256 keep = _mm256_or_ps(_mm256_cmp_ps(abs, _mm256_set1_ps(0.0004f), _CMP_LT_OQ),
                                     _mm256_cmp_ps(a, a, _CMP_UNORD_Q));
    return _mm256_blendv_ps(_mm256_div_ps(p, q), a, keep);
  }
};

__attribute__((target("avx512f"))) void TanhBackward512(float* g, const float* y, int64_t n) {
  const __m512 one = _mm512_set1_ps(1.0f);
  int64_t i = 0;
  for (; i + 16 <= n; i += 16) {
    const __m512 b = _mm512_loadu_ps(y + i);
    _mm512_storeu_ps(g + i, _mm512_mul_ps(_mm512_loadu_ps(g + i), _mm512_fnmadd_ps(b, b, one)));
  }
  for (; i < n; ++i) g[i] = g[i] * std::fma(-y[i], y[i], 1.0f);
}

__attribute__((target("avx2,fma"))) void TanhBackward256(float* g, const float* y, int64_t n) {
  const __m256 one = _mm256_set1_ps(1.0f);
  int64_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 b = _mm256_loadu_ps(y + i);
    _mm256_storeu_ps(g + i, _mm256_mul_ps(_mm256_loadu_ps(g + i), _mm256_fnmadd_ps(b, b, one)));
  }
  for (; i < n; ++i) g[i] = g[i] * std::fma(-y[i], y[i], 1.0f);
}

// x[r][c] += row[c] for rows of `cols` contiguous floats, 16 lanes at a time, the last
// cols % 16 masked (an add rounds the same in any lane)
__attribute__((target("avx512f"))) void AddRowToEach512(float* x, const float* row, int64_t rows, int64_t cols) {
  const int64_t whole = cols / 16 * 16;
  const __mmask16 tail = static_cast<__mmask16>((1u << (cols - whole)) - 1);
  for (int64_t r = 0; r < rows; ++r, x += cols) {
    for (int64_t c = 0; c < whole; c += 16) {
      _mm512_storeu_ps(x + c, _mm512_add_ps(_mm512_loadu_ps(x + c), _mm512_loadu_ps(row + c)));
    }
    if (tail != 0) {
      const __m512 sum = _mm512_add_ps(_mm512_maskz_loadu_ps(tail, x + whole), _mm512_maskz_loadu_ps(tail, row + whole));
      _mm512_mask_storeu_ps(x + whole, tail, sum);
    }
  }
}

__attribute__((target("avx2"))) void AddRowToEach256(float* x, const float* row, int64_t rows, int64_t cols) {
  const int64_t whole = cols / 8 * 8;
  for (int64_t r = 0; r < rows; ++r, x += cols) {
    for (int64_t c = 0; c < whole; c += 8) {
      _mm256_storeu_ps(x + c, _mm256_add_ps(_mm256_loadu_ps(x + c), _mm256_loadu_ps(row + c)));
    }
    for (int64_t c = whole; c < cols; ++c) x[c] += row[c];
  }
}

int64_t Stride(const Matrix& x, int dim) { return dim == 0 ? x.row_stride : x.col_stride; }
int64_t Size(const Matrix& x, int dim) { return dim == 0 ? x.rows : x.cols; }

}  // namespace

const std::string& Missing() { return Get().missing; }

void UseOneBlasThread() {
  if (const Kernels& k = Get(); k.set_threads != nullptr) k.set_threads(1);
}

void Tanh(float* x, int64_t n) {
  const Kernels& k = Get();
  if (k.replica) {
    detail::SleefTanhReplica512(k.tanh16, x, n);
  } else {
    SleefTanh(x, n);
  }
}

void SleefTanh(float* x, int64_t n) {
  const Kernels& k = Get();
  if (k.tanh16 != nullptr) {
    Tanh512(k.tanh16, x, n);
  } else {
    Tanh256(k.tanh8, x, n);
  }
}

void FastTanh(float* x, int64_t n) {
  if (cpu_isa::Avx512()) {
    Tanh512(EigenTanh16{}, x, n);
  } else {
    Tanh256(EigenTanh8{}, x, n);
  }
}

void TanhBackward(float* g, const float* y, int64_t n) {
  if (cpu_isa::Avx512()) {
    TanhBackward512(g, y, n);
  } else {
    TanhBackward256(g, y, n);
  }
}

void AddRowToEach(float* x, const float* row, int64_t rows, int64_t cols) {
  if (cpu_isa::Avx512()) {
    AddRowToEach512(x, row, rows, cols);
  } else if (cpu_isa::Avx2()) {
    AddRowToEach256(x, row, rows, cols);
  } else {
    for (int64_t r = 0; r < rows; ++r, x += cols) {
      for (int64_t c = 0; c < cols; ++c) x[c] += row[c];
    }
  }
}

std::string BlasConfig() { return Get().config; }

std::string TanhForm() {
  const Kernels& k = Get();
  if (k.replica) return "sleef-avx512-replica";
  if (k.tanh16 != nullptr) return "sleef-avx512";
  return k.tanh8 != nullptr ? "sleef-avx2" : "";
}

Matrix Contiguous(float* data, int64_t rows, int64_t cols) { return Matrix{data, rows, cols, cols, 1}; }

Matrix Transposed(const Matrix& m) { return Matrix{m.data, m.cols, m.rows, m.col_stride, m.row_stride}; }

// ATen 1.13, aten/src/ATen/native/LinearAlgebra.cpp addmm_impl_cpu_ (the
// choice of transposes and leading dimensions) and CPUBlas.cpp
// normalize_last_dims / use_blas_gemm, step for step.
bool AtenGemm(const Matrix& a, const Matrix& b, float beta, const Matrix& c) {
  const Kernels& kernels = Get();
  if (!kernels.missing.empty() || c.rows == 0 || c.cols == 0 || a.cols == 0) return false;
  Matrix m1 = a, m2 = b;
  bool transpose_c = false;
  if (c.row_stride == 1 && (c.cols == 1 || c.col_stride >= std::max<int64_t>(1, c.rows))) {
    transpose_c = false;
  } else if (c.col_stride == 1 && (c.rows == 1 || c.row_stride >= std::max<int64_t>(1, c.cols))) {
    std::swap(m1, m2);
    transpose_c = true;
  } else {
    return false;  // ATen copies c to Fortran order first
  }
  const int tc0 = transpose_c ? 1 : 0, tc1 = transpose_c ? 0 : 1;
  const int64_t m = transpose_c ? c.cols : c.rows;
  const int64_t n = transpose_c ? c.rows : c.cols;
  const int64_t k = Size(m1, tc1);
  bool transpose_a = false, transpose_b = false;
  if (Stride(m1, tc0) == 1 && Stride(m1, tc1) >= std::max<int64_t>(1, m)) {
    transpose_a = false;
  } else if (Stride(m1, tc1) == 1 && Stride(m1, tc0) >= std::max<int64_t>(1, k)) {
    transpose_a = true;
  } else {
    return false;  // ATen clones it contiguous
  }
  if (Stride(m2, tc0) == 1 && Stride(m2, tc1) >= std::max<int64_t>(1, k)) {
    transpose_b = false;
  } else if (Stride(m2, tc1) == 1 && Stride(m2, tc0) >= std::max<int64_t>(1, n)) {
    transpose_b = true;
  } else {
    return false;
  }
  int64_t lda = Stride(m1, transpose_a == transpose_c ? 1 : 0);
  int64_t ldb = Stride(m2, transpose_b == transpose_c ? 1 : 0);
  int64_t ldc = Stride(c, transpose_c ? 0 : 1);
  // normalize_last_dims
  if (n == 1) ldc = m;
  if (transpose_a) {
    if (m == 1) lda = k;
  } else if (k == 1) {
    lda = m;
  }
  if (transpose_b) {
    if (k == 1) ldb = n;
  } else if (n == 1) {
    ldb = k;
  }
  // use_blas_gemm (else ATen runs its own loop)
  const bool fits = m <= INT_MAX && n <= INT_MAX && k <= INT_MAX && lda <= INT_MAX && ldb <= INT_MAX &&
                    ldc <= INT_MAX && lda >= std::max<int64_t>(1, transpose_a ? k : m) &&
                    ldb >= std::max<int64_t>(1, transpose_b ? n : k) && ldc >= std::max<int64_t>(1, m);
  if (!fits) return false;
  const int mi = static_cast<int>(m), ni = static_cast<int>(n), ki = static_cast<int>(k);
  const int ldai = static_cast<int>(lda), ldbi = static_cast<int>(ldb), ldci = static_cast<int>(ldc);
  const float one = 1.0f;
  kernels.sgemm(transpose_a ? "T" : "N", transpose_b ? "T" : "N", &mi, &ni, &ki, &one, m1.data, &ldai, m2.data,
                &ldbi, &beta, c.data, &ldci);
  return true;
}

}  // namespace symx::native_kernels
