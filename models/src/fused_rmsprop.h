// Gradient clipping and RMSprop in one pass over the ensemble's flat [M, P]
// rows, giving the bits of the whole-tensor LibTorch ops it replaces
// (a2c_update.cc ApplyGradients):
//   coef = clamp_max(max_grad_norm / (norm + 1e-6), 1);  g *= coef
//   sq = sq * alpha;  sq = sq + (1 - alpha) * g * g      (addcmul_)
//   p = p + (-lr) * g / (sqrt(sq) + eps)                  (addcdiv_)
// Each is one float rounding per operation, as ATen computes them, except
// addcmul's, which ATen's AVX2 kernel may or may not fuse into an FMA (in its
// vector body, and separately in the scalar tail of the last numel % 16
// elements): a probe against this process's LibTorch finds which, once. Where
// no form matches, or LibTorch runs more than one thread (its loops would
// split into chunks, each with a tail), the ops stay LibTorch's.
#pragma once

#include <cstdint>

namespace at {
class Tensor;
}

namespace symx {

struct RmspropStep {
  double max_grad_norm, alpha, eps, learning_rate;
};

class FusedRmsprop {
 public:
  // The form that matches this LibTorch's ops bit for bit, or null.
  static const FusedRmsprop* ForThisLibTorch();

  // g, sq, p: M rows of P floats, contiguous; norm[M]: each row's gradient
  // norm as LibTorch computed it (grads.mul(grads).sum(1).sqrt_()).
  void Apply(const float* norm, float* g, float* sq, float* p, int64_t M, int64_t P, const RmspropStep& s) const;

 private:
  FusedRmsprop(bool vector_fma, bool tail_fma) : vector_fma_(vector_fma), tail_fma_(tail_fma) {}
  bool vector_fma_, tail_fma_;
};

// The same step as LibTorch ops on the whole [M, P] tensors (the reference,
// and the path where no fused form matches); norm [M, 1].
void ClipAndRmspropOps(at::Tensor& grads, at::Tensor& square_avg, at::Tensor& params, const at::Tensor& norm,
                       const RmspropStep& s);

}  // namespace symx
