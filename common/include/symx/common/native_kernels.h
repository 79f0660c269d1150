// The two numerical kernels LibTorch 1.13 itself calls for symx's small MLPs,
// found in this process and called directly, so that code without the
// TorchScript interpreter or ATen's per-op dispatch gives LibTorch's bits:
//   - BLAS sgemm_ (ATen's cpublas::gemm calls it; OpenBLAS in Debian), and the
//     argument choice of ATen's addmm for strided matrices (AtenGemm);
//   - Sleef's 1-ulp float tanh (ATen's vectorised tanh_), in its AVX-512
//     build where the CPU has it: bit for bit the AVX2 build LibTorch calls,
//     over all 2^32 floats, and twice as fast; and there faster again, 1.38x,
//     as a replay of its algorithm with the same bits (Tanh, below).
// Used by the evaluation engine (runtime/src/native_mlp.cc) and the trainer
// (models/src/batched_mlp.cc); each checks its results against LibTorch's.
#pragma once

#include <cstdint>
#include <string>

namespace symx::native_kernels {

// Why the kernels cannot be used in this process ("" when they can): no BLAS
// sgemm_ or no Sleef tanh (LibTorch's libblas.so.3 and libsleef.so.3, loaded
// here if LibTorch is not), or no AVX2 (on the CPU, or under SYMX_CPU_ISA=baseline:
// symx/common/cpu_isa.h; SYMX_CPU_ISA=avx2 keeps the AVX2 tanh on an AVX-512 CPU).
const std::string& Missing();

// The BLAS at one thread (OpenBLAS's own pool would oversubscribe symx's
// worker threads: 1.5x slower, measured), where it is OpenBLAS.
void UseOneBlasThread();

// The BLAS's own description of itself (OpenBLAS's openblas_get_config():
// version, build and the kernels it picked for this CPU, e.g. "OpenBLAS 0.3.21
// DYNAMIC_ARCH NO_AFFINITY SkylakeX MAX_THREADS=64"); "" where it has none or
// there is no BLAS. Its kernels set the last bits of every product. Read once
// per process; safe from any thread.
std::string BlasConfig();

// x[0..n) = tanh(x) in place with Sleef's vector tanh's bits (a short tail
// zero-padded, as ATen's vml map does). On an AVX-512 CPU, Sleef's algorithm
// replayed 1.3x faster with its double-float steps in double, Sleef itself
// where a lane's rounding is not certain: the same bits over all 2^32 floats
// (common/src/sleef_tanh_replica.h), checked against this process's Sleef once
// (else Sleef). Only when Missing() is "".
void Tanh(float* x, int64_t n);

// The same with Sleef's own function, always (the baseline for Tanh's tests
// and benchmarks). Only when Missing() is "".
void SleefTanh(float* x, int64_t n);

// Which form Tanh runs: "sleef-avx512-replica", "sleef-avx512", "sleef-avx2",
// or "" where Missing() is not "".
std::string TanhForm();

// x[0..n) = tanh(x) in place with Eigen 3.4's vectorised tanh (numerics:
// fast, docs/performance.md): a rational function, at most 5 ulp (2.9e-7
// relative) from tanh over all floats, and 5.6x faster than Sleef's. The same
// bits in its AVX-512 and AVX2 forms. Only when Missing() is "".
void FastTanh(float* x, int64_t n);

// g[i] = g[i] * (1 - y[i] * y[i]) for i in [0, n): ATen's tanh_backward
// (grad, output) as this LibTorch computes it, 1 - y*y in one FMA (its AVX2
// kernels are built so; the trainer's probe checks it against at::tanh_backward).
// Only when Missing() is "".
void TanhBackward(float* g, const float* y, int64_t n);

// x[r][c] += row[c] for r in [0, rows), c in [0, cols): x is `rows` contiguous
// rows of `cols` floats (a bias added to a product's rows; each add one float
// rounding, as ATen's). Any CPU.
void AddRowToEach(float* x, const float* row, int64_t rows, int64_t cols);

// A strided matrix as an ATen 2-d view sees it: element (i, j) at
// data[i * row_stride + j * col_stride].
struct Matrix {
  float* data = nullptr;
  int64_t rows = 0, cols = 0, row_stride = 0, col_stride = 0;
};

// A matrix of `rows` x `cols` floats, row-major and contiguous (ATen's
// strides for it, also where a dimension is 1).
Matrix Contiguous(float* data, int64_t rows, int64_t cols);
Matrix Transposed(const Matrix& m);

// c = beta * c + a @ b (beta 0 or 1, alpha 1) with the sgemm_ call ATen 1.13's
// addmm_impl_cpu_ and cpublas::gemm make for these strides: the same
// transposes, sizes and leading dimensions, hence the same bits. Returns false
// (and computes nothing) where ATen would not call sgemm_ this way: a matrix
// ATen would first copy, an empty product, or sizes beyond int.
bool AtenGemm(const Matrix& a, const Matrix& b, float beta, const Matrix& c);

}  // namespace symx::native_kernels
