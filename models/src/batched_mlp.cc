#include "batched_mlp.h"

#include <ATen/ATen.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "normal_stream.h"
#include "symx/common/native_kernels.h"

namespace symx {
namespace {

namespace nk = native_kernels;

// Batch b of a [K, rows, cols] tensor, as ATen's select(0, b) sees it.
nk::Matrix Slice(const at::Tensor& t, int64_t b) {
  return nk::Matrix{t.data_ptr<float>() + b * t.stride(0), t.size(1), t.size(2), t.stride(1), t.stride(2)};
}

// out = beta * out + a @ b for every batch: ATen's bmm_out_or_baddbmm_ without
// MKL splits it into one addmm per batch, unless the product is so small
// (contraction * rows * cols < 400) that it runs its own loop instead; that
// case, and strides ATen would copy first, go to ATen.
// The sgemm_ calls alone, each batch's followed by `then(k)`: false (nothing computed) where
// ATen would not make them.
template <typename Then>
bool NativeProduct(const at::Tensor& a, const at::Tensor& b, float beta, at::Tensor& out, Then then) {
  const int64_t batches = a.size(0);
  const bool small = a.size(2) * a.size(1) * b.size(2) < 400;
  if (small || batches == 0 || !nk::AtenGemm(Slice(a, 0), Slice(b, 0), beta, Slice(out, 0))) return false;
  then(0);
  for (int64_t k = 1; k < batches; ++k) {
    // every batch has batch 0's sizes and strides, so the same call
    if (!nk::AtenGemm(Slice(a, k), Slice(b, k), beta, Slice(out, k))) {
      throw std::logic_error("batched_mlp: batch " + std::to_string(k) + " of a product took another path");
    }
    then(k);
  }
  return true;
}

void Product(bool native, const at::Tensor& a, const at::Tensor& b, float beta, at::Tensor& out) {
  if (native && NativeProduct(a, b, beta, out, [](int64_t) {})) return;
  if (beta == 0.0f) {
    at::bmm_out(out, a, b);
  } else {
    out.baddbmm_(a, b);
  }
}

// a @ b into a new contiguous tensor, as at::bmm allocates it
at::Tensor Product(bool native, const at::Tensor& a, const at::Tensor& b) {
  at::Tensor out = at::empty({a.size(0), a.size(1), b.size(2)}, a.options());
  Product(native, a, b, 0.0f, out);
  return out;
}

// every row of out [K, rows, cols] = bias [K, 1, cols] (baddbmm's result starts
// as its broadcast self)
void FillBias(bool native, const at::Tensor& bias, at::Tensor& out) {
  if (!native || out.stride(2) != 1 || bias.stride(2) != 1) {
    out.copy_(bias.expand_as(out));
    return;
  }
  // plain loops, which the compiler vectorises: a memcpy per row of 64 floats cost more than the copy;
  // the sizes, strides and pointers read once (each Tensor call is a call, in a loop of few rows)
  const int64_t models = out.size(0), rows = out.size(1), cols = out.size(2);
  const int64_t bias_stride = bias.stride(0), model_stride = out.stride(0), row_stride = out.stride(1);
  const float* bias_data = bias.data_ptr<float>();
  float* out_data = out.data_ptr<float>();
  for (int64_t k = 0; k < models; ++k) {
    const float* src = bias_data + k * bias_stride;
    float* dst = out_data + k * model_stride;
    for (int64_t r = 0; r < rows; ++r) {
      float* row = dst + r * row_stride;
      for (int64_t c = 0; c < cols; ++c) row[c] = src[c];
    }
  }
}

// tanh_ in place: each model's block of rows is contiguous in the rollout's
// buffers; Sleef's tanh (and Eigen's) is elementwise, so the blocking does not change a bit
void TanhInPlace(bool native, bool fast, at::Tensor& t) {
  const bool blocks = t.stride(2) == 1 && t.stride(1) == t.size(2);
  if (!native || (!blocks && !fast)) {
    t.tanh_();
    return;
  }
  if (!blocks) {  // (no caller has one: the rollout's buffers and Forward's are contiguous)
    at::Tensor c = t.contiguous();
    TanhInPlace(native, fast, c);
    t.copy_(c);
    return;
  }
  const auto tanh = fast ? nk::FastTanh : nk::Tanh;
  for (int64_t k = 0; k < t.size(0); ++k) tanh(t.data_ptr<float>() + k * t.stride(0), t.size(1) * t.size(2));
}

// Whether native_kernels::TanhBackward gives at::tanh_backward's bits in this process (its FMA in
// the vector loop and the scalar tail), on 45 values (two vectors of 16 and a tail), once
bool TanhBackwardAgrees() {
  static const bool agrees = [] {
    const at::Tensor y = at::arange(45, at::kFloat).mul_(0.61f).sin_().mul_(0.999f);
    at::Tensor g = at::arange(45, at::kFloat).mul_(1.37f).cos_().mul_(3.0f);
    const at::Tensor expected = at::tanh_backward(g, y);
    nk::TanhBackward(g.data_ptr<float>(), y.data_ptr<float>(), g.numel());
    return at::equal(g, expected);
  }();
  return agrees;
}

// at::tanh_backward(g, y), into g where both are contiguous (g is a product's fresh result): the
// same arithmetic without a tensor and a TensorIterator per call
at::Tensor TanhBackward(bool native, at::Tensor g, const at::Tensor& y) {
  if (!native || !g.is_contiguous() || !y.is_contiguous() || g.sizes() != y.sizes() || !TanhBackwardAgrees()) {
    return at::tanh_backward(g, y);
  }
  nk::TanhBackward(g.data_ptr<float>(), y.data_ptr<float>(), g.numel());
  return g;
}

// one layer: out = bias + x @ w, then tanh where `activate`
void Layer(const MlpViews& n, const at::Tensor& x, const at::Tensor& w, const at::Tensor& b, bool activate,
           at::Tensor& out) {
  // On the native engine: each model's product written (beta 0), then the bias added to its rows
  // and the tanh, while they are in L1. The same bits as the bias first and beta 1 (OpenBLAS's
  // beta = 1 stores acc + C in one rounding, its beta = 0 acc itself; the probe and
  // tests/native_training_test.cc check it), without a pass that writes the bias rows to memory
  // for sgemm to read back (5% of a step, perf). Each model's rows are contiguous (the rollout's
  // buffers are [M, steps * envs, cols], a step's rows a view of them).
  if (n.native && out.stride(2) == 1 && out.stride(1) == out.size(2) && b.stride(2) == 1) {
    const int64_t rows = out.size(1), cols = out.size(2), model_stride = out.stride(0), bias_stride = b.stride(0);
    const float* bias = b.data_ptr<float>();
    float* data = out.data_ptr<float>();
    const auto tanh = n.fast_tanh ? nk::FastTanh : nk::Tanh;
    const auto bias_then_tanh = [&](int64_t k) {
      nk::AddRowToEach(data + k * model_stride, bias + k * bias_stride, rows, cols);
      if (activate) tanh(data + k * model_stride, rows * cols);
    };
    if (NativeProduct(x, w, 0.0f, out, bias_then_tanh)) return;
  }
  FillBias(n.native, b, out);
  Product(n.native, x, w, 1.0f, out);
  if (activate) TanhInPlace(n.native, n.fast_tanh, out);
}

at::Tensor MatrixView(const at::Tensor& flat, int offset, int rows, int cols) {
  return flat.narrow(1, offset, static_cast<int64_t>(rows) * cols).view({flat.size(0), rows, cols});
}

// One weight matrix [rows = in, cols = out] at `offset` of `row`.
void Orthogonal(NormalStream& rng, float* row, int offset, int rows, int cols, double gain) {
  // my weight is [in = rows, out = cols]; torch's is its transpose
  const int tall = std::max(rows, cols), wide = std::min(rows, cols);
  std::vector<double> g(static_cast<size_t>(tall) * wide);
  for (double& v : g) v = rng.Next();
  at::Tensor G = at::from_blob(g.data(), {tall, wide}, at::kDouble).clone();
  auto [Q, R] = at::linalg_qr(G, "reduced");
  Q = Q * R.diagonal().sign().unsqueeze(0);
  at::Tensor W = (rows >= cols ? Q : Q.t()).contiguous().mul(gain).to(at::kFloat).contiguous();
  std::memcpy(row + offset, W.data_ptr<float>(), sizeof(float) * rows * cols);
}

// A deterministic spread of values, some past tanh's saturation
at::Tensor ProbeValues(std::vector<int64_t> sizes) {
  int64_t n = 1;
  for (const int64_t d : sizes) n *= d;
  return at::arange(n, at::kFloat).mul_(0.7311f).sin_().mul_(2.5f).view(sizes);
}

// Forward and backward of 3 models of a 13-37-37-6 network on 11 rows (tanh
// blocks that are no multiple of the vector width, both products of the
// backward) on both paths; false if any bit differs, as where ATen's tanh is
// not Sleef's (ATEN_CPU_CAPABILITY=default) or its BLAS calls differ.
bool ProbeAgreesWithLibTorch() {
  const MlpLayout l(13, 37, 6, 0);
  const at::Tensor flat = ProbeValues({3, l.end}).mul_(0.2f);
  const at::Tensor x = ProbeValues({3, 11, 13});
  const at::Tensor dy = ProbeValues({3, 11, 6}).mul_(0.3f);
  auto run = [&](bool native, at::Tensor& grads) {
    const MlpViews n = MakeViews(flat, l, native);
    at::Tensor h1 = at::empty({3, 11, 37}), h2 = at::empty({3, 11, 37}), y = at::empty({3, 11, 6});
    ForwardInto(n, x, h1, h2, y);
    grads = at::zeros({3, l.end});
    MlpViews g = MakeViews(grads, l, native);
    BackwardInto(n, g, x, h1, h2, dy);
    return y;
  };
  at::Tensor g_native, g_ops;
  const at::Tensor y_native = run(true, g_native), y_ops = run(false, g_ops);
  return at::equal(y_native, y_ops) && at::equal(g_native, g_ops);
}

}  // namespace

bool NativeTrainingKernels(std::string* why) {
  const char* engine = std::getenv("SYMX_TRAIN_ENGINE");
  if (engine != nullptr && std::string(engine) == "libtorch") {
    *why = "SYMX_TRAIN_ENGINE=libtorch";
    return false;
  }
  if (at::hasMKL()) {  // ATen's bmm would make one batched MKL call instead
    *why = "this LibTorch has MKL";
    return false;
  }
  *why = nk::Missing();
  if (!why->empty()) return false;
  static const bool agrees = ProbeAgreesWithLibTorch();
  if (!agrees) *why = "the native kernels differ from this LibTorch's ops on the probe batch";
  return agrees;
}

MlpViews MakeViews(const at::Tensor& flat, const MlpLayout& l, bool native, bool fast_tanh) {
  MlpViews v;
  v.native = native;
  v.fast_tanh = native && fast_tanh;
  v.w1 = MatrixView(flat, l.w1, l.in, l.hidden);
  v.b1 = MatrixView(flat, l.b1, 1, l.hidden);
  v.w2 = MatrixView(flat, l.w2, l.hidden, l.hidden);
  v.b2 = MatrixView(flat, l.b2, 1, l.hidden);
  v.w3 = MatrixView(flat, l.w3, l.hidden, l.out);
  v.b3 = MatrixView(flat, l.b3, 1, l.out);
  return v;
}

void ForwardInto(const MlpViews& n, const at::Tensor& x, at::Tensor& h1, at::Tensor& h2, at::Tensor& y) {
  Layer(n, x, n.w1, n.b1, true, h1);
  Layer(n, h1, n.w2, n.b2, true, h2);
  Layer(n, h2, n.w3, n.b3, false, y);
}

at::Tensor Forward(const MlpViews& n, const at::Tensor& x) {
  const auto options = x.options();
  at::Tensor h1 = at::empty({x.size(0), x.size(1), n.w1.size(2)}, options);
  at::Tensor h2 = at::empty_like(h1);
  at::Tensor y = at::empty({x.size(0), x.size(1), n.w3.size(2)}, options);
  ForwardInto(n, x, h1, h2, y);
  return y;
}

void BackwardInto(const MlpViews& n, MlpViews& g, const at::Tensor& x, const at::Tensor& h1,
                  const at::Tensor& h2, const at::Tensor& dy) {
  Product(n.native, h2.transpose(1, 2), dy, 0.0f, g.w3);
  at::sum_out(g.b3, dy, {1}, true);
  at::Tensor dz2 = TanhBackward(n.native, Product(n.native, dy, n.w3.transpose(1, 2)), h2);
  Product(n.native, h1.transpose(1, 2), dz2, 0.0f, g.w2);
  at::sum_out(g.b2, dz2, {1}, true);
  at::Tensor dz1 = TanhBackward(n.native, Product(n.native, dz2, n.w2.transpose(1, 2)), h1);
  Product(n.native, x.transpose(1, 2), dz1, 0.0f, g.w1);
  at::sum_out(g.b1, dz1, {1}, true);
}

void InitOrthogonal(const MlpLayout& l, double head_gain, NormalStream& rng, float* row) {
  const double hidden_gain = std::sqrt(2.0);
  Orthogonal(rng, row, l.w1, l.in, l.hidden, hidden_gain);
  Orthogonal(rng, row, l.w2, l.hidden, l.hidden, hidden_gain);
  Orthogonal(rng, row, l.w3, l.hidden, l.out, head_gain);
}

}  // namespace symx
