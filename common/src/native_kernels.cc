#include "symx/common/native_kernels.h"

#include <dlfcn.h>
#include <immintrin.h>

#include <algorithm>
#include <climits>
#include <cstring>
#include <utility>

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

__attribute__((target("avx512f"))) void Tanh512(Tanh16 f, float* x, int64_t n) {
  int64_t i = 0;
  for (; i + 16 <= n; i += 16) _mm512_storeu_ps(x + i, f(_mm512_loadu_ps(x + i)));
  if (i < n) {
    alignas(64) float tail[16] = {};
    std::memcpy(tail, x + i, (n - i) * sizeof(float));
    _mm512_store_ps(tail, f(_mm512_load_ps(tail)));
    std::memcpy(x + i, tail, (n - i) * sizeof(float));
  }
}

__attribute__((target("avx2,fma"))) void Tanh256(Tanh8 f, float* x, int64_t n) {
  int64_t i = 0;
  for (; i + 8 <= n; i += 8) _mm256_storeu_ps(x + i, f(_mm256_loadu_ps(x + i)));
  if (i < n) {
    alignas(32) float tail[8] = {};
    std::memcpy(tail, x + i, (n - i) * sizeof(float));
    _mm256_store_ps(tail, f(_mm256_load_ps(tail)));
    std::memcpy(x + i, tail, (n - i) * sizeof(float));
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
  if (k.tanh16 != nullptr) {
    Tanh512(k.tanh16, x, n);
  } else {
    Tanh256(k.tanh8, x, n);
  }
}

std::string BlasConfig() { return Get().config; }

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
