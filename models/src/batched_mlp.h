// The trainer's networks (in -> hidden -> hidden -> out, two tanh layers and a
// linear head) for M models at once. Every model's trainable numbers are one
// row of a flat [M, P] tensor; a network's layers are strided views of it, so
// a layer of all M models is one bmm/baddbmm. Gradients are computed by hand
// into a flat [M, P] tensor of the same layout.
//
// Two engines give the same bits. LibTorch's ops (the reference), or, where
// this process has LibTorch's own BLAS and Sleef (common/native_kernels.h),
// the same per-model sgemm_ calls that ATen's bmm makes and the same Sleef
// tanh, called directly: ATen splits a bmm of small matrices into one addmm
// per model, and that dispatch, not the arithmetic, was most of a training
// step (docs/models.md). Reductions and the optimiser stay whole-tensor ops.
#pragma once

#include <ATen/core/Tensor.h>

#include <string>

namespace symx {

class NormalStream;

// Offsets of one network inside a model's flat row.
struct MlpLayout {
  int in = 0, hidden = 0, out = 0;
  int w1 = 0, b1 = 0, w2 = 0, b2 = 0, w3 = 0, b3 = 0, end = 0;
  MlpLayout() = default;
  MlpLayout(int in_, int hidden_, int out_, int start) : in(in_), hidden(hidden_), out(out_) {
    w1 = start;
    b1 = w1 + in * hidden;
    w2 = b1 + hidden;
    b2 = w2 + hidden * hidden;
    w3 = b2 + hidden;
    b3 = w3 + hidden * out;
    end = b3 + out;
  }
};

// Views of one network's layers in a [K, P] tensor: w [K, in, out], b [K, 1, out];
// `native`: run the products and tanh on the native kernels where ATen would
// call the same ones; `fast_tanh` (only with native): Eigen's tanh instead
// (numerics: fast, native_kernels::FastTanh), other bits than LibTorch's.
struct MlpViews {
  at::Tensor w1, b1, w2, b2, w3, b3;
  bool native = false;
  bool fast_tanh = false;
};

MlpViews MakeViews(const at::Tensor& flat, const MlpLayout& l, bool native, bool fast_tanh = false);

// Whether the native kernels can run in this process and are not turned off
// by SYMX_TRAIN_ENGINE=libtorch; else why not (in *why).
bool NativeTrainingKernels(std::string* why);

// Forward of x [K, B, in] into h1, h2 [K, B, hidden] and y [K, B, out]
// (all may be views of larger buffers).
void ForwardInto(const MlpViews& n, const at::Tensor& x, at::Tensor& h1, at::Tensor& h2, at::Tensor& y);

// Forward of x [K, B, in]: y [K, B, out].
at::Tensor Forward(const MlpViews& n, const at::Tensor& x);

// Backward of a network given dy [K, N, out], its input x and activations
// h1, h2; writes dW and db into the gradient views g.
void BackwardInto(const MlpViews& n, MlpViews& g, const at::Tensor& x, const at::Tensor& h1,
                  const at::Tensor& h2, const at::Tensor& dy);

// SB3's orthogonal initialisation of one model's network in its flat row
// (`row`, P floats): gain sqrt(2) for the hidden layers, `head_gain` for the
// head, biases left as they are; draws from `rng` in layer order.
void InitOrthogonal(const MlpLayout& l, double head_gain, NormalStream& rng, float* row);

}  // namespace symx
