#include "batched_mlp.h"

#include <ATen/ATen.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "normal_stream.h"

namespace symx {
namespace {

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

}  // namespace

MlpViews MakeViews(const at::Tensor& flat, const MlpLayout& l) {
  MlpViews v;
  v.w1 = MatrixView(flat, l.w1, l.in, l.hidden);
  v.b1 = MatrixView(flat, l.b1, 1, l.hidden);
  v.w2 = MatrixView(flat, l.w2, l.hidden, l.hidden);
  v.b2 = MatrixView(flat, l.b2, 1, l.hidden);
  v.w3 = MatrixView(flat, l.w3, l.hidden, l.out);
  v.b3 = MatrixView(flat, l.b3, 1, l.out);
  return v;
}

void ForwardInto(const MlpViews& n, const at::Tensor& x, at::Tensor& h1, at::Tensor& h2, at::Tensor& y) {
  at::baddbmm_out(h1, n.b1, x, n.w1);
  h1.tanh_();
  at::baddbmm_out(h2, n.b2, h1, n.w2);
  h2.tanh_();
  at::baddbmm_out(y, n.b3, h2, n.w3);
}

at::Tensor Forward(const MlpViews& n, const at::Tensor& x) {
  at::Tensor h1 = at::baddbmm(n.b1, x, n.w1).tanh_();
  at::Tensor h2 = at::baddbmm(n.b2, h1, n.w2).tanh_();
  return at::baddbmm(n.b3, h2, n.w3);
}

void BackwardInto(const MlpViews& n, MlpViews& g, const at::Tensor& x, const at::Tensor& h1,
                  const at::Tensor& h2, const at::Tensor& dy) {
  at::bmm_out(g.w3, h2.transpose(1, 2), dy);
  at::sum_out(g.b3, dy, {1}, true);
  at::Tensor dz2 = at::tanh_backward(at::bmm(dy, n.w3.transpose(1, 2)), h2);
  at::bmm_out(g.w2, h1.transpose(1, 2), dz2);
  at::sum_out(g.b2, dz2, {1}, true);
  at::Tensor dz1 = at::tanh_backward(at::bmm(dz2, n.w2.transpose(1, 2)), h1);
  at::bmm_out(g.w1, x.transpose(1, 2), dz1);
  at::sum_out(g.b1, dz1, {1}, true);
}

void InitOrthogonal(const MlpLayout& l, double head_gain, NormalStream& rng, float* row) {
  const double hidden_gain = std::sqrt(2.0);
  Orthogonal(rng, row, l.w1, l.in, l.hidden, hidden_gain);
  Orthogonal(rng, row, l.w2, l.hidden, l.hidden, hidden_gain);
  Orthogonal(rng, row, l.w3, l.hidden, l.out, head_gain);
}

}  // namespace symx
